#pragma once
// The `kolsky` command's side of a stage's callbacks (kolsky/pipelines/stage.h): notices as
// lines on stderr, progress through one ProgressReporter, created at the first progress call so
// that its clock starts with the work it measures.
#include <atomic>
#include <optional>
#include <string>

#include "kolsky/pipelines/progress.h"
#include "kolsky/pipelines/stage.h"

namespace kolsky::pipelines {

class StageProgressPrinter {
 public:
  // `unit` and `unit_scale` as ProgressOptions (the stage's progress unit times unit_scale).
  StageProgressPrinter(std::string stage, std::string unit, double unit_scale = 1.0,
                       ProgressStyle style = ProgressStyle::automatic);
  // Valid while this printer lives; the interrupt flag is passed through.
  StageCallbacks callbacks(const std::atomic<bool>* interrupt);
  // The reporter's closing line (the reporter is made now when no progress came).
  void finish(const std::string& message);
  ProgressReporter& reporter();

 private:
  ProgressOptions options_;
  std::optional<ProgressReporter> reporter_;
};

}  // namespace kolsky::pipelines
