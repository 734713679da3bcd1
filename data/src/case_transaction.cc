#include "kolsky/data/case_transaction.h"

#include <H5Cpp.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <set>
#include <thread>

#include "case_file_detail.h"
#include "kolsky/data/atomic_file.h"
#include "kolsky/data/error.h"

namespace kolsky::data {
namespace fs = std::filesystem;

CaseWriteOptions& default_case_write_options() {
  static CaseWriteOptions options = [] {
    CaseWriteOptions o;
    if (const char* wait = std::getenv("KOLSKY_LOCK_WAIT_S"); wait != nullptr && *wait != '\0') {
      char* end = nullptr;
      const double v = std::strtod(wait, &end);
      if (end != wait && *end == '\0' && v == v) o.lock_wait_s = v;
    }
    return o;
  }();
  return options;
}

namespace {
constexpr std::array<const char*, 5> kStages = {"/setup", "/experiment", "/dic", "/simulation",
                                                "/calibration"};

std::string holder_of(int fd) {
  char buffer[32] = {};
  const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
  if (n <= 0) return "another process";
  std::string pid(buffer, static_cast<std::size_t>(n));
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  return pid.empty() ? "another process" : "process " + pid;
}

fs::path lock_path_of(const fs::path& case_path) { return case_path.string() + ".lock"; }

// True when `fd` is still the file at `path` (a writer that finished removed it, and a later one
// may have created a new one: a lock on the removed file protects nothing).
bool still_linked(int fd, const fs::path& path) {
  struct stat held {
  }, named{};
  return ::fstat(fd, &held) == 0 && ::stat(path.c_str(), &named) == 0 &&
         held.st_dev == named.st_dev && held.st_ino == named.st_ino;
}

// Takes the exclusive lock on NAME.lock; returns its descriptor.
int take_lock(const fs::path& case_path, const CaseWriteOptions& o) {
  const fs::path lock_path = lock_path_of(case_path);
  const auto start = std::chrono::steady_clock::now();
  bool told = false;
  for (;;) {
    const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      throw CaseFileError(case_path.string() + ": cannot create the lock file " +
                          lock_path.string() + ": " + std::strerror(errno));
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      if (still_linked(fd, lock_path)) {
        const std::string pid = std::to_string(::getpid()) + "\n";
        if (::ftruncate(fd, 0) == 0) {
          [[maybe_unused]] const ssize_t n = ::pwrite(fd, pid.data(), pid.size(), 0);
        }
        return fd;
      }
      ::close(fd);  // removed by the writer we waited for: take the new one
      continue;
    }
    const int e = errno;
    if (e != EWOULDBLOCK && e != EINTR) {
      ::close(fd);
      throw CaseFileError(case_path.string() + ": cannot lock " + lock_path.string() + ": " +
                          std::strerror(e));
    }
    const std::string holder = holder_of(fd);
    ::close(fd);
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (o.lock_wait_s == 0.0) {
      throw CaseFileError(case_path.string() + ": " + holder + " is writing it (lock " +
                          lock_path.string() + "); not waiting (KOLSKY_LOCK_WAIT_S=0)");
    }
    if (o.lock_wait_s > 0.0 && waited >= o.lock_wait_s) {
      throw CaseFileError(case_path.string() + ": " + holder + " still writes it after " +
                          std::to_string(o.lock_wait_s) + " s (lock " + lock_path.string() +
                          ", KOLSKY_LOCK_WAIT_S); try again when it has finished");
    }
    if (!told && o.notice) {
      o.notice("waiting for " + holder + ", which is writing " + case_path.string() + " (lock " +
               lock_path.string() + ")");
    }
    told = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// NAME.tmp-PID-N files beside the case file. Called under the lock: none is a live writer's.
std::vector<std::string> remove_stale_temporaries(const fs::path& case_path) {
  std::vector<std::string> removed;
  const fs::path folder = case_path.has_parent_path() ? case_path.parent_path() : fs::path(".");
  const std::string prefix = case_path.filename().string() + ".tmp-";
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    const std::size_t dash = rest.find('-');
    if (dash == std::string::npos || dash == 0) continue;
    bool digits = true;
    for (char c : rest)
      digits = digits && (std::isdigit(static_cast<unsigned char>(c)) || c == '-');
    if (!digits) continue;
    const long pid = std::strtol(rest.substr(0, dash).c_str(), nullptr, 10);
    std::error_code size_ec;
    const auto size = fs::file_size(it->path(), size_ec);
    std::error_code rm;
    if (fs::remove(it->path(), rm)) {
      removed.push_back("removed a stale temporary " + it->path().string() + " (" +
                        (size_ec ? std::string("?") : std::to_string(size)) +
                        " bytes) left by process " + std::to_string(pid) +
                        (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH
                             ? ", which is no longer running"
                             : ", which no longer writes it") +
                        "; " + case_path.string() + " itself is whole");
    }
  }
  return removed;
}

std::string finished_or_empty(H5::H5File& file, const std::string& group) {
  if (!file.nameExists(group)) return "";
  H5::Group g = file.openGroup(group);
  if (!g.attrExists("termination")) return "";
  std::string value;
  try {
    H5::Attribute a = g.openAttribute("termination");
    if (a.getTypeClass() != H5T_STRING) return "";
    a.read(a.getStrType(), value);
  } catch (const H5::Exception&) {
    return "";  // not Kolsky's attribute: the group is not a finished result
  }
  return value;
}
}  // namespace

struct CaseTransaction::Impl {
  int lock_fd = -1;
  fs::path tmp;
  bool existed = false;
  bool committed = false;
  bool done = false;
  std::vector<std::pair<std::string, std::function<void(GroupWriter&)>>> groups;
  std::set<std::string> finished_before;  // stage groups stored with termination = finished
};

namespace {
// What the writing child reports through its pipe: one kind letter, then the message.
enum class ChildOutcome : char { ok = 'O', input = 'I', case_file = 'C', other = 'E' };

void send(int fd, ChildOutcome kind, const std::string& message) {
  std::string bytes(1, static_cast<char>(kind));
  bytes += message;
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    done += static_cast<std::size_t>(n);
  }
}

// The system's reason when HDF5's error stack carries one ("No space left on device"), else
// HDF5's own first words.
std::string failure_reason(const std::string& stack, const H5::Exception& e) {
  const std::string key = "error message = '";
  const std::size_t at = stack.find(key);
  if (at != std::string::npos) {
    const std::size_t end = stack.find('\'', at + key.size());
    if (end != std::string::npos) return stack.substr(at + key.size(), end - at - key.size());
  }
  if (stack.empty()) return detail::hdf5_message(e);
  const std::size_t cut = stack.find("; ");
  return cut == std::string::npos ? stack : stack.substr(0, cut);
}

// The child's work: the temporary copy, every group replaced, closed, fsynced. Any failure is
// reported, never thrown (the child ends with _exit, so HDF5's exit handlers never run on a
// file it could not close).
void write_temporary(
    int report_fd, const fs::path& case_path, const fs::path& tmp, bool existed,
    const std::vector<std::pair<std::string, std::function<void(GroupWriter&)>>>& groups) {
  std::string group = "the copy";
  try {
    H5::H5File file;
    if (existed) {
      std::error_code ec;
      fs::copy_file(case_path, tmp, fs::copy_options::overwrite_existing, ec);
      if (ec) {
        throw CaseFileError(case_path.string() + ": cannot copy it to " + tmp.string() +
                            " for writing: " + ec.message() + "; " + case_path.string() +
                            " is unchanged");
      }
      file = detail::open_for_writing(tmp);
    } else {
      file = detail::create_case(tmp);
    }
    for (const auto& [path, write] : groups) {
      group = path;
      detail::replace_group(file, path, write);
    }
    group = "the file";
    file.flush(H5F_SCOPE_GLOBAL);
    if (!detail::close_checked(file)) {
      throw CaseFileError(case_path.string() + ": writing " + tmp.string() +
                          " failed while closing it (disk full?); " + case_path.string() +
                          " is unchanged");
    }
    sync_file(tmp);
    send(report_fd, ChildOutcome::ok, "");
  } catch (const InputError& e) {
    send(report_fd, ChildOutcome::input, e.what());
  } catch (const CaseFileError& e) {
    send(report_fd, ChildOutcome::case_file, e.what());
  } catch (const H5::Exception& e) {
    send(report_fd, ChildOutcome::case_file,
         case_path.string() + ": writing " + group + " into " + tmp.string() +
             " failed: " + failure_reason(detail::hdf5_error_stack(), e) + "; " +
             case_path.string() + " is unchanged");
  } catch (const std::exception& e) {
    send(report_fd, ChildOutcome::other, e.what());
  } catch (...) {
    send(report_fd, ChildOutcome::other, "writing " + group + " failed (unknown error)");
  }
}
}  // namespace

