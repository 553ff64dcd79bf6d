// limbnav filter: one EKF run over a dataset's measurements (truth-free
// inputs allowed: a recorded sequence has no truth). See
// lib/limbnav/filter/nav_input.h and docs/filter.md.
#include <gflags/gflags.h>

#include <cstdio>

#include "apps/command.h"
#include "apps/common_flags.h"
#include "limbnav/eval/filter_evaluation.h"
#include "limbnav/filter/nav_input.h"
#include "limbnav/io/calibration.h"
#include "limbnav/pipeline/process.h"
#include "limbnav/util/error.h"

DECLARE_string(pipeline);

DEFINE_string(dataset, "", "Dataset directory DIR (with frames.csv).");
DEFINE_string(images,
              "nominal",
              "Image set: a folder name under DIR/images (nominal, "
              "overexposed, or a recorded set's).");
DEFINE_string(calibration,
              "",
              "The sensor's calibration file (default: DIR/calibration.yaml; "
              "docs/calibration.md): the chain's and the filter's whole "
              "knowledge of the camera, mounting and sensor.");
DEFINE_string(config, "default", "Limb-chain configuration: paper or default.");
DEFINE_string(measurements,
              "",
              "measurements.csv (default: DIR/results/<images>-<config>/"
              "measurements.csv).");
DEFINE_double(edge_sigma_px,
              0.0,
              "Edge-noise sigma scaling the estimator covariance [px] "
              "(default: 1 for nominal, 50 for overexposed, as in the study). "
              "With --covariance_from_points, a factor on the points' own "
              "scatter (default 1).");
DEFINE_string(covariance_from_points,
              "auto",
              "Scale each measurement's covariance by its sigma_px_est (the "
              "points' own scatter, a measurements.csv column) instead of a "
              "fixed edge sigma: yes, no, or auto (yes for --config default, "
              "no for paper, the study's fixed sigmas).");

namespace limbnav {

int FilterMain() {
  RequireNoPositionalArgs("filter");
  RequireDatasetImagesConfig(FLAGS_dataset, FLAGS_images, FLAGS_config);
  const std::filesystem::path dir(FLAGS_dataset);
  const std::filesystem::path results =
      dir / "results" / (FLAGS_images + "-" + FLAGS_config);
  const std::string pipeline = PipelineForSet(FLAGS_images, FLAGS_pipeline);
  FilterFilesOptions options;
  options.filter = FilterOptionsFromFlags(FLAGS_config, pipeline);
  // Flags first (a bad flag is named before any file is read).
  const SensorCalibration calibration =
      LoadCalibrationFile(CalibrationPathFor(dir, FLAGS_calibration));
  ApplyCalibration(calibration, &options);
  options.frames_csv = dir / "frames.csv";
  options.measurements_csv = FLAGS_measurements.empty()
                                 ? results / "measurements.csv"
                                 : std::filesystem::path(FLAGS_measurements);
  options.ekf_csv = FLAGS_out.empty()
                        ? results / "ekf.csv"
                        : std::filesystem::path(FLAGS_out) / "ekf.csv";
  const int from_points = CovarianceFromPointsFlag();
  options.covariance_from_points =
      from_points == 1 || (from_points == -1 && FLAGS_config == "default");
  options.filter.edge_sigma_px =
      FLAGS_edge_sigma_px > 0.0
          ? FLAGS_edge_sigma_px
          : (options.covariance_from_points
                 ? 1.0
                 : (pipeline == "overexposed" ? 50.0 : 1.0));
  options.threads = 0;
  options.Check();
  const FilterFilesSummary s = RunFilterFiles(options);
  std::printf(
      "filter: %s: %d epochs, %d measurements, %d updates, %d gated -> %s\n",
      FilterStatusName(s.status),
      s.epochs,
      s.measurements,
      s.updates,
      s.gated,
      options.ekf_csv.string().c_str());
  // A report: the truth columns, when the dataset has them, are read
  // after the filter has run.
  const FilterTruthSummary truth =
      EvaluateFilterAgainstTruth(options.frames_csv, s);
  if (truth.has_truth) {
    std::printf(
        "  position error: rms %.2f km after 12 h, %.2f km at the end\n",
        truth.position_rms_after_12h_km,
        truth.final_position_error_km);
  }
  if (s.status != FilterStatus::kOk) {
    std::fprintf(stderr, "limbnav filter: %s\n", s.message.c_str());
    return kExitNoEstimate;
  }
  return 0;
}

}  // namespace limbnav
