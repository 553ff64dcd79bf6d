// Flags shared by several subcommands, and their helpers.
#ifndef LIMBNAV_APPS_COMMON_FLAGS_H_
#define LIMBNAV_APPS_COMMON_FLAGS_H_

#include <gflags/gflags.h>

#include <string>

#include "limbnav/sim/scenario.h"

DECLARE_bool(quiet);
DECLARE_string(out);

namespace limbnav {

// The scenario named by --scenario (a file), or the embedded default.
Scenario ScenarioFromFlag(const std::string& path);
// Refuses positional arguments (all inputs are flags).
void RequireNoPositionalArgs(const char* command);
// --covariance_from_points: 1 yes, 0 no, -1 auto (the configuration's
// choice: yes for default, no for paper). Throws limbnav::Error for any
// other value.
int CovarianceFromPointsFlag();

}  // namespace limbnav

#endif  // LIMBNAV_APPS_COMMON_FLAGS_H_
