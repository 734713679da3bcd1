#include "kolsky/data/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <system_error>

#include "kolsky/data/error.h"

namespace kolsky::data {
namespace fs = std::filesystem;

namespace {
std::string reason(int error) { return std::strerror(error); }

fs::path folder_of(const fs::path& path) {
  return path.has_parent_path() ? path.parent_path() : fs::path(".");
}

// Closes the descriptor on every path out.
struct Descriptor {
  int fd = -1;
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
};
}  // namespace

fs::path temporary_beside(const fs::path& path) {
  static std::atomic<int> counter{0};
  return fs::path(path.string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                  std::to_string(counter.fetch_add(1)));
}

void sync_file(const fs::path& path) {
  Descriptor d;
  d.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (d.fd < 0 || ::fsync(d.fd) != 0) {
    throw OutputError(path.string() + ": cannot sync to disk: " + reason(errno));
  }
}

void sync_folder(const fs::path& folder) {
  Descriptor d;
  d.fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  // Some file systems refuse fsync on a folder (EINVAL); the rename is then as durable as they
  // make it.
  if (d.fd < 0) throw OutputError(folder.string() + ": cannot open the folder: " + reason(errno));
  if (::fsync(d.fd) != 0 && errno != EINVAL) {
    throw OutputError(folder.string() + ": cannot sync the folder: " + reason(errno));
  }
}

void write_file_atomically(const fs::path& path, const std::string& bytes) {
  const fs::path tmp = temporary_beside(path);
  try {
    {
      Descriptor d;
      d.fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
      if (d.fd < 0) throw OutputError(path.string() + ": cannot write: " + reason(errno));
      std::size_t done = 0;
      while (done < bytes.size()) {
        const ssize_t n = ::write(d.fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw OutputError(path.string() + ": writing failed: " + reason(errno));
        done += static_cast<std::size_t>(n);
      }
      if (::fsync(d.fd) != 0) {
        throw OutputError(path.string() + ": writing failed: " + reason(errno));
      }
      const int fd = d.fd;
      d.fd = -1;
      if (::close(fd) != 0) throw OutputError(path.string() + ": writing failed: " + reason(errno));
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
      throw OutputError(path.string() + ": cannot replace: " + reason(errno));
    }
    sync_folder(folder_of(path));
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
}

void check_output_path(const fs::path& path, const std::string& flag) {
  if (path.empty()) throw InputError("", 0, flag, "the output path is empty");
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    throw InputError("", 0, flag, path.string() + " is a folder, not a file to write");
  }
  const fs::path folder = folder_of(path);
  if (!fs::exists(folder, ec)) {
    throw InputError("", 0, flag,
                     path.string() + ": folder '" + folder.string() + "' does not exist");
  }
  if (!fs::is_directory(folder, ec)) {
    throw InputError("", 0, flag, path.string() + ": '" + folder.string() + "' is not a folder");
  }
  // The temporary and the rename need a writable folder, whatever the file's own mode.
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    throw InputError(
        "", 0, flag,
        path.string() + ": folder '" + folder.string() + "' is not writable: " + reason(errno));
  }
  if (fs::exists(path, ec) && !fs::is_regular_file(path, ec)) {
    throw InputError("", 0, flag, path.string() + " exists and is not a regular file");
  }
}

void check_output_folder(const fs::path& folder, const std::string& flag) {
  if (folder.empty()) throw InputError("", 0, flag, "the output folder is empty");
  std::error_code ec;
  if (fs::exists(folder, ec)) {
    if (!fs::is_directory(folder, ec)) {
      throw InputError("", 0, flag, folder.string() + " exists and is not a folder");
    }
    if (::access(folder.c_str(), W_OK | X_OK) != 0) {
      throw InputError("", 0, flag,
                       "folder '" + folder.string() + "' is not writable: " + reason(errno));
    }
    return;
  }
  // Created by the command (create_directories): the nearest existing ancestor must be a
  // writable folder.
  fs::path ancestor = fs::absolute(folder, ec).parent_path();
  while (!ancestor.empty() && !fs::exists(ancestor, ec)) ancestor = ancestor.parent_path();
  if (ancestor.empty() || !fs::is_directory(ancestor, ec)) {
    throw InputError("", 0, flag, "folder '" + folder.string() + "' cannot be created");
  }
  if (::access(ancestor.c_str(), W_OK | X_OK) != 0) {
    throw InputError("", 0, flag,
                     "folder '" + folder.string() + "' cannot be created: '" + ancestor.string() +
                         "' is not writable: " + reason(errno));
  }
}

void check_not_an_input(const fs::path& output, const std::string& flag,
                        const std::vector<NamedInput>& inputs) {
  std::error_code ec;
  if (!fs::exists(output, ec)) return;
  for (const auto& input : inputs) {
    if (input.path.empty() || !fs::exists(input.path, ec)) continue;
    if (fs::equivalent(output, input.path, ec)) {
      throw InputError("", 0, flag,
                       output.string() + " is " + input.role + " (" + input.path.string() +
                           "), an input of this command; refusing to overwrite it");
    }
  }
}

}  // namespace kolsky::data
