#pragma once
// A case-file transaction (docs/case-file.md "Transactions and the lock"): one stage's groups
// land together or not at all.
//
//   CaseTransaction tx(path);                  // takes the writer's lock, checks the file
//   tx.replace("/setup", write_setup_fn);      // each group to replace, with its writer
//   tx.replace("/simulation", write_sim_fn);
//   const CommitResult done = tx.commit();     // copy, replace, close, fsync, one rename
//
// commit() writes the temporary copy NAME.tmp-PID-N in a child process (fork): the write
// functions run there, so they must only call GroupWriter (no threads, no printing) and may
// capture the caller's data by reference. A full disk, a file-size limit or an HDF5 failure
// ends that child, never this process: commit() then throws (CaseFileError, or the InputError a
// writer threw) and the case file is as it was. Only after the child has written and fsynced
// the whole copy is it renamed over the case file (and the folder fsynced).
//
// The lock: an exclusive flock() on NAME.lock beside the case file (it holds the writer's pid;
// the writer removes it, still holding it, when done, and a writer that finds the lock file it
// locked already removed takes the new one), held from before the copy until after the rename,
// so two writers of one case file run one after the other and neither loses the other's group.
// A second writer waits (CaseWriteOptions::lock_wait_s, default without limit, from the
// environment variable KOLSKY_LOCK_WAIT_S when set; 0 fails at once with CaseFileError naming
// the holder), and says so once through `notice`.
//
// Under the lock no other writer's temporary can be live, so a NAME.tmp-PID-N left beside the
// case file by a killed writer is removed when the transaction begins (and named in notices()).
//
// A transaction that is not committed (an exception, an early return) removes its temporary
// and leaves the case file as it was. A `partial` transaction (an interrupted run) never replaces
// a group whose stored `termination` attribute is `finished`: its result is written beside the
// case file instead (CommitResult::written_to, CommitResult::message say where and why).
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "kolsky/data/case_file.h"

namespace kolsky::data {

struct CaseWriteOptions {
  double lock_wait_s = -1.0;  // < 0: wait without limit; 0: fail at once if another writer holds it
  // Called (from the writing thread) with one line for the user: waiting for the lock, a stale
  // temporary removed. Empty: silent.
  std::function<void(const std::string&)> notice;
  bool partial = false;  // the groups hold an interrupted or stopped run
};

// The process-wide defaults used by update_case_file() and write_setup(); the kolsky command sets
// them once in main (notice to stderr, KOLSKY_LOCK_WAIT_S). Not for concurrent modification.
CaseWriteOptions& default_case_write_options();

struct CommitResult {
  std::filesystem::path written_to;  // the case file, or the file beside it for a kept result
  bool kept_finished = false;        // a finished group was kept and the result written beside
  std::string message;               // what happened, for the user; empty when plain
};

class CaseTransaction {
 public:
  explicit CaseTransaction(std::filesystem::path path,
                           CaseWriteOptions options = default_case_write_options());
  ~CaseTransaction();  // not committed: removes the temporary; always releases the lock
  CaseTransaction(const CaseTransaction&) = delete;
  CaseTransaction& operator=(const CaseTransaction&) = delete;

  // Replaces `group_path` (inside one of the five stage groups) with what `write` puts in it,
  // at commit(). A group is replaced at most once per transaction; `write` and what it refers
  // to must live until commit().
  void replace(const std::string& group_path, const std::function<void(GroupWriter&)>& write);
  CommitResult commit();

  const std::filesystem::path& path() const { return path_; }
  // Stale temporaries removed when the transaction began, one line each.
  const std::vector<std::string>& notices() const { return notices_; }

 private:
  struct Impl;
  std::filesystem::path path_;
  CaseWriteOptions options_;
  std::unique_ptr<Impl> impl_;
  std::vector<std::string> notices_;
};

// /setup as one group of a transaction (write_setup(path, ...) is a transaction of its own).
void write_setup(CaseTransaction& transaction, const Scenario& scenario);

}  // namespace kolsky::data
