// limbnav batch: the whole arc as one Ceres least-squares problem over a
// dataset's limb points (trajectory + in-flight calibration), from
// knowledge only; a truth evaluation is added to batch.json afterwards
// when the dataset has truth. See lib/limbnav/batch/batch.h and
// docs/batch.md.
#include "limbnav/batch/batch.h"

#include <gflags/gflags.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <sstream>

#include "apps/batch_setup.h"
#include "apps/command.h"
#include "apps/common_flags.h"
#include "limbnav/astro/star_catalog.h"
#include "limbnav/astro/time.h"
#include "limbnav/batch/batch_io.h"
#include "limbnav/eval/batch_evaluation.h"
#include "limbnav/io/calibration.h"
#include "limbnav/io/star_frames_csv.h"
#include "limbnav/pipeline/limb_chain.h"
#include "limbnav/pipeline/process.h"
#include "limbnav/pipeline/terrain_points.h"
#include "limbnav/util/data_paths.h"
#include "limbnav/util/error.h"
#include "limbnav/util/staging.h"

DECLARE_string(dataset);
DECLARE_string(images);
DECLARE_string(config);
DECLARE_string(calibration);
DECLARE_string(limb_points);
DECLARE_string(measurements);
DECLARE_string(pipeline);

DEFINE_string(batch_params,
              "focal=prior,center=prior,distortion=prior,tangential=fixed,"
              "misalignment=prior,radius_bias=free",
              "Calibration groups of limbnav batch and how each is treated: "
              "group=mode, comma separated; groups focal (fx, fy), center "
              "(cx, cy), distortion (k1..k3), tangential (p1, p2), "
              "misalignment (the mounting), radius_bias; modes fixed, prior "
              "(the calibration file's uncertainty as prior), free.");
DEFINE_bool(dynamics,
            true,
            "limbnav batch: tie the frames with the navigation dynamics "
            "(false: every frame's position free).");
DEFINE_bool(multiple_shooting,
            false,
            "limbnav batch: a state per frame with dynamics residuals "
            "instead of single shooting (docs/batch.md says why the "
            "default is single shooting).");
DEFINE_bool(attitude_nuisance,
            true,
            "limbnav batch: estimate the attitude knowledge error per frame "
            "(white and Gauss-Markov parts, the calibration file's model).");
DEFINE_double(huber_sigma,
              3.0,
              "limbnav batch: Huber threshold on the normalised limb "
              "residual (<= 0: plain least squares).");
DEFINE_int32(max_iterations, 100, "limbnav batch: Ceres iteration limit.");
DEFINE_double(acc_segment_h,
              6.0,
              "limbnav batch: length of the residual-acceleration segments "
              "of single shooting [h].");
DEFINE_bool(inflate_correlated,
            true,
            "limbnav batch: inflate each frame's sigmas by sqrt(n_points / "
            "n_independent) of measurements.csv (correlated window points).");

DEFINE_bool(terrain_offsets,
            false,
            "limbnav batch: add each frame's mean terrain silhouette excess "
            "(measurements.csv topography_excess_px, the chain's shape-model "
            "prediction) as a known outward offset of its points.");
DEFINE_bool(sun_offset,
            false,
            "limbnav batch: move each limb point by the calibration file's "
            "limb.sun_offset_px against the Sun's image direction (frames.csv "
            "sun_in_cam), as the chain does before its estimate; with "
            "--terrain_points, first (docs/batch.md, \"The terrain along the "
            "limb\").");
DEFINE_bool(terrain_points,
            false,
            "limbnav batch: move each limb point onto the reference sphere's "
            "limb with the chain's topography correction (the calibration "
            "file's shape model, at the chain's estimate of the frame in "
            "measurements.csv; docs/batch.md, \"The terrain along the "
            "limb\").");

DEFINE_double(radius_bias_segment_h,
              0.0,
              "limbnav batch: a radius bias that drifts over the arc, one "
              "value per segment of this length [h] tied by a random walk "
              "(--radius_bias_drift_px); 0: one constant (docs/batch.md).");
DEFINE_double(radius_bias_drift_px,
              0.0,
              "limbnav batch: 1 sigma of the drifting radius bias's random "
              "walk over one day [px per sqrt(day)]; needs "
              "--radius_bias_segment_h.");
