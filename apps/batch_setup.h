// What `limbnav batch` and `limbnav calibrate` share: the batch's flags
// (defined in apps/batch.cc) turned into BatchOptions, and the dataset's
// frames, limb points and calibration file loaded (knowledge only).
#ifndef LIMBNAV_APPS_BATCH_SETUP_H_
#define LIMBNAV_APPS_BATCH_SETUP_H_

#include <filesystem>
#include <string>
#include <vector>

#include "limbnav/batch/batch.h"
#include "limbnav/batch/batch_io.h"
#include "limbnav/io/calibration.h"

namespace limbnav {

struct BatchSetup {
  std::filesystem::path dir;      // --dataset
  std::filesystem::path results;  // DIR/results/<images>-<config>
  std::filesystem::path frames_csv;
  std::filesystem::path calibration_path;
  SensorCalibration calibration;
  BatchOptions options;
  std::vector<BatchFrame> frames;
  BatchInputSummary input;
  // --stars: the dataset's star frames, identified (empty without).
  std::vector<BatchStarFrame> star_frames;
  StarInputSummary star_input;
  // --sun_offset: frames whose points were moved.
  int sun_offset_frames = 0;
  // --terrain_points: frames whose points were moved onto the sphere's
  // limb, and the points' mean and largest shift [px].
  int terrain_frames_moved = 0;
  double terrain_mean_shift_px = 0.0;
  double terrain_max_shift_px = 0.0;
};

// Validates the flags (limbnav::Error naming the flag) and loads the inputs.
BatchSetup BatchSetupFromFlags(const char* command);

// An output directory that a command replaces as a whole (batch/,
// calibrate/): refused (limbnav::Error naming it and the first other
// entry) when it exists and holds anything but the command's own outputs
// `names`, so that --out pointing at a user's directory never deletes it.
void RequireReplaceableOutputDir(const std::filesystem::path& out,
                                 const std::vector<std::string>& names);

// --batch_params' group=mode list into options.
void ParseBatchParams(const std::string& text, BatchOptions* options);

}  // namespace limbnav

#endif  // LIMBNAV_APPS_BATCH_SETUP_H_
