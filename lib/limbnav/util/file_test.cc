#include "limbnav/util/file.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "limbnav/util/error.h"
#include "limbnav/util/staging.h"

namespace limbnav {
namespace {

std::filesystem::path FreshDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("limbnav_file_test_" + name + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(File, AtomicWriteRoundTrip) {
  const auto dir = FreshDir("rt");
  const auto path = dir / "sub" / "a.txt";
  WriteFileAtomic(path, "hello\nworld");
  EXPECT_EQ(ReadFileToString(path), "hello\nworld");
  // Only the final file is left: no temporary beside it.
  int entries = 0;
  for ([[maybe_unused]] const auto& e :
       std::filesystem::directory_iterator(dir / "sub"))
    ++entries;
  EXPECT_EQ(entries, 1);
  std::filesystem::remove_all(dir);
}

TEST(File, UncommittedOutputLeavesNothing) {
  const auto dir = FreshDir("unc");
  const auto path = dir / "b.txt";
  {
    AtomicOutputFile file(path);
    file.stream() << "partial";
    // No Commit(): as if an exception left the scope.
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  std::filesystem::remove_all(dir);
}

TEST(File, FailedWriteKeepsPreviousContent) {
  const auto dir = FreshDir("keep");
  const auto path = dir / "c.txt";
  WriteFileAtomic(path, "complete result");
  try {
    AtomicOutputFile file(path);
    file.stream() << "half";
    throw Error("simulated failure");
  } catch (const Error&) {
  }
  EXPECT_EQ(ReadFileToString(path), "complete result");
  std::filesystem::remove_all(dir);
}

TEST(File, MissingFileNamesThePath) {
  try {
    ReadFileToString("/nonexistent/limbnav/x.yaml");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/limbnav/x.yaml"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace limbnav

namespace limbnav {
namespace {

// The pid of a process that has exited (reaped), for stale temporaries.
long DeadPid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  ::waitpid(pid, nullptr, 0);
  return pid;
}

TEST(Staging, CommitReplacesTheDirectoryAndAbandonedStagingIsRemoved) {
  const auto root = FreshDir("staging");
  const auto final_dir = root / "ds";
  WriteFileAtomic(final_dir / "old.txt", "old");
  {
    // "ds/" names the same directory: staged beside it, not inside.
    StagingDirectory staging(final_dir.string() + "/");
    EXPECT_EQ(staging.path().parent_path(), root);
    WriteFileAtomic(staging.path() / "new.txt", "new");
    staging.Commit();
  }
  EXPECT_EQ(ReadFileToString(final_dir / "new.txt"), "new");
  EXPECT_FALSE(std::filesystem::exists(final_dir / "old.txt"));
  {
    StagingDirectory abandoned(final_dir);
    WriteFileAtomic(abandoned.path() / "half.txt", "half");
  }
  int entries = 0;
  for ([[maybe_unused]] const auto& e :
       std::filesystem::directory_iterator(root))
    ++entries;
  EXPECT_EQ(entries, 1);  // ds alone
  EXPECT_EQ(ReadFileToString(final_dir / "new.txt"), "new");
  std::filesystem::remove_all(root);
}

TEST(Staging, StaleTemporariesOfDeadProcessesGoLiveOnesStay) {
  const auto root = FreshDir("stale");
  const long dead = DeadPid();
  const auto final_dir = root / "ds";
  const auto stale_dir = root / ("ds.tmp-" + std::to_string(dead) + "-3");
  const auto stale_file = root / ("ds.tmp-" + std::to_string(dead) + "-4");
  const auto moved = root / ("ds.old.tmp-" + std::to_string(dead) + "-5");
  const auto live = root / ("ds.tmp-" + std::to_string(::getpid()) + "-6");
  const auto other = root / ("dsx.tmp-" + std::to_string(dead) + "-7");
  WriteFileAtomic(stale_dir / "a", "a");
  WriteFileAtomic(stale_file, "b");
  WriteFileAtomic(moved / "frames.csv", "the old dataset");
  WriteFileAtomic(live / "c", "c");
  WriteFileAtomic(other, "another output's");
  EXPECT_EQ(RemoveStaleTemporaries(final_dir, /*quiet=*/true), 3);
  EXPECT_FALSE(std::filesystem::exists(stale_dir));
  EXPECT_FALSE(std::filesystem::exists(stale_file));
  EXPECT_FALSE(std::filesystem::exists(moved));
  // Moved aside by a Commit that never finished, and ds missing: back.
  EXPECT_EQ(ReadFileToString(final_dir / "frames.csv"), "the old dataset");
  EXPECT_TRUE(std::filesystem::exists(live));
  EXPECT_TRUE(std::filesystem::exists(other));
  // With ds present, a moved-aside copy is removed instead.
  WriteFileAtomic(moved / "frames.csv", "older");
  EXPECT_EQ(RemoveStaleTemporariesIn(root, true), 2);  // moved, other
  EXPECT_EQ(ReadFileToString(final_dir / "frames.csv"), "the old dataset");
  EXPECT_TRUE(std::filesystem::exists(live));
  std::filesystem::remove_all(root);
}

}  // namespace
}  // namespace limbnav