DEFINE_bool(stars,
            false,
            "limbnav batch: add the dataset's star frames (star_frames.csv, "
            "str/stars/NNNN.segments.csv): centroids identified against the "
            "BSC5 catalogue enter as direction residuals (docs/batch.md, "
            "\"Star frames\").");
DEFINE_double(star_sigma_px,
              0.15,
              "limbnav batch --stars: 1 sigma of a star centroid per axis "
              "[px].");
DEFINE_double(star_gate_px,
              5.0,
              "limbnav batch --stars: largest distance from a centroid to "
              "its predicted catalogue star [px].");
DEFINE_double(star_ambiguity_px,
              10.0,
              "limbnav batch --stars: a centroid with a second catalogue "
              "star predicted this close is not used [px].");
DEFINE_string(star_catalog,
              "",
              "limbnav batch --stars: the BSC5 catalogue file (default "
              "datasets/stars/bsc5.dat).");

namespace limbnav {

void ParseBatchParams(const std::string& text, BatchOptions* options) {
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const size_t eq = item.find('=');
    LIMBNAV_REQUIRE(
        eq != std::string::npos,
        "--batch_params: expected group=mode, got '" << item << "'");
    const std::string group = item.substr(0, eq);
    const BatchParameterMode mode =
        ParseBatchParameterMode(item.substr(eq + 1), "--batch_params " + group);
    if (group == "focal") {
      options->focal = mode;
    } else if (group == "center") {
      options->center = mode;
    } else if (group == "distortion") {
      options->distortion = mode;
    } else if (group == "tangential") {
      options->tangential = mode;
    } else if (group == "misalignment") {
      options->misalignment = mode;
    } else if (group == "radius_bias") {
      options->radius_bias = mode;
    } else {
      throw Error("--batch_params: unknown group '" + group +
                  "' (focal, center, distortion, tangential, misalignment, "
                  "radius_bias)");
    }
  }
}

void RequireReplaceableOutputDir(const std::filesystem::path& out,
                                 const std::vector<std::string>& names) {
  std::error_code ec;
  if (!std::filesystem::is_directory(out, ec)) return;
  for (const auto& entry : std::filesystem::directory_iterator(out, ec)) {
    const std::string name = entry.path().filename().string();
    const bool own = std::find(names.begin(), names.end(), name) != names.end();
    LIMBNAV_REQUIRE(own,
                    "--out: " << out.string() << " holds " << name
                              << ", which this command did not write; its "
                                 "outputs replace the directory as a whole, "
                                 "so give a new or empty directory");
  }
}

