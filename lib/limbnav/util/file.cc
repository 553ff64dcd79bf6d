#include "limbnav/util/file.h"

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "limbnav/util/error.h"
#include "limbnav/util/staging.h"

namespace limbnav {

namespace {

// What an interrupt must remove: the uncommitted temporaries (files and
// staging directories) of this process. Every change of a directory entry
// by AtomicOutputFile and StagingDirectory (create, rename, remove) holds
// the mutex, and the interrupt thread holds it from its cleanup to _exit,
// so no writer can recreate what it removed or publish a half-made result
// under it.
struct InterruptRegistry {
  std::mutex mutex;
  std::map<std::string, int> paths;  // path -> how many registered it
};

InterruptRegistry& Registry() {
  static InterruptRegistry* registry = new InterruptRegistry;  // never freed:
  return *registry;  // the interrupt thread may use it during exit
}

// Call with the registry's mutex held.
void RegisterLocked(const std::filesystem::path& path) {
  ++Registry().paths[path.string()];
}
void UnregisterLocked(const std::filesystem::path& path) {
  auto it = Registry().paths.find(path.string());
  if (it != Registry().paths.end() && --it->second <= 0) {
    Registry().paths.erase(it);
  }
}

// The pid in a temporary's name "<stem>.tmp-<pid>-<n>", or -1 when the name
// is not one.
long TemporaryPid(const std::string& name) {
  const std::size_t at = name.rfind(".tmp-");
  if (at == std::string::npos) return -1;
  const std::string rest = name.substr(at + 5);
  const std::size_t dash = rest.find('-');
  if (dash == std::string::npos || dash == 0 || dash + 1 == rest.size() ||
      rest.find_first_not_of("0123456789-") != std::string::npos ||
      rest.find('-', dash + 1) != std::string::npos) {
    return -1;
  }
  return std::strtol(rest.substr(0, dash).c_str(), nullptr, 10);
}

bool ProcessRunning(long pid) {
  if (pid == static_cast<long>(::getpid())) return true;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

// Removes or restores one stale temporary; returns 1 if it did.
int CleanStaleEntry(const std::filesystem::path& entry, bool quiet) {
  const std::string name = entry.filename().string();
  const long pid = TemporaryPid(name);
  if (pid <= 0 || ProcessRunning(pid)) return 0;
  std::error_code ec;
  const std::size_t at = name.rfind(".tmp-");
  const std::string stem = name.substr(0, at);
  // A final directory moved aside by a Commit that never finished.
  if (stem.size() > 4 && stem.compare(stem.size() - 4, 4, ".old") == 0) {
    const std::filesystem::path final_path =
        entry.parent_path() / stem.substr(0, stem.size() - 4);
    if (!std::filesystem::exists(final_path, ec)) {
      std::filesystem::rename(entry, final_path, ec);
      if (!ec) {
        if (!quiet) {
          std::fprintf(stderr,
                       "limbnav: restored %s, moved aside by process %ld "
                       "that stopped before replacing it\n",
                       final_path.string().c_str(),
                       pid);
        }
        return 1;
      }
    }
  }
  const std::uintmax_t removed = std::filesystem::remove_all(entry, ec);
  if (ec || removed == 0) return 0;
  if (!quiet) {
    std::fprintf(stderr,
                 "limbnav: removed %s, left unfinished by process %ld "
                 "(no longer running)\n",
                 entry.string().c_str(),
                 pid);
  }
  return 1;
}

// "out/ds/" and "out/./ds" name the directory "out/ds", whose temporaries
// are "out/ds.tmp-*" (not inside it).
std::filesystem::path WithoutTrailingSlash(const std::filesystem::path& p) {
  std::filesystem::path n = p.lexically_normal();
  if (!n.has_filename() && n.has_parent_path()) n = n.parent_path();
  return n;
}

}  // namespace

int RemoveStaleTemporaries(const std::filesystem::path& final_path_in,
                           bool quiet) {
  const std::filesystem::path final_path = WithoutTrailingSlash(final_path_in);
  if (final_path.filename().empty() || final_path.filename() == "." ||
      final_path.filename() == "..") {
    return 0;
  }
  const std::filesystem::path dir = final_path.has_parent_path()
                                        ? final_path.parent_path()
                                        : std::filesystem::path(".");
  const std::string name = final_path.filename().string();
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return 0;
  std::vector<std::filesystem::path> entries;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(name + ".tmp-", 0) == 0 ||
        n.rfind(name + ".old.tmp-", 0) == 0) {
      entries.push_back(e.path());
    }
  }
  // Restores (".old") before removals, so a restored directory is not
  // mistaken for missing.
  std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
    return (a.string().find(".old.tmp-") != std::string::npos) >
           (b.string().find(".old.tmp-") != std::string::npos);
  });
  std::lock_guard<std::mutex> lock(Registry().mutex);
  int n = 0;
  for (const auto& e : entries) n += CleanStaleEntry(e, quiet);
  return n;
}

int RemoveStaleTemporariesIn(const std::filesystem::path& dir, bool quiet) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return 0;
  std::vector<std::filesystem::path> entries;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (TemporaryPid(e.path().filename().string()) > 0) {
      entries.push_back(e.path());
    }
  }
  std::lock_guard<std::mutex> lock(Registry().mutex);
  int n = 0;
  for (const auto& e : entries) n += CleanStaleEntry(e, quiet);
  return n;
}

