// Shared by the Monte Carlo tests and the MPI check program: summary.json
// without its wall_s line, the only line that depends on the machine's
// speed, for comparing campaigns byte for byte.
#ifndef LIMBNAV_MC_MC_TEST_UTIL_H_
#define LIMBNAV_MC_MC_TEST_UTIL_H_

#include <filesystem>
#include <string>

#include "limbnav/util/file.h"

namespace limbnav {
namespace testing_util {

inline std::string WithoutWallTime(const std::string& summary_json) {
  std::string out;
  std::size_t start = 0;
  while (start < summary_json.size()) {
    const std::size_t end = summary_json.find('\n', start);
    const std::string line = summary_json.substr(start, end - start + 1);
    if (line.find("\"wall_s\"") == std::string::npos) out += line;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

// DIR2/summary.json of a campaign directory, without wall_s.
inline std::string SummaryWithoutWallTime(const std::filesystem::path& dir) {
  return WithoutWallTime(ReadFileToString(dir / "summary.json"));
}

}  // namespace testing_util
}  // namespace limbnav

#endif  // LIMBNAV_MC_MC_TEST_UTIL_H_
