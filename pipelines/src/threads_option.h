#pragma once
// `--threads N`, declared once for every subcommand that takes it (simulate, study, dic, synth,
// calibrate, tradeoff, demo): the flag's name and type here, each command's meaning of it in
// `help`.
#include <CLI/CLI.hpp>

#include <string>

#include "kolsky/data/error.h"

namespace kolsky::pipelines {

inline CLI::Option* add_threads_option(CLI::App* cmd, int* threads, const std::string& help) {
  return cmd->add_option("--threads", *threads, help);
}

// A thread count given on the command line is at least 1 (data::InputError naming --threads).
inline void check_threads(int threads) {
  if (threads < 1) throw data::InputError("", 0, "--threads", "must be at least 1");
}

}  // namespace kolsky::pipelines