CaseTransaction::CaseTransaction(fs::path path, CaseWriteOptions options)
    : path_(std::move(path)), options_(std::move(options)), impl_(new Impl) {
  detail::quiet_hdf5();
  std::error_code ec;
  if (fs::is_directory(path_, ec)) {
    throw CaseFileError(path_.string() + " is a folder, not a case file");
  }
  if (path_.has_parent_path() && !fs::is_directory(path_.parent_path(), ec)) {
    throw CaseFileError(path_.string() + ": folder '" + path_.parent_path().string() +
                        "' does not exist");
  }
  impl_->lock_fd = take_lock(path_, options_);
  try {
    notices_ = remove_stale_temporaries(path_);
    if (options_.notice) {
      for (const auto& n : notices_) options_.notice(n);
    }
    impl_->tmp = temporary_beside(path_);
    impl_->existed = fs::exists(path_, ec);
    if (impl_->existed) {
      if (!fs::is_regular_file(path_, ec)) {
        throw CaseFileError(path_.string() + " is not a regular file; refusing to replace it");
      }
      const detail::Hdf5Guard guard;
      H5::H5File existing;
      try {
        existing.openFile(path_.string(), H5F_ACC_RDONLY);
      } catch (const H5::Exception&) {
        throw CaseFileError(path_.string() + ": not an HDF5 file; refusing to overwrite it");
      }
      detail::read_schema_version(existing, path_.string());
      for (const char* stage : kStages) {
        if (finished_or_empty(existing, stage) == "finished") {
          impl_->finished_before.insert(stage);
        }
      }
    }
  } catch (const H5::Exception& e) {
    ::unlink(lock_path_of(path_).c_str());
    ::close(impl_->lock_fd);
    throw CaseFileError(path_.string() +
                        ": reading it before writing failed: " + detail::hdf5_message(e));
  } catch (...) {
    ::unlink(lock_path_of(path_).c_str());
    ::close(impl_->lock_fd);
    throw;
  }
}