void InstallInterruptCleanup(const std::string& program) {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::thread([signals, program] {
    int signal = 0;
    if (sigwait(&signals, &signal) != 0) return;
    InterruptRegistry& r = Registry();
    r.mutex.lock();  // held until _exit: no writer publishes after this
    int removed = 0;
    for (const auto& [path, count] : r.paths) {
      std::error_code ec;
      if (std::filesystem::remove_all(path, ec) > 0) ++removed;
    }
    std::fprintf(stderr,
                 "%s: interrupted (%s); removed %d unfinished output%s, "
                 "completed outputs are kept\n",
                 program.c_str(),
                 signal == SIGINT    ? "SIGINT"
                 : signal == SIGTERM ? "SIGTERM"
                                     : "SIGHUP",
                 removed,
                 removed == 1 ? "" : "s");
    std::fflush(stderr);
    std::_Exit(128 + signal);
  }).detach();
}

RemoveOnInterrupt::RemoveOnInterrupt(const std::filesystem::path& path)
    : path_(path) {
  std::lock_guard<std::mutex> lock(Registry().mutex);
  RegisterLocked(path_);
}

RemoveOnInterrupt::~RemoveOnInterrupt() {
  std::lock_guard<std::mutex> lock(Registry().mutex);
  UnregisterLocked(path_);
}

StagingDirectory::StagingDirectory(const std::filesystem::path& final_dir)
    : final_(WithoutTrailingSlash(final_dir)), path_(TemporaryPathFor(final_)) {
  RemoveStaleTemporaries(final_);
  std::lock_guard<std::mutex> lock(Registry().mutex);
  std::error_code ec;
  std::filesystem::create_directories(path_, ec);
  LIMBNAV_REQUIRE(!ec,
                  path_.string() << ": cannot create (" << ec.message() << ")");
  RegisterLocked(path_);
}

StagingDirectory::~StagingDirectory() {
  if (committed_) return;
  std::lock_guard<std::mutex> lock(Registry().mutex);
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
  UnregisterLocked(path_);
}

void StagingDirectory::Commit() {
  std::filesystem::path old;
  {
    std::lock_guard<std::mutex> lock(Registry().mutex);
    std::error_code ec;
    if (std::filesystem::exists(final_)) {
      old = TemporaryPathFor(final_.string() + ".old");
      std::filesystem::rename(final_, old, ec);
      LIMBNAV_REQUIRE(!ec,
                      final_.string()
                          << ": cannot move aside (" << ec.message() << ")");
    }
    std::filesystem::rename(path_, final_, ec);
    if (ec && !old.empty()) {
      std::error_code restore;
      std::filesystem::rename(old, final_, restore);
    }
    LIMBNAV_REQUIRE(!ec,
                    final_.string() << ": cannot rename staging dir ("
                                    << ec.message() << ")");
    committed_ = true;
    UnregisterLocked(path_);
  }
  // Killed here, the moved-aside directory is removed by the next
  // RemoveStaleTemporaries (final_ exists).
  if (!old.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(old, ec);
  }
}

std::string ReadFileToString(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  LIMBNAV_REQUIRE(in.good(),
                  path.string() << ": cannot open for reading ("
                                << std::strerror(errno) << ")");
  std::ostringstream os;
  os << in.rdbuf();
  LIMBNAV_REQUIRE(!in.bad(), path.string() << ": read error");
  return os.str();
}

std::filesystem::path TemporaryPathFor(const std::filesystem::path& path) {
  static std::atomic<long> counter{0};
  std::filesystem::path tmp = path;
  tmp += ".tmp-" + std::to_string(::getpid()) + "-" +
         std::to_string(counter.fetch_add(1));
  return tmp;
}

void WriteFileAtomic(const std::filesystem::path& path,
                     const std::string& content) {
  AtomicOutputFile file(path);
  file.stream().write(content.data(),
                      static_cast<std::streamsize>(content.size()));
  file.Commit();
}

AtomicOutputFile::AtomicOutputFile(const std::filesystem::path& path)
    : path_(path), tmp_path_(TemporaryPathFor(path)) {
  std::lock_guard<std::mutex> lock(Registry().mutex);
  if (path_.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(path_.parent_path(), ec);
    LIMBNAV_REQUIRE(!ec,
                    path_.parent_path().string()
                        << ": cannot create directory (" << ec.message()
                        << ")");
  }
  stream_.open(tmp_path_, std::ios::binary | std::ios::trunc);
  LIMBNAV_REQUIRE(stream_.good(),
                  tmp_path_.string() << ": cannot open for writing ("
                                     << std::strerror(errno) << ")");
  RegisterLocked(tmp_path_);
}

AtomicOutputFile::~AtomicOutputFile() {
  if (!committed_) {
    stream_.close();
    std::lock_guard<std::mutex> lock(Registry().mutex);
    std::error_code ec;
    std::filesystem::remove(tmp_path_, ec);
    UnregisterLocked(tmp_path_);
  }
}

void AtomicOutputFile::Commit() {
  stream_.flush();
  LIMBNAV_REQUIRE(stream_.good(), tmp_path_.string() << ": write error");
  stream_.close();
  LIMBNAV_REQUIRE(!stream_.fail(), tmp_path_.string() << ": write error");
  std::lock_guard<std::mutex> lock(Registry().mutex);
  std::error_code ec;
  std::filesystem::rename(tmp_path_, path_, ec);
  LIMBNAV_REQUIRE(!ec,
                  path_.string() << ": cannot rename from temporary file ("
                                 << ec.message() << ")");
  committed_ = true;
  UnregisterLocked(tmp_path_);
}

}  // namespace limbnav
