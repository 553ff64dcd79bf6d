// Failure behaviour of the limbnav executable (issue 14, docs/reliability.md):
// a run interrupted by SIGINT or SIGTERM removes what it had not finished;
// a campaign killed with SIGKILL and resumed gives the same results as one
// that ran through; inputs beyond the resource limits are refused with one
// line, in bounded time and memory. Each case runs the real executable as
// a child process and sends it real signals.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "limbnav/util/file.h"

namespace limbnav {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

fs::path TempDir() {
  static const fs::path dir =
      fs::temp_directory_path() /
      ("limbnav_reliability_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

// A child running `limbnav args...` with stdout on a pipe (read_fd) and
// stderr into a file.
struct Child {
  pid_t pid = -1;
  int read_fd = -1;
  fs::path stderr_path;
};

Child Spawn(const std::vector<std::string>& args, const std::string& name) {
  Child child;
  child.stderr_path = TempDir() / (name + ".stderr");
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  child.pid = ::fork();
  if (child.pid == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    const int err =
        ::open(child.stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(err, STDERR_FILENO);
    ::close(fds[0]);
    std::vector<char*> argv;
    std::string binary = LIMBNAV_BINARY;
    argv.push_back(binary.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(binary.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  child.read_fd = fds[0];
  return child;
}

// Everything left on the child's stdout, and its wait status.
int Wait(Child* child, std::string* out = nullptr) {
  char buffer[4096];
  ssize_t n;
  while ((n = ::read(child->read_fd, buffer, sizeof(buffer))) > 0) {
    if (out) out->append(buffer, static_cast<std::size_t>(n));
  }
  ::close(child->read_fd);
  int status = 0;
  ::waitpid(child->pid, &status, 0);
  return status;
}

// The first line on the child's stdout, waiting at most timeout_s (empty
// if none arrived: stdout not flushed line by line).
std::string FirstLine(const Child& child, double timeout_s) {
  std::string line;
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end) {
    pollfd p{child.read_fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char c;
    if (::read(child.read_fd, &c, 1) != 1) break;
    if (c == '\n') return line;
    line += c;
  }
  return "";
}

// Waits until pred() holds (polling every 20 ms) or timeout_s passes.
template <typename Pred>
bool WaitFor(Pred pred, double timeout_s) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return pred();
}

// Entries of dir whose name starts with prefix.
std::vector<fs::path> Entries(const fs::path& dir, const std::string& prefix) {
  std::vector<fs::path> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().filename().string().rfind(prefix, 0) == 0) {
      found.push_back(e.path());
    }
  }
  return found;
}

int CountFiles(const fs::path& dir, const std::string& prefix) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && name.find(".tmp-") == std::string::npos) {
      ++n;
    }
  }
  return n;
}

std::string RunLimbnav(const std::string& args, int* exit_code) {
  const std::string command =
      std::string(LIMBNAV_BINARY) + " " + args + " 2>&1";
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  char buffer[4096];
  while (std::fgets(buffer, sizeof(buffer), pipe)) out += buffer;
  const int status = ::pclose(pipe);
  *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

// Ctrl-C during simulate's rendering (29 frames, so that it is still
// rendering when the signal comes): exit 130, one line naming the
// signal, and neither the dataset nor its staging directory is left (they
// were left behind as out/X.tmp-PID-0, hundreds of MB).
TEST(Reliability, InterruptedSimulateLeavesNothing) {
  const fs::path out = TempDir() / "interrupted";
  Child child =
      Spawn({"simulate",
             "--frames",
             "0,30,60,90,120,150,180,210,240,270,300,330,360,390,420,450,480,"
             "510,540,570,600,630,660,690,720,750,780,810,840",
             "--out",
             out.string()},
            "sigint");
  const std::string staging_prefix =
      "interrupted.tmp-" + std::to_string(child.pid) + "-";
  ASSERT_TRUE(WaitFor(
      [&] { return !Entries(TempDir(), staging_prefix).empty(); }, 300.0))
      << "no staging directory appeared";
  // Some images under way.
  WaitFor(
      [&] {
        for (const fs::path& d : Entries(TempDir(), staging_prefix)) {
          if (fs::exists(d / "images")) return true;
        }
        return false;
      },
      60.0);
  ASSERT_EQ(::kill(child.pid, SIGINT), 0);
  std::string stdout_text;
  const int status = Wait(&child, &stdout_text);
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const std::string err = ReadFileToString(child.stderr_path);
  EXPECT_NE(err.find("limbnav simulate: interrupted (SIGINT)"),
            std::string::npos)
      << err;
  EXPECT_TRUE(Entries(TempDir(), "interrupted").empty());
}

// run's stage lines reach a pipe as they are printed (they arrived only at
// the end), and SIGTERM in the middle leaves no staging directory.
TEST(Reliability, RunFlushesStageLinesAndCleansUpOnSigterm) {
  const fs::path out = TempDir() / "run";
  Child child = Spawn({"run", "--out", out.string()}, "sigterm");
  const std::string first = FirstLine(child, 300.0);
  EXPECT_EQ(first.rfind("run: simulate:", 0), 0u) << "'" << first << "'";
  const std::string staging_prefix =
      "run.tmp-" + std::to_string(child.pid) + "-";
  EXPECT_TRUE(WaitFor(
      [&] { return !Entries(TempDir(), staging_prefix).empty(); }, 300.0));
  // The rendering's progress lines name the stage (one every 5 s).
  EXPECT_TRUE(WaitFor(
      [&] {
        return ReadFileToString(child.stderr_path)
                   .find("progress: run: simulate: ") != std::string::npos;
      },
      300.0))
      << ReadFileToString(child.stderr_path);
  ASSERT_EQ(::kill(child.pid, SIGTERM), 0);
  const int status = Wait(&child);
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 143);
  EXPECT_TRUE(Entries(TempDir(), "run").empty());
  EXPECT_NE(ReadFileToString(child.stderr_path)
                .find("limbnav run: interrupted (SIGTERM)"),
            std::string::npos);
}

// A small processed dataset (2 frames) shared by the tests below.
const fs::path& ProcessedDataset() {
  static const fs::path dir = [] {
    const fs::path d = TempDir() / "dataset";
    int code = -1;
    std::string out =
        RunLimbnav("simulate --quiet --frames 0,1 --out " + d.string(), &code);
    EXPECT_EQ(code, 0) << out;
    out = RunLimbnav(
        "process --quiet --dataset " + d.string() + " --images nominal", &code);
    EXPECT_EQ(code, 0) << out;
    return d;
  }();
  return dir;
}

std::string WithoutWallTime(const std::string& json) {
  return std::regex_replace(
      json, std::regex("\"wall_s\": [0-9.eE+-]+"), "\"wall_s\": -");
}

// A campaign killed with SIGKILL part-way and resumed gives the same
// summary.json (all but its wall time) and epochs.csv, and the same run
// files, as one that ran through.
TEST(Reliability, CampaignKilledAndResumedMatchesUninterrupted) {
  const fs::path& dataset = ProcessedDataset();
  const int runs = 600;
  const std::string common = "montecarlo --quiet --dataset " +
                             dataset.string() + " --images nominal --runs " +
                             std::to_string(runs);
  int code = -1;
  const fs::path whole = TempDir() / "mc_whole";
  std::string out =
      RunLimbnav(common + " --threads 1 --out " + whole.string(), &code);
  ASSERT_EQ(code, 0) << out;

  const fs::path resumed = TempDir() / "mc_resumed";
  int killed_at = 0;
  {
    Child child = Spawn({"montecarlo",
                         "--quiet",
                         "--dataset",
                         dataset.string(),
                         "--images",
                         "nominal",
                         "--runs",
                         std::to_string(runs),
                         "--threads",
                         "2",
                         "--out",
                         resumed.string()},
                        "sigkill");
    ASSERT_TRUE(WaitFor(
        [&] { return CountFiles(resumed / "runs", "run_") >= 20; }, 300.0));
    ASSERT_EQ(::kill(child.pid, SIGKILL), 0);
    const int status = Wait(&child);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;
    killed_at = CountFiles(resumed / "runs", "run_");
  }
  ASSERT_LT(killed_at, runs) << "the campaign finished before the kill";
  EXPECT_FALSE(fs::exists(resumed / "summary.json"));
  out = RunLimbnav(common + " --threads 2 --out " + resumed.string(), &code);
  ASSERT_EQ(code, 0) << out;
  // The resumed call found the killed one's runs and computed the rest.
  EXPECT_NE(out.find(std::to_string(killed_at) + " found, " +
                     std::to_string(runs - killed_at) + " computed"),
            std::string::npos)
      << out;
  EXPECT_EQ(WithoutWallTime(ReadFileToString(resumed / "summary.json")),
            WithoutWallTime(ReadFileToString(whole / "summary.json")));
  EXPECT_NE(ReadFileToString(whole / "summary.json").find("\"wall_s\""),
            std::string::npos);
  EXPECT_EQ(ReadFileToString(resumed / "epochs.csv"),
            ReadFileToString(whole / "epochs.csv"));
  int compared = 0;
  for (const auto& e : fs::directory_iterator(whole / "runs")) {
    EXPECT_EQ(ReadFileToString(e.path()),
              ReadFileToString(resumed / "runs" / e.path().filename()))
        << e.path();
    ++compared;
  }
  EXPECT_EQ(compared, runs);
  EXPECT_EQ(CountFiles(resumed / "runs", "run_"), runs);
  EXPECT_TRUE(Entries(resumed / "runs", "").size() == static_cast<size_t>(runs))
      << "temporaries left in runs/";
}

// `limbnav args` (stdout and stderr together in *out) with its exit code
// and peak resident memory [MiB] (wait4's rusage of that child alone).
int RunMeasured(const std::string& args,
                std::string* out,
                double* max_rss_mib) {
  const fs::path log = TempDir() / "measured.log";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string command = std::string("exec ") + LIMBNAV_BINARY + " " +
                                args + " > " + log.string() + " 2>&1";
    ::execl(
        "/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  rusage usage{};
  ::wait4(pid, &status, 0, &usage);
  *max_rss_mib = usage.ru_maxrss / 1024.0;
  *out = ReadFileToString(log);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A PNG whose header declares 20,000 x 20,000 px (a few bytes on disk):
// refused from the header, before 800 MB are decoded.
TEST(Reliability, HugePngIsRefusedFromItsHeader) {
  const fs::path& dataset = ProcessedDataset();
  const fs::path copy = TempDir() / "huge_png";
  fs::create_directories(copy / "images" / "nominal");
  fs::copy_file(dataset / "frames.csv", copy / "frames.csv");
  fs::copy_file(dataset / "calibration.yaml", copy / "calibration.yaml");
  std::string png("\x89PNG\r\n\x1a\n", 8);
  const unsigned char ihdr[] = {0, 0,    0,    13, 'I', 'H',  'D',  'R', 0,
                                0, 0x4e, 0x20, 0,  0,   0x4e, 0x20, 16,  0,
                                0, 0,    0,    0,  0,   0,    0};
  png.append(reinterpret_cast<const char*>(ihdr), sizeof(ihdr));
  WriteFileAtomic(copy / "images" / "nominal" / "0000.png", png);
  std::string out;
  double rss_mib = 0.0;
  const auto start = Clock::now();
  const int code = RunMeasured(
      "process --quiet --dataset " + copy.string() + " --images nominal",
      &out,
      &rss_mib);
  const double wall_s =
      std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("0000.png: 20000 x 20000 px, larger than the 8192 x "
                     "8192 px limbnav reads"),
            std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(copy / "results"));
  std::printf("20000 x 20000 PNG: refused in %.2f s, peak RSS %.0f MiB\n",
              wall_s,
              rss_mib);
}

// A limb points file of 10^7 lines (streamed through a named pipe, nothing
// on disk): refused once the 64 MiB limit is read, in bounded memory.
TEST(Reliability, TenMillionPointFileIsRefusedInBoundedMemory) {
  const fs::path fifo = TempDir() / "points.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // The writer gives up after 120 s if limbnav never opens the pipe, and
  // stops (SIGPIPE) when limbnav closes it.
  const std::string writer =
      "timeout 120 sh -c '(echo u_px,v_px; yes 512.25,300.125 | head -n "
      "10000000) > " +
      fifo.string() + "' 2>/dev/null &";
  ASSERT_EQ(std::system(writer.c_str()), 0);
  std::string out;
  double rss_mib = 0.0;
  const auto start = Clock::now();
  int code = RunMeasured("locate --points " + fifo.string() + " --camera " +
                             std::string(LIMBNAV_SOURCE_DIR) +
                             "/calibration/cameras/aastr_default.yaml",
                         &out,
                         &rss_mib);
  const double wall_s =
      std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("larger than 64 MiB, the limit for a limb points file"),
            std::string::npos)
      << out;
  // In memory at most the limit (a string that grew by doubling) and the
  // executable's own: far from the 10^7 points' gigabyte.
  EXPECT_LT(rss_mib, 400.0);
  std::printf("10^7-line points file: refused in %.2f s, peak RSS %.0f MiB\n",
              wall_s,
              rss_mib);
  fs::remove(fifo);
  // The points limit itself, on a file under the byte limit: 10^6 + 1
  // points of 4 bytes each.
  const fs::path many = TempDir() / "many_points.csv";
  {
    AtomicOutputFile file(many);
    file.stream() << "u_px,v_px\n";
    for (int i = 0; i <= 1000000; ++i) file.stream() << "1,2\n";
    file.Commit();
  }
  std::string out2;
  code = RunMeasured("locate --points " + many.string() + " --camera " +
                         std::string(LIMBNAV_SOURCE_DIR) +
                         "/calibration/cameras/aastr_default.yaml",
                     &out2,
                     &rss_mib);
  EXPECT_EQ(code, 2) << out2;
  EXPECT_NE(out2.find("more than 1000000 limb points"), std::string::npos)
      << out2;
  fs::remove(many);
}

// Every pixel of a frame lit (one full-width segment per row, as the STR
// reports a saturated row): the frame is processed in bounded time and
// reported as failed, not as a Moon.
TEST(Reliability, FrameWithEveryPixelLitIsProcessedAndReported) {
  const std::string example =
      std::string(LIMBNAV_SOURCE_DIR) + "/datasets/examples/recorded";
  const fs::path segments = TempDir() / "lit.segments.csv";
  {
    AtomicOutputFile file(segments);
    file.stream() << "frame,row,col_start,length\n";
    for (int row = 0; row < 1024; ++row) {
      file.stream() << "0," << row << ",0,1024\n";
    }
    file.Commit();
  }
  const fs::path out = TempDir() / "lit";
  std::string text;
  double rss_mib = 0.0;
  const auto start = Clock::now();
  const int code = RunMeasured(
      "process --quiet --dataset " + example +
          " --images seq --pipeline overexposed --frame_exposure_ms 200 "
          "--frames 0 --segments " +
          segments.string() + " --out " + out.string(),
      &text,
      &rss_mib);
  const double wall_s =
      std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_EQ(code, 0) << text;
  EXPECT_NE(text.find("0 of 1 frames ok"), std::string::npos) << text;
  const std::string csv = ReadFileToString(out / "measurements.csv");
  // The chain saw the 1024 segments and found no edge among them.
  EXPECT_NE(csv.find("\n0,too_few_points,1024,0,"), std::string::npos) << csv;
  std::printf("every pixel lit: processed in %.2f s, peak RSS %.0f MiB\n",
              wall_s,
              rss_mib);
}

}  // namespace
}  // namespace limbnav