namespace {

// --sun_offset: the chain's rule (pipeline/limb_chain.cc): p' = p - D
// unit(sun_in_cam.x, sun_in_cam.y), D the calibration file's
// limb.sun_offset_px; a Sun along the boresight has no image direction.
void ApplyLimbSunOffset(BatchSetup* setup) {
  const double offset_px = setup->calibration.limb.sun_offset_px;
  LIMBNAV_REQUIRE(offset_px != 0.0,
                  "--sun_offset: " << setup->calibration_path.string()
                                   << " has limb.sun_offset_px 0: nothing to "
                                      "apply (a limb calibration measures it, "
                                      "docs/results.md)");
  for (BatchFrame& f : setup->frames) {
    if (f.points_uv_px.empty()) continue;
    const Eigen::Vector2d sun_dir = f.sun_in_cam.head<2>();
    LIMBNAV_REQUIRE(sun_dir.allFinite(),
                    setup->frames_csv.string()
                        << ": frame " << f.frame
                        << ": --sun_offset needs a finite sun_in_cam");
    if (!(sun_dir.norm() > 1e-9)) continue;
    const Eigen::Vector2d shift_px = -offset_px * sun_dir.normalized();
    for (Eigen::Vector2d& p : f.points_uv_px) p += shift_px;
    ++setup->sun_offset_frames;
  }
}

// --terrain_points: each frame's points moved onto the sphere's limb
// (pipeline/terrain_points.h) at the chain's estimate of that frame
// (measurements.csv, BatchFrame::chain_moon_in_cam_km), with the
// calibration file's camera, mounting and shape model and the frame's
// attitude knowledge. Frames the chain did not estimate keep their points.
void MoveBatchPointsOntoSphereLimb(const std::filesystem::path& measurements,
                                   BatchSetup* setup) {
  LIMBNAV_REQUIRE(!FLAGS_terrain_offsets,
                  "--terrain_points and --terrain_offsets: give one (both "
                  "model the terrain along the limb)");
  LIMBNAV_REQUIRE(std::filesystem::exists(measurements),
                  "--terrain_points: " << measurements.string()
                                       << " does not exist (the chain's "
                                          "estimate of each frame is needed)");
  const SensorCalibration& calibration = setup->calibration;
  LIMBNAV_REQUIRE(calibration.moon.shape == "lola_dem",
                  "--terrain_points: the calibration file's Moon shape is '"
                      << calibration.moon.shape
                      << "'; the terrain needs a shape model (lola_dem)");
  LIMBNAV_REQUIRE(setup->input.has_chain_estimates,
                  measurements.string()
                      << ": no moon_in_cam_{x,y,z}_km columns for "
                         "--terrain_points");
  const std::shared_ptr<const LunarDem> dem =
      NavigationShapeModel(calibration.ShapeDir());
  double sum = 0.0;
  int points = 0;
  for (BatchFrame& f : setup->frames) {
    if (f.points_uv_px.empty() || !f.chain_moon_in_cam_km.allFinite()) {
      continue;
    }
    LimbTerrainFrame terrain;
    terrain.dem = dem.get();
    terrain.moon_fixed_from_cam =
        MoonFixedFromCam(f.tdb_s, calibration.cam_from_body, f.body_from_j2000);
    const TerrainPointsResult moved =
        MovePointsOntoSphereLimb(calibration.camera,
                                 f.points_uv_px,
                                 f.chain_moon_in_cam_km,
                                 calibration.moon.radius_km,
                                 terrain);
    if (!moved.applied) continue;
    f.points_uv_px = moved.points_px;
    ++setup->terrain_frames_moved;
    sum += moved.mean_shift_px * static_cast<double>(moved.points_px.size());
    points += static_cast<int>(moved.points_px.size());
    setup->terrain_max_shift_px =
        std::max(setup->terrain_max_shift_px, moved.max_shift_px);
  }
  if (points > 0) setup->terrain_mean_shift_px = sum / points;
}

}  // namespace

