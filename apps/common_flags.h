// Flags shared by several subcommands, and their helpers.
#ifndef LIMBNAV_APPS_COMMON_FLAGS_H_
#define LIMBNAV_APPS_COMMON_FLAGS_H_

#include <gflags/gflags.h>

#include <string>
#include <vector>

#include "limbnav/filter/ekf.h"
#include "limbnav/sim/scenario.h"

DECLARE_bool(quiet);
DECLARE_string(out);

namespace limbnav {

// The scenario named by --scenario (a file), or the embedded default.
Scenario ScenarioFromFlag(const std::string& path);
// Refuses positional arguments (all inputs are flags).
void RequireNoPositionalArgs(const char* command);
// Checks the flags that name a dataset's processed result: --dataset set,
// --images a folder name (no '/'), --config paper or default; throws
// limbnav::Error naming the flag.
void RequireDatasetImagesConfig(const std::string& dataset,
                                const std::string& images,
                                const std::string& config);
// --covariance_from_points: 1 yes, 0 no, -1 auto (the configuration's
// choice: yes for default, no for paper). Throws limbnav::Error for any
// other value.
int CovarianceFromPointsFlag();
// The comma-separated numbers of flag --<flag> (e.g. "10,20,50"); throws
// limbnav::Error naming the flag and the item that is not a number.
std::vector<double> ParseNumberListFlag(const char* flag,
                                        const std::string& text);
// FilterOptions defaults with the tuning flags (--bias_sigma_km,
// --bias_tau_h, --acc_sigma_kms2, --acc_tau_h, --consider_radius_bias_px)
// applied for limb-chain configuration `config` on pipeline `pipeline`
// (nominal or overexposed); checked.
FilterOptions FilterOptionsFromFlags(const std::string& config,
                                     const std::string& pipeline);

}  // namespace limbnav

#endif  // LIMBNAV_APPS_COMMON_FLAGS_H_
