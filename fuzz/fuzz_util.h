// Helpers shared by the fuzz targets (docs/fuzzing.md).
//
// A target's contract: every input either parses or makes the reader throw
// limbnav::Error (a message naming the file, line or field, which the CLI
// prints on one line). Any other exception escapes to libFuzzer, which
// reports it as a crash, like an ASan or UBSan report or a failed
// LIMBNAV_FUZZ_CHECK (an invariant such as a round trip).
#ifndef LIMBNAV_FUZZ_FUZZ_UTIL_H_
#define LIMBNAV_FUZZ_FUZZ_UTIL_H_

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "limbnav/util/error.h"

// Aborts with the condition and the location when an invariant fails.
#define LIMBNAV_FUZZ_CHECK(cond)                                       \
  do {                                                                 \
    if (!(cond)) {                                                     \
      std::fprintf(stderr, "%s:%d: fuzz invariant failed: %s\n",       \
                   __FILE__, __LINE__, #cond);                         \
      std::abort();                                                    \
    }                                                                  \
  } while (0)

namespace limbnav::fuzz {

inline std::string AsText(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Writes the input to this process's scratch file (in /dev/shm when there
// is one, so that readers taking a path cost no disk I/O) and returns its
// path. The file is reused by every input of the run and removed at exit.
inline const std::filesystem::path& WriteScratch(const uint8_t* data,
                                                 size_t size,
                                                 const std::string& suffix) {
  static const std::filesystem::path path = [&] {
    const std::filesystem::path dir = std::filesystem::is_directory("/dev/shm")
                                          ? std::filesystem::path("/dev/shm")
                                          : std::filesystem::temp_directory_path();
    std::string name = "limbnav_fuzz_";
    name.append(std::to_string(::getpid())).append(suffix);
    return dir / name;
  }();
  static const bool registered = [] {
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove(path, ec);
    });
    return true;
  }();
  (void)registered;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data),
            static_cast<std::streamsize>(size));
  out.close();
  LIMBNAV_FUZZ_CHECK(out.good());
  return path;
}

// Runs `f`; an expected rejection (limbnav::Error) returns false.
template <typename F>
bool Accepts(F&& f) {
  try {
    f();
    return true;
  } catch (const limbnav::Error&) {
    return false;
  }
}

}  // namespace limbnav::fuzz

#endif  // LIMBNAV_FUZZ_FUZZ_UTIL_H_