CaseTransaction::~CaseTransaction() {
  if (!impl_->committed && !impl_->tmp.empty()) {
    std::error_code ignored;
    fs::remove(impl_->tmp, ignored);
  }
  if (impl_->lock_fd >= 0) {
    // Removed while still held (a waiting writer then sees it gone and takes a new one).
    ::unlink(lock_path_of(path_).c_str());
    ::close(impl_->lock_fd);  // releases the flock
  }
}

void CaseTransaction::replace(const std::string& group_path,
                              const std::function<void(GroupWriter&)>& write) {
  if (impl_->done) throw CaseFileError(path_.string() + ": transaction already committed");
  detail::check_stage_path(group_path);
  for (const auto& g : impl_->groups) {
    if (g.first == group_path) {
      throw CaseFileError(path_.string() + ": " + group_path + " replaced twice in one write");
    }
  }
  impl_->groups.emplace_back(group_path, write);
}

CommitResult CaseTransaction::commit() {
  if (impl_->done) throw CaseFileError(path_.string() + ": transaction already committed");
  impl_->done = true;
  CommitResult result;
  result.written_to = path_;
  // A partial result never replaces a finished one of the same stage group.
  std::vector<std::string> kept;
  if (options_.partial) {
    for (const auto& g : impl_->groups) {
      for (const auto& f : impl_->finished_before) {
        if ((g.first == f || g.first.rfind(f + "/", 0) == 0) &&
            std::find(kept.begin(), kept.end(), f) == kept.end()) {
          kept.push_back(f);
        }
      }
    }
  }

  // The temporary is written by a child process: whatever HDF5 does on a full disk or a size
  // limit (a failed close leaves a file it crashes on at exit), it does it there; this process
  // only learns the outcome and keeps no HDF5 state of the temporary.
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    throw CaseFileError(path_.string() + ": cannot start the writer: " + std::strerror(errno));
  }
  const pid_t parent = ::getpid();
  pid_t child = -1;
  {
    const detail::Hdf5Guard guard;  // no thread of this process is inside HDF5 at the fork
    child = ::fork();
  }
  if (child < 0) {
    const int e = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    throw CaseFileError(path_.string() + ": cannot start the writer: " + std::strerror(e));
  }
  if (child == 0) {
    ::close(fds[0]);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // dies with this process (a kill leaves a stale temp)
    if (::getppid() != parent) ::_exit(1);
    // HDF5's C++ destructors print their close failures; the report goes through the pipe.
    const int null_fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (null_fd >= 0) {
      ::dup2(null_fd, STDOUT_FILENO);
      ::dup2(null_fd, STDERR_FILENO);
    }
    write_temporary(fds[1], path_, impl_->tmp, impl_->existed, impl_->groups);
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string report;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    report.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (report.empty()) {
    const std::string how = WIFSIGNALED(status)
                                ? "was ended by signal " + std::to_string(WTERMSIG(status))
                                : "ended without a report";
    throw CaseFileError(path_.string() + ": the writer of " + impl_->tmp.string() + " " + how +
                        (WIFSIGNALED(status) && WTERMSIG(status) == SIGXFSZ
                             ? " (the file-size limit, ulimit -f)"
                             : "") +
                        "; " + path_.string() + " is unchanged");
  }
  const auto kind = static_cast<ChildOutcome>(report[0]);
  const std::string message = report.substr(1);
  switch (kind) {
    case ChildOutcome::ok:
      break;
    case ChildOutcome::input:
      throw InputError(message);
    case ChildOutcome::case_file:
      throw CaseFileError(message);
    default:
      throw std::runtime_error(message);
  }

  if (!kept.empty()) {
    fs::path beside = path_;
    beside.replace_extension(".interrupted" + path_.extension().string());
    result.written_to = beside;
    result.kept_finished = true;
    std::string groups;
    for (const auto& k : kept) groups += (groups.empty() ? "" : ", ") + k;
    result.message = path_.string() + " already holds a finished " + groups +
                     "; kept it, and wrote this interrupted run beside it, to " + beside.string();
  }
  if (::rename(impl_->tmp.c_str(), result.written_to.c_str()) != 0) {
    throw CaseFileError(path_.string() + ": cannot rename " + impl_->tmp.string() + " over " +
                        result.written_to.string() + ": " + std::strerror(errno));
  }
  impl_->committed = true;
  try {
    sync_folder(result.written_to.has_parent_path() ? result.written_to.parent_path()
                                                    : fs::path("."));
  } catch (const OutputError& e) {
    throw CaseFileError(e.what());
  }
  return result;
}

}  // namespace kolsky::data
