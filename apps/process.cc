// limbnav process: the limb chain over a dataset (images or recorded STR
// outputs) -> DIR/results/<set>-<config>/measurements.csv, limb_points/,
// overlays/. See lib/limbnav/pipeline/process.h and docs/process.md.
#include "limbnav/pipeline/process.h"

#include <gflags/gflags.h>

#include <cmath>
#include <cstdio>
#include <iostream>

#include "apps/common_flags.h"
#include "limbnav/eval/evaluate.h"
#include "limbnav/io/frames_csv.h"
#include "limbnav/util/error.h"

DECLARE_string(dataset);
DECLARE_string(images);
DECLARE_string(config);
DECLARE_string(frames);
DECLARE_string(calibration);
DECLARE_int32(threads);

DEFINE_string(segments,
              "",
              "Recorded STR segments instead of images: a segments file "
              "(all frames) or a directory of NNNN.segments.csv.");
DEFINE_string(windows, "", "Recorded STR windows file(s), with --segments.");
DEFINE_string(overlay,
              "",
              "Frames to draw diagnostic overlays for, e.g. 0,432,864 "
              "(results/<set>-<config>/overlays/NNNN.png).");
DEFINE_string(solver,
              "",
              "Christian-Robinson solver: tls, ols or bias_compensated "
              "(also written bcls) (default: the configuration's).");

DEFINE_string(pipeline,
              "",
              "nominal (segments then windows) or overexposed (segments only); "
              "default: the image set's.");
DEFINE_string(limb_points,
              "",
              "Recorded limb points (a directory of NNNN.csv): only the "
              "position estimate is run.");
DEFINE_int32(correct_overexposure,
             -1,
             "Over-exposure spread correction: 1 on, 0 off, -1 the "
             "configuration's default.");
DEFINE_int32(correct_topography,
             -1,
             "Limb topography correction with the LOLA shape model "
             "(datasets/moon): 1 on, 0 off, -1 the configuration's default "
             "(on for default, off for paper).");
DEFINE_int32(correct_limb_profile,
             -1,
             "Limb-profile (bright rim) correction of the windows' points: 1 "
             "on, 0 off, -1 the configuration's default (on for default).");
DEFINE_double(window_junction_margin_deg,
              -1.0,
              "Place the windows at least this far [deg] from the two ends "
              "of the lit half-limb (the terminator junctions); < 0 the "
              "configuration's (15).");
DEFINE_double(frame_exposure_ms,
              0.0,
              "Exposure of every frame [ms] (STR telemetry) when "
              "DIR/images/imaging.csv has none for the set; the over-exposure "
              "correction needs it.");
DEFINE_bool(write_str,
            false,
            "Image input: also write the STR outputs the chain used (segments "
            "and the windows read where it asked) to results/<set>-<config>/"
            "str/NNNN.{segments,windows}.csv, a recorded sequence in the STR's "
            "format (docs/recorded-data.md).");
DEFINE_bool(evaluate,
            false,
            "After processing, compare with the truth in frames.csv and write "
            "evaluation.csv and evaluation.md beside measurements.csv. A "
            "dataset without truth (recorded data) is processed as without "
            "--evaluate, with a note that there is nothing to evaluate "
            "(exit 0).");

namespace limbnav {

std::vector<int> ParseFrameList(const std::string& text);

int ProcessMain() {
  RequireNoPositionalArgs("process");
  ProcessOptions options;
  options.dataset_dir = FLAGS_dataset;
  options.set = FLAGS_images;
  options.config = FLAGS_config;
  options.calibration_file = FLAGS_calibration;
  options.write_str_outputs = FLAGS_write_str;
  LIMBNAV_REQUIRE(
      std::isfinite(FLAGS_frame_exposure_ms) && FLAGS_frame_exposure_ms >= 0.0,
      "--frame_exposure_ms: must be >= 0, got " << FLAGS_frame_exposure_ms);
  options.exposure_s = 1e-3 * FLAGS_frame_exposure_ms;
  options.segments = FLAGS_segments;
  options.windows = FLAGS_windows;
  options.solver = FLAGS_solver;
  options.pipeline = FLAGS_pipeline;
  options.limb_points = FLAGS_limb_points;
  options.correct_overexposure = FLAGS_correct_overexposure;
  options.correct_topography = FLAGS_correct_topography;
  options.window_junction_margin_deg = FLAGS_window_junction_margin_deg;
  options.correct_limb_profile = FLAGS_correct_limb_profile;
  options.frames = ParseFrameList(FLAGS_frames);
  options.overlay_frames = ParseFrameList(FLAGS_overlay);
  if (!FLAGS_out.empty()) options.out_dir = FLAGS_out;
  options.threads = FLAGS_threads;
  options.quiet = FLAGS_quiet;
  options.Check();
  // Overlays of a simulated dataset draw its true limb (a report; the
  // chain never sees it).
  if (!options.overlay_frames.empty()) {
    options.overlay_reference_limb = TrueLimbForOverlays(options.dataset_dir);
  }
  const ProcessSummary summary = RunProcess(options);
  std::cout << summary.Format();
  if (FLAGS_evaluate) {
    if (FramesCsvHasTruth(options.dataset_dir / "frames.csv")) {
      const EvaluationSummary e =
          EvaluateResultsDir(options.dataset_dir, summary.out_dir);
      std::cout << ComparisonMarkdownTable(
          {{summary.out_dir.filename().string(), e}});
      std::printf("evaluation: %s\n",
                  (summary.out_dir / "evaluation.md").string().c_str());
    } else {
      std::cout << "  --evaluate: nothing to evaluate: "
                << (options.dataset_dir / "frames.csv").string()
                << " has no truth columns (recorded data); the results "
                   "above are written\n";
    }
  }
  return 0;
}

}  // namespace limbnav
