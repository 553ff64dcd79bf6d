// The table of subcommands.
#include "apps/command.h"

namespace limbnav {

int SimulateMain();
int RunMain();
int DesignArcMain();
int FilterMain();
int LocateMain();
int ProcessMain();
int MonteCarloMain();
int BatchMain();
int CalibrateMain();

// The filter's tuning flags (apps/common_flags.cc), read by every command
// that builds FilterOptionsFromFlags and uses all of them.
#define LIMBNAV_FILTER_TUNING_FLAGS                                            \
  "bias_sigma_km,bias_tau_h,acc_sigma_kms2,acc_tau_h,consider_radius_bias_px," \
  "consider_sun_offset_px,estimate_radius_bias,radius_bias_tau_h"

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"simulate",
       "simulate the STR's view along the scenario: trajectory, frames, "
       "images, STR outputs",
       "apps/simulate.cc",
       &SimulateMain,
       "out"},
      {"design-arc",
       "find the epoch and halo start phase giving a wanted range span and "
       "phase angles",
       "apps/design_arc.cc",
       &DesignArcMain},
      {"process",
       "the limb chain: images or STR outputs -> measurements.csv "
       "(position and covariance per frame)",
       "apps/process.cc",
       &ProcessMain,
       "dataset,images,config,calibration,frames,threads,out"},
      {"filter",
       "one EKF run over a dataset's measurements (truth not needed)",
       "apps/filter.cc",
       &FilterMain,
       "pipeline,out," LIMBNAV_FILTER_TUNING_FLAGS},
      {"montecarlo",
       "Monte Carlo campaign of the image chain over a processed dataset "
       "(Table 1 draws, re-estimation, EKF): summary.json, epochs.csv",
       "apps/montecarlo.cc",
       &MonteCarloMain,
       "dataset,images,config,calibration,threads,edge_sigma_px,"
       "covariance_from_points,correct_topography,exposure_sweep,"
       "out," LIMBNAV_FILTER_TUNING_FLAGS},
      {"batch",
       "the whole arc as one least-squares problem over a dataset's limb "
       "points: trajectory and in-flight calibration (batch.json, "
       "trajectory.csv/.oem, calibration.yaml)",
       "apps/batch.cc",
       &BatchMain,
       "dataset,images,config,calibration,limb_points,measurements,pipeline,"
       "out,acc_sigma_kms2,acc_tau_h"},
      {"calibrate",
       "in-flight calibration: the batch for each requested calibration "
       "group alone and all together (calibrate.csv/.md, calibration.yaml)",
       "apps/calibrate.cc",
       &CalibrateMain,
       "dataset,images,config,calibration,limb_points,measurements,pipeline,"
       "out,acc_sigma_kms2,acc_tau_h,dynamics,multiple_shooting,"
       "attitude_nuisance,huber_sigma,max_iterations,acc_segment_h,"
       "inflate_correlated,terrain_offsets,terrain_points,sun_offset,"
       "radius_bias_segment_h,"
       "radius_bias_drift_px"},
      {"locate",
       "Moon position and covariance from limb points in pixels (JSON)",
       "apps/locate.cc",
       &LocateMain,
       "out"},
      {"run",
       "the whole chain on the embedded default scenario (simulate, ...)",
       "apps/run.cc",
       &RunMain,
       "out,overwrite"},
  };
  return commands;
}

}  // namespace limbnav