BatchSetup BatchSetupFromFlags(const char* command) {
  RequireNoPositionalArgs(command);
  RequireDatasetImagesConfig(FLAGS_dataset, FLAGS_images, FLAGS_config);
  LIMBNAV_REQUIRE(FLAGS_acc_segment_h > 0.0,
                  "--acc_segment_h: must be > 0, got " << FLAGS_acc_segment_h);
  namespace fs = std::filesystem;
  BatchSetup setup;
  setup.dir = FLAGS_dataset;
  setup.results = setup.dir / "results" / (FLAGS_images + "-" + FLAGS_config);
  BatchOptions& options = setup.options;
  ParseBatchParams(FLAGS_batch_params, &options);
  options.dynamics = FLAGS_dynamics;
  options.multiple_shooting = FLAGS_multiple_shooting;
  options.attitude_nuisance = FLAGS_attitude_nuisance;
  options.huber_sigma = FLAGS_huber_sigma;
  options.max_iterations = FLAGS_max_iterations;
  options.acc_segment_s = 3600.0 * FLAGS_acc_segment_h;
  LIMBNAV_REQUIRE(FLAGS_radius_bias_segment_h >= 0.0,
                  "--radius_bias_segment_h: must be >= 0, got "
                      << FLAGS_radius_bias_segment_h);
  LIMBNAV_REQUIRE(
      (FLAGS_radius_bias_segment_h > 0.0) == (FLAGS_radius_bias_drift_px > 0.0),
      "--radius_bias_segment_h and --radius_bias_drift_px go together (both "
      "> 0 for a drifting radius bias), got "
          << FLAGS_radius_bias_segment_h << " and "
          << FLAGS_radius_bias_drift_px);
  options.radius_bias_segment_s = 3600.0 * FLAGS_radius_bias_segment_h;
  options.radius_bias_drift_px = FLAGS_radius_bias_drift_px;
  // The residual acceleration's process as the filter tunes it (docs/
  // filter.md; --acc_sigma_kms2, --acc_tau_h override).
  const FilterOptions filter = FilterOptionsFromFlags(
      FLAGS_config, PipelineForSet(FLAGS_images, FLAGS_pipeline));
  options.dynamics_model.acc_sigma_kms2 = filter.acc_sigma_kms2;
  options.dynamics_model.acc_tau_s = filter.acc_tau_s;
  options.threads = 2;
  options.stars = FLAGS_stars;
  options.star_sigma_px = FLAGS_star_sigma_px;
  options.Check();

  setup.calibration_path = CalibrationPathFor(setup.dir, FLAGS_calibration);
  setup.calibration = LoadCalibrationFile(setup.calibration_path);
  const fs::path points_dir = FLAGS_limb_points.empty()
                                  ? setup.results / "limb_points"
                                  : fs::path(FLAGS_limb_points);
  const fs::path measurements = FLAGS_measurements.empty()
                                    ? setup.results / "measurements.csv"
                                    : fs::path(FLAGS_measurements);
  setup.frames_csv = setup.dir / "frames.csv";
  BatchInputSummary& input = setup.input;
  setup.frames =
      LoadBatchFrames(setup.frames_csv,
                      points_dir,
                      (FLAGS_inflate_correlated || FLAGS_terrain_offsets ||
                       FLAGS_terrain_points) &&
                              fs::exists(measurements)
                          ? measurements
                          : fs::path(),
                      &input,
                      FLAGS_terrain_offsets);
  if (!FLAGS_inflate_correlated) {
    for (BatchFrame& f : setup.frames) {
      f.sigma_inflation = 1.0;
    }
  }
  if (FLAGS_sun_offset) {
    ApplyLimbSunOffset(&setup);
    options.points_sun_offset_px = setup.calibration.limb.sun_offset_px;
  }
  if (FLAGS_terrain_points) {
    MoveBatchPointsOntoSphereLimb(measurements, &setup);
    options.points_terrain_corrected = true;
  }
  if (FLAGS_stars) {
    LIMBNAV_REQUIRE(FLAGS_star_gate_px > 0.0 &&
                        FLAGS_star_ambiguity_px >= FLAGS_star_gate_px,
                    "--star_gate_px, --star_ambiguity_px: need 0 < gate <= "
                    "ambiguity, got "
                        << FLAGS_star_gate_px << ", "
                        << FLAGS_star_ambiguity_px);
    const fs::path star_csv = setup.dir / "star_frames.csv";
    LIMBNAV_REQUIRE(fs::exists(star_csv),
                    "--stars: " << star_csv.string()
                                << " does not exist (simulate --star_frames N "
                                   "makes star frames)");
    const auto star_knowledge = ReadStarFrameKnowledge(star_csv);
    LIMBNAV_REQUIRE(!star_knowledge.empty(),
                    "--stars: " << star_csv.string() << " has no star frame");
    // Proper motion to the arc's first star frame (3 days move a star by
    // at most 0.03 arcsec).
    const double epoch_tdb_s =
        UtcIsoToTdbSeconds(star_knowledge.front().epoch_utc);
    const StarCatalog catalog = ReadBsc5Catalog(
        FLAGS_star_catalog.empty() ? DatasetsDir() / "stars" / "bsc5.dat"
                                   : fs::path(FLAGS_star_catalog),
        epoch_tdb_s);
    StarIdentificationOptions identification;
    identification.gate_px = FLAGS_star_gate_px;
    identification.ambiguity_px = FLAGS_star_ambiguity_px;
    setup.star_frames = LoadBatchStarFrames(star_csv,
                                            setup.dir / "str" / "stars",
                                            setup.calibration,
                                            catalog,
                                            identification,
                                            &setup.star_input);
    if (!FLAGS_quiet) {
      std::printf("%s: %d star frames, %d centroids, %d identified stars\n",
                  command,
                  setup.star_input.frames,
                  setup.star_input.centroids,
                  setup.star_input.identified);
    }
  }
  if (!FLAGS_quiet) {
    std::printf(
        "%s: %d frames, %d with limb points, %d points (%d frames with "
        "correlated-point inflation, %d with a terrain offset); calibration "
        "%s\n",
        command,
        input.frames,
        input.frames_with_points,
        input.points,
        input.frames_inflated,
        input.frames_offset,
        setup.calibration_path.string().c_str());
    if (FLAGS_sun_offset) {
      std::printf(
          "%s: Sun offset: points of %d frames moved %.4f px against "
          "the Sun's image direction\n",
          command,
          setup.sun_offset_frames,
          setup.calibration.limb.sun_offset_px);
    }
    if (FLAGS_terrain_points) {
      std::printf(
          "%s: terrain: points of %d of %d frames moved onto the sphere's "
          "limb (mean shift %.3f px, largest %.3f px)\n",
          command,
          setup.terrain_frames_moved,
          input.frames_with_points,
          setup.terrain_mean_shift_px,
          setup.terrain_max_shift_px);
    }
  }
  return setup;
}

