#pragma once
// What every stage of the stages API shares (docs/architecture.md "Stages"): its termination and
// the callbacks a front end passes in. A stage reads and writes the case file, never the
// terminal: the `kolsky` command, the Python module and an MPI driver each turn the callbacks
// into their own output and set the interrupt flag their own way.
#include <atomic>
#include <functional>
#include <string>

namespace kolsky::pipelines {

enum class StageTermination {
  finished,     // the stage did all its work and wrote its outputs
  interrupted,  // the interrupt flag stopped it; what it finished is written, marked so
  failed,       // the work could not be done (a simulation that diverged, ...); see message
};
const char* stage_termination_name(StageTermination termination);

// Each member may be empty (null). Called from the thread that called the stage unless a stage
// says otherwise.
struct StageCallbacks {
  // (phase, done, total) in the phase's unit, which the stage documents (simulated seconds,
  // frames, runs, scenes).
  std::function<void(const std::string& phase, double done, double total)> progress;
  // One line to show as it comes: a warning, a note, what the stage is about to do (the command
  // prints these on stderr).
  std::function<void(const std::string& line)> notice;
  // One line of the stage's account of its results as they come: settings used, a file written
  // (the command prints these on stdout).
  std::function<void(const std::string& line)> log;
  // Checked between units of work; when it becomes true the stage stops, keeps what it
  // finished and returns StageTermination::interrupted.
  const std::atomic<bool>* interrupt = nullptr;

  void say(const std::string& line) const {
    if (notice) notice(line);
  }
  void record(const std::string& line) const {
    if (log) log(line);
  }
  bool interrupted() const { return interrupt != nullptr && interrupt->load(); }
};

}  // namespace kolsky::pipelines
