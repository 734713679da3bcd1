#pragma once
// Checks every command runs on its flags and outputs before its work starts, and the notices of
// a case-file write (docs/architecture.md "Outputs").
#include <filesystem>
#include <optional>
#include <string>

#include "kolsky/data/case_transaction.h"
#include "kolsky/data/scenario.h"

namespace kolsky::pipelines {

// A numeric flag must be a finite number (NaN and infinity are refused, InputError naming it).
void check_finite_flag(double value, const std::string& flag);

// When `case_path` already holds a /setup of another scenario (name or resolved TOML differ),
// the note saying which groups the write replaces and which it keeps from the other scenario
// ("kolsky: note: ..."); none otherwise.
std::optional<std::string> scenario_change_note(const std::filesystem::path& case_path,
                                                const data::Scenario& scenario,
                                                const std::string& replaced_groups);
// The same note printed on stderr.
void report_scenario_change(const std::filesystem::path& case_path, const data::Scenario& scenario,
                            const std::string& replaced_groups);

// The options of a stage's transaction: the process defaults (lock wait, notices on stderr), and
// `partial` for an interrupted or stopped run.
data::CaseWriteOptions case_write_options(bool partial);

// The commit's message (a finished result kept, the run written beside it) as a line
// ("kolsky: note: ..."); none when the commit was plain.
std::optional<std::string> commit_note(const data::CommitResult& result);
// The same note printed on stderr.
void report_commit(const data::CommitResult& result);

}  // namespace kolsky::pipelines
