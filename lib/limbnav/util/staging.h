// Staging directories, stale temporaries and interrupts: the parts of
// "outputs are written under a temporary name and renamed when complete"
// (DESIGN.md "Conventions") that concern whole directories and a process
// that stops before it is done. The temporaries are those of util/file.h
// (TemporaryPathFor: "<final>.tmp-<pid>-<n>").
#ifndef LIMBNAV_UTIL_STAGING_H_
#define LIMBNAV_UTIL_STAGING_H_

#include <filesystem>
#include <string>

namespace limbnav {

// final_dir by Commit(); removed on destruction (an exception) or on an
// interrupt (InstallInterruptCleanup) unless committed. Creating it first
// removes, with a note on stderr, the staging directories of earlier
// processes that are no longer running (RemoveStaleTemporaries).
class StagingDirectory {
 public:
  explicit StagingDirectory(const std::filesystem::path& final_dir);
  ~StagingDirectory();
  StagingDirectory(const StagingDirectory&) = delete;
  StagingDirectory& operator=(const StagingDirectory&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // Replaces final_dir by the staged directory; an existing final_dir is
  // moved aside first and removed only once the new one is in place.
  void Commit();

 private:
  std::filesystem::path final_;
  std::filesystem::path path_;
  bool committed_ = false;
};

// Temporaries beside `final_path` ("<final_path>.tmp-<pid>-<n>", files or
// directories) left by processes that are no longer running (killed, power
// cut): each is removed, and a line naming it is printed on stderr unless
// quiet. A directory moved aside by an interrupted StagingDirectory::Commit
// ("<final_path>.old.tmp-<pid>-<n>") is moved back when final_path is
// missing. Temporaries of running processes are left alone. Returns how
// many entries were removed or restored.
int RemoveStaleTemporaries(const std::filesystem::path& final_path,
                           bool quiet = false);
// The same for every temporary in directory `dir` (all names).
int RemoveStaleTemporariesIn(const std::filesystem::path& dir,
                             bool quiet = false);

// On SIGINT, SIGTERM or SIGHUP, removes every uncommitted AtomicOutputFile
// temporary and StagingDirectory of this process (and the paths given to
// RemoveOnInterrupt), prints one line naming the signal on stderr and exits
// with status 128 + signal number. Call once from main() before any other
// thread starts: it blocks the signals in the calling thread (so in every
// thread started later) and waits for them in a thread of its own.
void InstallInterruptCleanup(const std::string& program);

// Registers a path (file or directory) to remove if the process is
// interrupted, for as long as the object lives.
class RemoveOnInterrupt {
 public:
  explicit RemoveOnInterrupt(const std::filesystem::path& path);
  ~RemoveOnInterrupt();
  RemoveOnInterrupt(const RemoveOnInterrupt&) = delete;
  RemoveOnInterrupt& operator=(const RemoveOnInterrupt&) = delete;

 private:
  std::filesystem::path path_;
};

}  // namespace limbnav

#endif  // LIMBNAV_UTIL_STAGING_H_
