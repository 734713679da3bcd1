#include "stage_printer.h"

#include <iostream>

namespace kolsky::pipelines {

StageProgressPrinter::StageProgressPrinter(std::string stage, std::string unit, double unit_scale,
                                           ProgressStyle style) {
  options_.stage = std::move(stage);
  options_.unit = std::move(unit);
  options_.unit_scale = unit_scale;
  options_.style = style;
}

StageCallbacks StageProgressPrinter::callbacks(const std::atomic<bool>* interrupt) {
  StageCallbacks cb;
  cb.notice = [](const std::string& line) { std::cerr << line << "\n"; };
  cb.log = [](const std::string& line) { std::cout << line << "\n"; };
  cb.progress = [this](const std::string&, double done, double total) {
    reporter().update(done, total);
  };
  cb.interrupt = interrupt;
  return cb;
}

void StageProgressPrinter::finish(const std::string& message) { reporter().finish(message); }

ProgressReporter& StageProgressPrinter::reporter() {
  if (!reporter_) reporter_.emplace(options_);
  return *reporter_;
}

}  // namespace kolsky::pipelines