int BatchMain() {
  namespace fs = std::filesystem;
  const BatchSetup setup = BatchSetupFromFlags("batch");
  const BatchOptions& options = setup.options;
  const SensorCalibration& calibration = setup.calibration;
  const std::vector<BatchFrame>& frames = setup.frames;
  const fs::path& dir = setup.dir;
  const fs::path& results = setup.results;
  const fs::path& frames_csv = setup.frames_csv;
  const fs::path out =
      FLAGS_out.empty() ? results / "batch" : fs::path(FLAGS_out);
  RequireReplaceableOutputDir(out,
                              {"batch.json",
                               "ceres_report.txt",
                               "trajectory.csv",
                               "trajectory.oem",
                               "calibration.yaml"});
  const BatchResult result =
      SolveBatch(frames, calibration, options, setup.star_frames);

  // The truth, when there is one, only now.
  const BatchTruthReport truth = EvaluateBatchAgainstTruth(
      frames_csv, dir / "scenario.yaml", frames, calibration, result);
  const bool good = result.converged && result.covariance_ok;
  // The directory as one unit: a calibration.yaml of an earlier run never
  // sits beside the batch.json of a run that did not converge, and a
  // killed run leaves the previous directory whole.
  StagingDirectory staging(out);
  WriteBatchOutputs(staging.path(),
                    result,
                    options,
                    truth,
                    ReadFrameKnowledge(frames_csv),
                    /*write_calibration=*/good);
  staging.Commit();
  std::printf(
      "batch: %s after %d iterations, weighted rms %.3f (%.3f over the "
      "points' own sigmas), %d of %d points down-weighted, %.1f s -> %s\n",
      result.converged ? "converged" : "NOT converged",
      result.iterations,
      result.weighted_rms,
      result.weighted_rms_points,
      result.n_downweighted,
      result.n_points,
      result.wall_s,
      out.string().c_str());
  if (result.stars_used > 0) {
    std::printf(
        "  %d stars in %d star frames, star residual rms %.3f px (weighted "
        "%.3f)\n",
        result.stars_used,
        result.star_frames_used,
        result.star_residual_rms_px,
        result.star_weighted_rms);
  }
  for (size_t i = 0; i < result.calibration.size(); ++i) {
    const BatchParameterEstimate& p = result.calibration[i];
    if (p.mode == BatchParameterMode::kFixed) continue;
    std::printf("  %-15s %14.6f -> %14.6f  sigma %.6f",
                p.name.c_str(),
                p.initial,
                p.estimate,
                p.sigma);
    if (truth.has_truth) {
      std::printf("  error %+.6f (was %+.6f)",
                  p.estimate - truth.calibration_truth[i],
                  p.initial - truth.calibration_truth[i]);
    }
    std::printf("\n");
  }
  for (const std::string& w : result.correlation_warnings) {
    std::printf("  warning: %s\n", w.c_str());
  }
  if (truth.has_truth) {
    std::printf(
        "  position rms (true camera frame) %.3f %.3f %.3f km, velocity "
        "%.2f %.2f %.2f cm/s, NEES %.2f; boresight error %.2f %.2f arcsec, "
        "roll %.1f arcsec\n",
        truth.position_rms_cam_km.x(),
        truth.position_rms_cam_km.y(),
        truth.position_rms_cam_km.z(),
        100.0 * truth.velocity_rms_cam_mps.x(),
        100.0 * truth.velocity_rms_cam_mps.y(),
        100.0 * truth.velocity_rms_cam_mps.z(),
        truth.position_nees,
        truth.boresight_error_arcsec.x(),
        truth.boresight_error_arcsec.y(),
        truth.roll_error_arcsec);
  }
  if (!result.converged) {
    std::fprintf(stderr,
                 "limbnav batch: the solver did not converge (%s); no "
                 "calibration file written\n",
                 result.message.c_str());
    return kExitNoEstimate;
  }
  if (!result.covariance_ok) {
    std::fprintf(stderr,
                 "limbnav batch: %s; no calibration file written\n",
                 result.covariance_message.c_str());
    return kExitNoEstimate;
  }
  return 0;
}

}  // namespace limbnav
