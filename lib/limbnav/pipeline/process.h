// `limbnav process`: a dataset directory -> DIR/results/<set>-<config>/
// measurements.csv (+ limb_points/, overlays/), the library side
// (DESIGN.md "Data flow"; the per-frame chain is limb_chain.h, the files
// measurements_io.h).
//
// Inputs, per frame of DIR/frames.csv (sun_in_cam: attitude knowledge):
//   images      DIR/images/<set>/NNNN.png (default), read out as the STR
//               would (segments with the scenario's STR options, windows at
//               the positions the chain requests);
//   segments    recorded STR segments instead: one multi-frame file or a
//               directory of NNNN.segments.csv (str/str_io.h), with
//               optionally windows (a file or NNNN.windows.csv files) for
//               the nominal pipeline;
//   limb points recorded limb points (a directory of NNNN.csv, the
//               limb_points format): only the estimate is run, e.g. with a
//               perturbed camera.
// DIR/scenario.yaml gives the camera (unless camera_file is set: the chain
// then runs with that camera, e.g. a perturbed calibration), the STR
// segment options and the sensor/optics calibration the over-exposure
// model uses; DIR/images/imaging.csv gives the exposure of each frame (STR
// telemetry). The epoch of each frame gives the Sun-Moon distance
// (ephemeris). No truth column is read for the estimate; overlays draw the
// true limb when frames.csv has it (a picture for reports only, drawn after
// the estimate).
//
// Frames whose input is missing or unreadable get a status row ("no_input"
// or "bad_input" with the reason); per-frame failures never stop the run.
#ifndef LIMBNAV_PIPELINE_PROCESS_H_
#define LIMBNAV_PIPELINE_PROCESS_H_

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "limbnav/pipeline/limb_chain.h"

namespace limbnav {

struct ProcessOptions {
  std::filesystem::path dataset_dir;  // DIR
  std::string set = "nominal";        // images/<set>: nominal | overexposed
  std::string config = "default";     // paper | default
  // Pipeline: "" = the set's (nominal -> segments then windows,
  // overexposed -> segments only); or "nominal" / "overexposed".
  std::string pipeline;
  // Camera of the chain; empty = DIR/scenario.yaml's camera.
  std::filesystem::path camera_file;
  // Recorded STR outputs (file or directory) instead of images.
  std::filesystem::path segments;
  std::filesystem::path windows;
  // Recorded limb points (directory of NNNN.csv): estimate only.
  std::filesystem::path limb_points;
  // Output directory; empty = DIR/results/<set>-<config>.
  std::filesystem::path out_dir;
  // Frames to process; empty = every frame of frames.csv with input.
  std::vector<int> frames;
  // Christian-Robinson solver: "" = the config's, or tls | ols |
  // bias_compensated (also "bcls").
  std::string solver;
  // Over-exposure correction: -1 = the config's, 0 = off, 1 = on.
  int correct_overexposure = -1;
  // Limb topography correction with the shape model (limb_chain.h
  // NavigationShapeModel): -1 = the config's, 0 = off, 1 = on.
  int correct_topography = -1;
  // Limb-profile correction of the windows' points (limb_chain.h): -1 = the
  // config's, 0 = off, 1 = on.
  int correct_limb_profile = -1;
  // Windows kept this far from the two ends of the lit half-limb (the
  // junctions with the terminator) [deg]: < 0 = the config's (15; ip
  // WindowsCycleOptions::junction_margin_rad), else in [0, 90).
  double window_junction_margin_deg = -1.0;
  bool write_limb_points = true;    // limb_points/NNNN.csv of the ok frames
  std::vector<int> overlay_frames;  // overlays/NNNN.png (image input only)
  int threads = 1;                  // frames in parallel (0 = all cores)
  bool quiet = true;                // no progress bar
  // ProcessCommand only: after the stage, evaluate the results against
  // the truth columns of frames.csv (evaluate.h: evaluation.csv/.md in the
  // output directory) when they exist. A report step: the estimates are
  // already written.
  bool evaluate = false;

  // Throws limbnav::Error naming the bad field.
  void Check() const;
};

struct ProcessSummary {
  std::filesystem::path out_dir;
  std::filesystem::path measurements_csv;
  int frames = 0;
  int ok = 0;
  std::map<std::string, int> statuses;  // status -> frames
  // Chain time per frame over the ok frames [us]: median, mean, max, and
  // the mean of each stage.
  double time_median_us = 0.0;
  double time_mean_us = 0.0;
  double time_max_us = 0.0;
  double str_mean_us = 0.0, segments_mean_us = 0.0, windows_mean_us = 0.0,
         correction_mean_us = 0.0, estimate_mean_us = 0.0;
  double decode_mean_us = 0.0;  // PNG decoding, not in the chain time
  double wall_s = 0.0;
  std::string Format() const;  // a few lines for the CLI
};

// The chain options for a dataset: MakeLimbChainOptions(config, pipeline)
// with the STR, sensor and optics calibration of DIR/scenario.yaml and the
// option overrides. Exposed for benchmarks and tests.
LimbChainOptions LimbChainOptionsForDataset(const ProcessOptions& options);

// Runs the stage; throws limbnav::Error for bad options or unreadable
// dataset-level files (scenario, frames.csv, a multi-frame STR file).
ProcessSummary RunProcess(const ProcessOptions& options);

// The CLI entry point: RunProcess, then the summary on stdout (and the
// evaluation with options.evaluate). Returns 0 (per-frame failures are
// statuses in the file); errors are thrown.
int ProcessCommand(const ProcessOptions& options);

}  // namespace limbnav

#endif  // LIMBNAV_PIPELINE_PROCESS_H_
