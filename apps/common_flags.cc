#include "apps/common_flags.h"

#include "apps/command.h"
#include "limbnav/util/error.h"

DEFINE_bool(quiet, false, "No progress output on stderr.");
// Defined with the filter command (apps/filter.cc), shared by montecarlo.
DECLARE_string(covariance_from_points);
DEFINE_string(
    out,
    "",
    "Output: the dataset directory (simulate, run: default out/default) "
    "or result file/directory of the command.");

namespace limbnav {

Scenario ScenarioFromFlag(const std::string& path) {
  return path.empty() ? DefaultScenario() : LoadScenarioFile(path);
}

void RequireNoPositionalArgs(const char* command) {
  LIMBNAV_REQUIRE(PositionalArgs().empty(),
                  "unexpected argument '" << PositionalArgs().front()
                                          << "' (see `limbnav " << command
                                          << " --help`)");
}

int CovarianceFromPointsFlag() {
  const std::string& v = FLAGS_covariance_from_points;
  LIMBNAV_REQUIRE(v == "yes" || v == "no" || v == "auto",
                  "--covariance_from_points: expected yes, no or auto, got '"
                      << v << "'");
  return v == "auto" ? -1 : (v == "yes" ? 1 : 0);
}

}  // namespace limbnav
