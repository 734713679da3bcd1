#pragma once
// Shared helpers for Kolsky tests: scratch folders and running the kolsky command.
#include <filesystem>
#include <string>

namespace kolsky::testing {

// A fresh, empty folder under the system temp dir, removed when the object dies.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag);
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// A small tmpfs mounted on a fresh folder (a full disk, or with read_only a read-only folder),
// unmounted when the object dies. Mounting needs root (CI runs as root); when it is refused,
// mounted() is false and why() says so, and tests fall back or skip.
class ScratchMount {
 public:
  ScratchMount(const std::string& tag, std::size_t size_bytes);
  ~ScratchMount();
  ScratchMount(const ScratchMount&) = delete;
  ScratchMount& operator=(const ScratchMount&) = delete;
  bool mounted() const { return mounted_; }
  const std::string& why() const { return why_; }
  // Remounts read-only (files stay readable); false if refused.
  bool make_read_only();
  const std::filesystem::path& path() const { return dir_.path(); }
  std::filesystem::path operator/(const std::string& name) const { return dir_ / name; }

 private:
  ScratchDir dir_;
  bool mounted_ = false;
  std::string why_;
};

struct CommandResult {
  int exit_code = 0;
  std::string output;  // stdout and stderr together
};

// Runs the built `kolsky` binary with `arguments` (shell-quoted by the caller).
CommandResult run_kolsky(const std::string& arguments);

std::filesystem::path source_dir();
std::filesystem::path scenario_dir();  // data/scenarios
void write_text_file(const std::filesystem::path& path, const std::string& text);
std::string read_text_file(const std::filesystem::path& path);

}  // namespace kolsky::testing
