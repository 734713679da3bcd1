#pragma once
// Whole-or-nothing output files and the checks every output path passes before a command's work
// starts (docs/architecture.md "Outputs").
//
// write_file_atomically() writes the bytes to NAME.tmp-PID-N beside `path`, flushes and fsyncs
// them, renames the temporary over `path` and fsyncs the folder. If anything fails (a full disk,
// a read-only folder, a file-size limit) the temporary is removed, a file already at `path` is
// left as it was, and OutputError names `path` and the system's reason.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace kolsky::data {

// An output that could not be written (exit status 1, docs/conventions.md).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void write_file_atomically(const std::filesystem::path& path, const std::string& bytes);

// A name for a temporary beside `path`: NAME.tmp-PID-N (N counts per process).
std::filesystem::path temporary_beside(const std::filesystem::path& path);

// fsync of a written file and of a folder (so a rename inside it is durable). Throw OutputError.
void sync_file(const std::filesystem::path& path);
void sync_folder(const std::filesystem::path& folder);

// An output path a command will write, checked before its work: its folder exists, is a folder
// and is writable, and the path itself is not a folder. Throws InputError naming `flag`.
void check_output_path(const std::filesystem::path& path, const std::string& flag);
// The same for an output folder a command fills (it may not exist yet; then its parent must be
// a writable folder).
void check_output_folder(const std::filesystem::path& folder, const std::string& flag);

// Refuses an output that names one of the command's inputs (the same file, by any path or
// link): throws InputError "FLAG names the input FILE (ROLE); ...". Inputs that do not exist
// are skipped.
struct NamedInput {
  std::filesystem::path path;
  std::string role;  // e.g. "the scenario", "the gauge file"
};
void check_not_an_input(const std::filesystem::path& output, const std::string& flag,
                        const std::vector<NamedInput>& inputs);

}  // namespace kolsky::data
