#include "limbnav/mc/image_campaign.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "limbnav/camera/limb.h"
#include "limbnav/filter/synthetic.h"
#include "limbnav/io/calibration.h"
#include "limbnav/io/frames_csv.h"
#include "limbnav/mc/mc_test_util.h"
#include "limbnav/pipeline/measurements_io.h"
#include "limbnav/sim/knowledge.h"
#include "limbnav/sim/scenario.h"
#include "limbnav/util/error.h"
#include "limbnav/util/file.h"
#include "limbnav/util/random.h"

namespace limbnav {
namespace {

using testing_util::SummaryWithoutWallTime;

namespace fs = std::filesystem;

constexpr double kMoonRadiusKm = 1737.4;  // the default scenario's
constexpr double kDegToRad = M_PI / 180.0;

fs::path TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() /
      ("limbnav_image_mc_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

// The AASTR-like camera with radial distortion (so that the distortion
// perturbation acts).
CameraModel DistortedCamera() {
  CameraModel c = CameraModel::FromFov(1024, 1024, 20.0 * kDegToRad);
  c.k1 = -0.12;
  c.k2 = 0.05;
  c.k3 = -0.02;
  return c;
}

// The tiny dataset's arc: 8 h of the LUMIO-like halo, one frame per 300 s,
// truth in the filter's own point-mass model (no SRP).
const SyntheticArc& Arc() {
  static const SyntheticArc arc = [] {
    SyntheticArcOptions o;
    o.num_frames = 97;
    o.camera = DistortedCamera();
    return GenerateSyntheticArc(o, 2);
  }();
  return arc;
}

// Frame without a solution in the tiny dataset (its chain failed).
constexpr int kFailedFrame = 7;

// A dataset directory as `limbnav simulate` + `limbnav process` leave it:
// scenario.yaml (the default scenario with the camera), frames.csv with
// truth, results/nominal-paper/measurements.csv and limb_points/NNNN.csv.
// The limb points are the true sphere limb projected through the true
// camera, with Gaussian noise of point_noise_px per coordinate. (The paper
// config: the default chain's topography correction would move the rays
// of this smooth sphere by the LOLA relief it does not have.)
fs::path WriteTinyDataset(const std::string& name, double point_noise_px) {
  const fs::path dir = TempDir(name);
  const SyntheticArc& arc = Arc();
  Scenario scenario = WithIdealWorld(DefaultScenario());
  scenario.camera = arc.options.camera;
  scenario.cam_from_body = arc.options.cam_from_body;
  fs::create_directories(dir);
  WriteFileAtomic(dir / "scenario.yaml", ScenarioToYaml(scenario));
  WriteCalibrationFile(dir / "calibration.yaml", TrueCalibration(scenario));
  WriteFramesCsv(dir / "frames.csv", arc.frames, arc.truth);
  const fs::path results = dir / "results" / "nominal-paper";
  std::vector<LimbMeasurementRow> rows;
  Rng rng(DeriveSeed(77, 0));
  for (std::size_t k = 0; k < arc.frames.size(); ++k) {
    const FrameKnowledge& f = arc.frames[k];
    const FrameTruth& t = arc.truth[k];
    LimbMeasurementRow row;
    row.frame = f.frame;
    if (f.frame == kFailedFrame) {
      row.status = "circle_fit_failed";
      rows.push_back(row);
      continue;
    }
    // The process stage's own estimate (not read by the campaign, which
    // re-estimates; the file contract needs finite values).
    row.status = "ok";
    row.moon_in_cam_km = t.moon_in_cam_km;
    row.cov_km2 = Eigen::Vector3d(1.0, 1.0, 100.0).asDiagonal();
    std::string text = "u_px,v_px\n";
    int kept = 0;
    for (const Eigen::Vector2d& uv : SphereLimbPixels(
             arc.options.camera, t.moon_in_cam_km, kMoonRadiusKm, 160)) {
      if (!arc.options.camera.InDetector(uv)) continue;
      const Eigen::Vector2d noisy =
          uv + point_noise_px *
                   Eigen::Vector2d(StandardNormal(&rng), StandardNormal(&rng));
      char line[96];
      std::snprintf(line, sizeof(line), "%.9f,%.9f\n", noisy.x(), noisy.y());
      text += line;
      ++kept;
    }
    EXPECT_GT(kept, 100) << "frame " << f.frame;
    char file[32];
    std::snprintf(file, sizeof(file), "%04d.csv", f.frame);
    WriteFileAtomic(results / "limb_points" / file, text);
    rows.push_back(row);
  }
  WriteLimbMeasurementsCsv(results / "measurements.csv", rows);
  return dir;
}

ImageMonteCarloOptions TinyOptions(const fs::path& dir) {
  ImageMonteCarloOptions o;
  o.input.dataset_dir = dir;
  o.input.images = "nominal";
  o.input.config = "paper";
  o.runs = 5;
  o.seed = 4242;
  o.threads = 1;
  o.window_start_h = 2.0;
  o.progress = false;
  return o;
}

TEST(ImageErrorSources, NamesSwitchOffTheirTable1Sigmas) {
  const UncertaintyModel table1;
  const ImageErrorSources s = ImageErrorSources::WithOff("attitude, centre");
  EXPECT_FALSE(s.attitude);
  EXPECT_FALSE(s.principal_point);
  EXPECT_TRUE(s.focal_length && s.misalignment && s.distortion &&
              s.initial_state && s.image_noise);
  EXPECT_EQ(s.OffNames(), "attitude,centre");
  const UncertaintyModel m = s.Apply(table1);
  EXPECT_EQ(m.attitude_knowledge_arcsec, 0.0);
  EXPECT_EQ(m.principal_point_px, 0.0);
  EXPECT_EQ(m.focal_length_px, 1.0);
  EXPECT_EQ(m.misalignment_arcsec, 100.0);
  EXPECT_EQ(m.radial_distortion_fraction, 0.001);
  EXPECT_EQ(m.initial_position_fraction, 0.10);

  const UncertaintyModel all = ImageErrorSources::WithOff(
                                   "attitude,misalignment,focal,center,"
                                   "distortion,initial_state,image_noise")
                                   .Apply(table1);
  EXPECT_EQ(all.initial_velocity_fraction, 0.0);
  EXPECT_EQ(all.radial_distortion_fraction, 0.0);
  EXPECT_EQ(all.misalignment_arcsec, 0.0);
  EXPECT_EQ(all.focal_length_px, 0.0);

  try {
    ImageErrorSources::WithOff("attitude,stray_light");
    FAIL() << "unknown source accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("stray_light"), std::string::npos);
  }
  EXPECT_THROW(ImageErrorSources::WithOff("attitude,,focal"), Error);
}

// The pooled RMS equals the RMS of the errors themselves, computed here
// directly over the runs and the window epochs (the first epoch is before
// the window).
TEST(ImageCampaignStatistics, WindowRmsPoolsMeanAndSpread) {
  const std::vector<CampaignEpoch> epochs = {
      {0, 0.0}, {1, 3600.0}, {2, 7200.0}};
  CampaignAccumulator acc(epochs, 0.5);
  double sum_x = 0.0, sum_vz = 0.0;
  int n = 0;
  for (int run = 0; run < 4; ++run) {
    RunResult r;
    r.run_index = run;
    r.epochs.resize(epochs.size());
    for (std::size_t k = 0; k < epochs.size(); ++k) {
      RunEpochError& e = r.epochs[k];
      e.has_estimate = true;
      e.pos_err_cam_km = Eigen::Vector3d(10.0 + run * k, -3.0, 0.5 * run);
      e.vel_err_cam_kms = Eigen::Vector3d(0.0, 0.0, 1e-3 * (run - 1.5));
      e.pos_sigma_cam_km = e.vel_sigma_cam_kms = Eigen::Vector3d::Ones();
      e.pos_sigma_j2000_km = e.vel_sigma_j2000_kms = Eigen::Vector3d::Ones();
      e.nees_rv = 6.0;
      if (k == 0) continue;
      sum_x += e.pos_err_cam_km.x() * e.pos_err_cam_km.x();
      sum_vz += 1e6 * e.vel_err_cam_kms.z() * e.vel_err_cam_kms.z();
      ++n;
    }
    acc.Add(r);
  }
  const CampaignStatistics stats = acc.Finish();
  const Eigen::Vector3d rms = WindowRmsPositionCamKm(stats);
  EXPECT_NEAR(rms.x(), std::sqrt(sum_x / n), 1e-9);
  EXPECT_NEAR(rms.y(), 3.0, 1e-9);
  EXPECT_NEAR(WindowRmsVelocityCamMps(stats).z(), std::sqrt(sum_vz / n), 1e-9);
}

// The re-estimation reads the points through the camera it is given. For a
// sphere on the boresight of a distortion-free camera the limb is a circle
// of radius f tan(theta) px about the principal point, sin(theta) = R/rho;
// read with the focal length f' it gives tan(theta') = tan(theta) f/f' and
// rho' = R / sin(theta') exactly.
TEST(ReestimateLimbFrame, FollowsThePerturbedCameraAnalytically) {
  const CameraModel camera = CameraModel::FromFov(1024, 1024, 20.0 * kDegToRad);
  const double rho_km = 60000.0;
  const double theta = std::asin(kMoonRadiusKm / rho_km);
  const double radius_px = camera.fx_px * std::tan(theta);
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 180; ++i) {  // the lit half
    const double a = M_PI * i / 179.0;
    points.emplace_back(camera.cx_px + radius_px * std::cos(a),
                        camera.cy_px + radius_px * std::sin(a));
  }
  FrameKnowledge frame = Arc().frames[12];
  const LimbChainOptions chain = MakeLimbChainOptions("paper", "nominal");

  const MeasurementRow nominal =
      ReestimateLimbFrame(points, frame, camera, chain);
  ASSERT_EQ(nominal.status, "ok");
  EXPECT_EQ(nominal.frame, 12);
  EXPECT_NEAR(nominal.moon_in_cam_km.norm(), rho_km, 1e-6 * rho_km);
  EXPECT_NEAR(nominal.moon_in_cam_km.x(), 0.0, 1e-6 * rho_km);
  EXPECT_TRUE(nominal.cov_km2.allFinite());

  Perturbation p;
  p.focal_length_error_px = 1.0;
  const CameraModel longer = PerturbCamera(camera, p);
  const double theta_long =
      std::atan(std::tan(theta) * camera.fx_px / longer.fx_px);
  const MeasurementRow far = ReestimateLimbFrame(points, frame, longer, chain);
  ASSERT_EQ(far.status, "ok");
  EXPECT_NEAR(far.moon_in_cam_km.norm(),
              kMoonRadiusKm / std::sin(theta_long),
              1e-6 * rho_km);
  // 1 px of focal length is a range change of rho / f = 20.7 km here.
  EXPECT_GT(far.moon_in_cam_km.norm() - nominal.moon_in_cam_km.norm(), 20.0);

  // An optical centre moved by +0.5 px in u tilts the line of sight by
  // -0.5/f rad about the camera's y axis.
  Perturbation q;
  q.principal_point_error_px = Eigen::Vector2d(0.5, 0.0);
  const MeasurementRow shifted =
      ReestimateLimbFrame(points, frame, PerturbCamera(camera, q), chain);
  ASSERT_EQ(shifted.status, "ok");
  EXPECT_NEAR(shifted.moon_in_cam_km.x() / shifted.moon_in_cam_km.z(),
              -0.5 / camera.fx_px,
              0.02 * 0.5 / camera.fx_px);
}

// The campaign searches each frame's silhouette once and reuses it in the
// runs. Reused with the same camera it gives the searched estimate; with a
// perturbed camera and attitude, nearly the estimate of a fresh search.
TEST(ReestimateLimbFrame, ReusedSilhouetteProfileMatchesTheSearch) {
  const CameraModel camera = CameraModel::FromFov(1024, 1024, 20.0 * kDegToRad);
  const double rho_km = 60000.0;
  const double radius_px =
      camera.fx_px * std::tan(std::asin(kMoonRadiusKm / rho_km));
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 180; ++i) {
    const double a = M_PI * i / 179.0;
    points.emplace_back(camera.cx_px + radius_px * std::cos(a),
                        camera.cy_px + radius_px * std::sin(a));
  }
  const FrameKnowledge frame = Arc().frames[12];
  const LimbChainOptions chain = MakeLimbChainOptions("default", "nominal");
  ASSERT_NE(chain.terrain, nullptr);
  LimbChainOptions no_terrain = chain;
  no_terrain.terrain = nullptr;

  std::shared_ptr<const LimbExcessProfile> profile;
  const MeasurementRow searched =
      ReestimateLimbFrame(points, frame, camera, chain, nullptr, &profile);
  ASSERT_EQ(searched.status, "ok");
  ASSERT_NE(profile, nullptr);
  EXPECT_EQ(profile->size(), static_cast<int>(points.size()));
  const MeasurementRow reused =
      ReestimateLimbFrame(points, frame, camera, chain, profile);
  EXPECT_LT((reused.moon_in_cam_km - searched.moon_in_cam_km).norm(), 1e-6);
  const MeasurementRow sphere =
      ReestimateLimbFrame(points, frame, camera, no_terrain);
  const double terrain_km =
      (searched.moon_in_cam_km - sphere.moon_in_cam_km).norm();

  // A Table 1 draw: perturbed camera and attitude knowledge.
  Perturbation p;
  p.focal_length_error_px = 1.0;
  p.principal_point_error_px = Eigen::Vector2d(0.5, -0.5);
  p.misalignment_rad = Eigen::Vector3d(2e-4, -3e-4, 4e-4);  // ~100 arcsec
  const CameraModel camera_p = PerturbCamera(camera, p);
  const FrameKnowledge frame_p = PerturbFrames({frame}, p).front();
  const MeasurementRow fresh =
      ReestimateLimbFrame(points, frame_p, camera_p, chain);
  const MeasurementRow reused_p =
      ReestimateLimbFrame(points, frame_p, camera_p, chain, profile);
  const double reuse_km =
      (reused_p.moon_in_cam_km - fresh.moon_in_cam_km).norm();
  std::printf(
      "terrain moves the estimate by %.2f km; reuse under a Table 1 "
      "draw changes it by %.3f km\n",
      terrain_km,
      reuse_km);
  EXPECT_GT(terrain_km, 1.0);
  EXPECT_LT(reuse_km, 0.05 * terrain_km);
}

TEST(ImageCampaign, MissingLimbPointsNameTheDirectoryAndTheProcessStage) {
  const fs::path dir = TempDir("missing");
  fs::create_directories(dir);
  ImageCampaignInput input;
  input.dataset_dir = dir;
  input.images = "overexposed";
  input.config = "paper";
  try {
    LoadImageCampaignData(input);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(
        what.find(
            (dir / "results" / "overexposed-paper" / "limb_points").string()),
        std::string::npos)
        << what;
    EXPECT_NE(what.find("limbnav process"), std::string::npos) << what;
  }
  ImageMonteCarloOptions o = TinyOptions(dir);
  // As `limbnav filter`: the points' own scatter for the default config,
  // the study's fixed edge sigma for the paper config.
  EXPECT_FALSE(o.CovarianceFromPoints());
  o.input.config = "default";
  EXPECT_TRUE(o.CovarianceFromPoints());
  o.covariance_from_points = 0;
  EXPECT_FALSE(o.CovarianceFromPoints());
  o.runs = 0;
  EXPECT_THROW(o.Check(), Error);
  // Any folder name, but one that is neither nominal nor over-exposed by
  // name needs its pipeline.
  input.images = "underexposed";
  EXPECT_THROW(input.Check(), Error);
  input.pipeline = "nominal";
  EXPECT_NO_THROW(input.Check());
  input.pipeline.clear();
  input.images = "../elsewhere";
  EXPECT_THROW(input.Check(), Error);
  input.images = "overexposed_50ms";
  EXPECT_NO_THROW(input.Check());
  EXPECT_EQ(input.Pipeline(), "overexposed");
  fs::remove_all(dir);
}

TEST(ImageCampaign, LoaderReadsEveryOkFrameAndKeepsFailedStatuses) {
  const fs::path dir = WriteTinyDataset("loader", 0.0);
  ImageCampaignInput input;
  input.dataset_dir = dir;
  input.config = "paper";
  const ImageCampaignData data = LoadImageCampaignData(input);
  ASSERT_EQ(data.frames.size(), Arc().frames.size());
  EXPECT_EQ(data.frames_with_points, static_cast<int>(Arc().frames.size()) - 1);
  EXPECT_EQ(data.chain_status[kFailedFrame], "circle_fit_failed");
  EXPECT_TRUE(data.points_px[kFailedFrame].empty());
  EXPECT_EQ(data.camera.k1, DistortedCamera().k1);
  EXPECT_EQ(data.name, "nominal-paper");
  // A points file of an ok frame removed: named in the error.
  fs::remove(dir / "results" / "nominal-paper" / "limb_points" / "0003.csv");
  try {
    LoadImageCampaignData(input);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("0003.csv"), std::string::npos);
  }
  fs::remove_all(dir);
}

// (a) With every Table 1 source off and the image noise off, the filter
// starts at the truth and is given the true moon_in_cam with the true
// attitude, in the truth's own point-mass model: it must stay on the truth
// (bound: 1 m and 1 mm/s, the RK4 300 s integration error against the 30 s
// truth is far below both).
TEST(ImageCampaign, EverySourceOffStaysOnTheTruth) {
  const fs::path dir = WriteTinyDataset("all_off", 0.2);
  ImageMonteCarloOptions o = TinyOptions(dir);
  o.sources = ImageErrorSources::WithOff(
      "attitude,misalignment,focal,centre,distortion,initial_state,"
      "image_noise");
  const PreparedImageCampaign prepared = PrepareImageCampaign(o);
  const Perturbation p =
      DrawPerturbation(prepared.campaign.uncertainty, o.seed, 0);
  const RunResult r = prepared.run(0, p);
  ASSERT_EQ(r.status, FilterStatus::kOk) << r.message;
  ASSERT_EQ(r.epochs.size(), Arc().frames.size());
  EXPECT_EQ(r.num_updates, static_cast<int>(Arc().frames.size()) - 1);
  EXPECT_EQ(r.num_gated, 0);
  double max_pos = 0.0, max_vel = 0.0;
  for (const RunEpochError& e : r.epochs) {
    ASSERT_TRUE(e.has_estimate);
    max_pos = std::max(max_pos, e.pos_err_cam_km.cwiseAbs().maxCoeff());
    max_vel = std::max(max_vel, e.vel_err_cam_kms.cwiseAbs().maxCoeff());
  }
  EXPECT_LT(max_pos, 1e-3);
  EXPECT_LT(max_vel, 1e-6);
  EXPECT_FALSE(r.epochs[kFailedFrame].measured);

  // The camera errors act only through the chain: with the image noise off
  // a camera draw of Table 1 leaves the errors at the truth (only the
  // covariance of the re-estimate changes), while with it on the same
  // draw moves the boresight estimate by kilometres (1 px of focal length
  // is rho / f ~ 20 km of range at 60,000 km).
  auto max_error = [](const RunResult& run) {
    double m = 0.0;
    for (const RunEpochError& e : run.epochs)
      m = std::max(m, e.pos_err_cam_km.cwiseAbs().maxCoeff());
    return m;
  };
  ImageMonteCarloOptions camera_only = o;
  camera_only.sources = ImageErrorSources::WithOff(
      "attitude,misalignment,initial_state,image_noise");
  const PreparedImageCampaign cam = PrepareImageCampaign(camera_only);
  const Perturbation pc = DrawPerturbation(cam.campaign.uncertainty, o.seed, 0);
  EXPECT_NE(pc.focal_length_error_px, 0.0);
  EXPECT_LT(max_error(cam.run(0, pc)), 1e-3);
  camera_only.sources =
      ImageErrorSources::WithOff("attitude,misalignment,initial_state");
  const PreparedImageCampaign chain = PrepareImageCampaign(camera_only);
  const RunResult with_chain = chain.run(0, pc);
  EXPECT_GT(max_error(with_chain), 1.0);
  fs::remove_all(dir);
}

// With only the image noise on (0.2 px per point coordinate, against the
// 1 px the filter assumes), every error is inside the filter's 3 sigma and
// the boresight error is far below the per-frame range noise.
TEST(ImageCampaign, ImageNoiseAloneIsInsideTheFilterBounds) {
  const fs::path dir = WriteTinyDataset("noise_only", 0.2);
  ImageMonteCarloOptions o = TinyOptions(dir);
  o.sources = ImageErrorSources::WithOff(
      "attitude,misalignment,focal,centre,distortion,initial_state");
  const PreparedImageCampaign prepared = PrepareImageCampaign(o);
  const RunResult r = prepared.run(
      1, DrawPerturbation(prepared.campaign.uncertainty, o.seed, 1));
  ASSERT_EQ(r.status, FilterStatus::kOk) << r.message;
  double max_pos = 0.0;
  for (const RunEpochError& e : r.epochs) {
    ASSERT_TRUE(e.has_estimate);
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(std::abs(e.pos_err_cam_km[i]), 3.0 * e.pos_sigma_cam_km[i]);
    }
    max_pos = std::max(max_pos, e.pos_err_cam_km.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(max_pos, 0.0);
  EXPECT_LT(r.epochs.back().pos_err_cam_km.norm(), 10.0);

  // With the covariance from the points' own scatter (sigma_px_est, about
  // the 0.2 px of the points instead of 1 px, i.e. R about 25 times
  // smaller where the attitude term does not dominate) the innovations are
  // normalised by a much smaller covariance (the mean NIS grows by more than
  // 5) yet not overconfidently (the truth has no attitude noise while R
  // keeps its 10 arcsec term, so the mean NIS stays below its 3 dof),
  // the boresight sigma shrinks and the errors stay inside 3 sigma.
  o.covariance_from_points = 1;
  const PreparedImageCampaign own = PrepareImageCampaign(o);
  EXPECT_EQ(own.setup->filter.edge_sigma_px, 1.0);
  const RunResult r_own =
      own.run(1, DrawPerturbation(own.campaign.uncertainty, o.seed, 1));
  ASSERT_EQ(r_own.status, FilterStatus::kOk) << r_own.message;
  auto mean_nis = [](const RunResult& run) {
    double sum = 0.0;
    int n = 0;
    for (const RunEpochError& e : run.epochs) {
      if (!std::isfinite(e.nis)) continue;
      sum += e.nis;
      ++n;
    }
    return sum / n;
  };
  EXPECT_GT(mean_nis(r_own), 5.0 * mean_nis(r));
  EXPECT_LT(mean_nis(r_own), 3.0);
  EXPECT_LT(r_own.epochs.back().pos_sigma_cam_km.z(),
            0.75 * r.epochs.back().pos_sigma_cam_km.z());
  int inside = 0, total = 0;
  for (const RunEpochError& e : r_own.epochs) {
    for (int i = 0; i < 3; ++i) {
      ++total;
      inside += std::abs(e.pos_err_cam_km[i]) <= 3.0 * e.pos_sigma_cam_km[i];
    }
  }
  EXPECT_GE(inside, 0.95 * total);
  fs::remove_all(dir);
}

// (b) 1 and 2 threads give the same files; (c) run 3 alone is run 3 of the
// 5-run campaign.
// The first-order model of the re-estimates against full re-estimation
// (a different computation): for Table 1 draws the linear prediction
// error is under 1 % of the change the draw causes, and for a camera error
// along one direction it grows as the square of the error (a wrong
// Jacobian would leave an error linear in it, doubling with the error).
TEST(ReestimationSensitivities, AgreeWithFullReestimationToSecondOrder) {
  const fs::path dir = WriteTinyDataset("sensitivities", 0.3);
  const ImageMonteCarloOptions o = TinyOptions(dir);
  const ImageCampaignData data = LoadImageCampaignData(o.input);
  const ReestimationSensitivities sens(data, {}, 2);
  EXPECT_EQ(sens.linear_frames(), data.frames_with_points);
  EXPECT_FALSE(sens.Linear(kFailedFrame));
  const PreparedImageCampaign prepared = PrepareImageCampaign(o);
  const int n = static_cast<int>(data.frames.size());
  for (int run = 0; run < 3; ++run) {
    const Perturbation p =
        DrawPerturbation(prepared.campaign.uncertainty, o.seed, run);
    ASSERT_NE(p.focal_length_error_px, 0.0);
    const CameraModel camera = PerturbCamera(data.camera, p);
    const std::vector<FrameKnowledge> known = PerturbFrames(data.frames, p);
    for (int k = 0; k < n; k += 8) {
      if (!sens.Linear(k)) continue;
      const MeasurementRow full =
          ReestimateLimbFrame(data.points_px[k], known[k], camera, data.chain);
      const MeasurementRow base = sens.Row(k, Perturbation());
      const MeasurementRow lin = sens.Row(k, p);
      ASSERT_TRUE(full.ok());
      const double change = (full.moon_in_cam_km - base.moon_in_cam_km).norm();
      EXPECT_GT(change, 0.1) << "frame " << k;
      EXPECT_LT((lin.moon_in_cam_km - full.moon_in_cam_km).norm(),
                1e-2 * change)
          << "run " << run << " frame " << k;
      EXPECT_NEAR(lin.cov_km2(2, 2), full.cov_km2(2, 2),
                  1e-3 * full.cov_km2(2, 2));
      EXPECT_NEAR(lin.radius_px, full.radius_px, 1e-6 * full.radius_px);
    }
  }
  // One direction of camera error, at 5 and 10 times Table 1's sigmas.
  const int k = 40;
  ASSERT_TRUE(sens.Linear(k));
  ReestimationSensitivities::Params dir_x;
  dir_x << 1.0, 0.5, -0.5, 1e-3, -1e-3, 1e-3;
  double error[2];
  for (int i = 0; i < 2; ++i) {
    const Perturbation p =
        ReestimationSensitivities::WithCameraErrors((5.0 + 5.0 * i) * dir_x);
    const MeasurementRow full = ReestimateLimbFrame(
        data.points_px[k], data.frames[k], PerturbCamera(data.camera, p),
        data.chain);
    ASSERT_TRUE(full.ok());
    error[i] = (sens.Row(k, p).moon_in_cam_km - full.moon_in_cam_km).norm();
  }
  EXPECT_GT(error[0], 0.0);
  EXPECT_NEAR(error[1] / error[0], 4.0, 0.6);
  fs::remove_all(dir);
}

// A campaign with the linearised re-estimation gives each run's filter
// errors within a small fraction of the filter's sigma of the full one.
TEST(ImageCampaign, LinearReestimationFollowsTheFullOne) {
  const fs::path dir = WriteTinyDataset("linear_vs_full", 0.3);
  ImageMonteCarloOptions o = TinyOptions(dir);
  const PreparedImageCampaign linear = PrepareImageCampaign(o);
  o.linear_reestimation = false;
  const PreparedImageCampaign full = PrepareImageCampaign(o);
  EXPECT_TRUE(linear.setup->LinearReestimation());
  EXPECT_FALSE(full.setup->LinearReestimation());
  EXPECT_NE(linear.campaign.fingerprint, full.campaign.fingerprint);
  for (int run = 0; run < 2; ++run) {
    const Perturbation p =
        DrawPerturbation(linear.campaign.uncertainty, o.seed, run);
    const RunResult a = linear.run(run, p);
    const RunResult b = full.run(run, p);
    ASSERT_EQ(a.epochs.size(), b.epochs.size());
    EXPECT_EQ(a.num_updates, b.num_updates);
    double worst = 0.0;
    for (std::size_t e = 0; e < a.epochs.size(); ++e) {
      ASSERT_EQ(a.epochs[e].has_estimate, b.epochs[e].has_estimate);
      if (!b.epochs[e].has_estimate) continue;
      worst = std::max(worst,
                       ((a.epochs[e].pos_err_cam_km - b.epochs[e].pos_err_cam_km)
                            .array() /
                        b.epochs[e].pos_sigma_cam_km.array())
                           .abs()
                           .maxCoeff());
    }
    EXPECT_LT(worst, 1e-2) << "run " << run;
  }
  fs::remove_all(dir);
}

TEST(ImageCampaign, ThreadsAndRunIndexDoNotChangeTheResults) {
  const fs::path dir = WriteTinyDataset("threads", 0.3);
  ImageMonteCarloOptions o = TinyOptions(dir);
  o.out_dir = dir / "mc1";
  o.threads = 1;
  const PreparedImageCampaign one = PrepareImageCampaign(o);
  const CampaignSummary s1 = RunCampaign(one.campaign, one.run);
  ASSERT_TRUE(s1.complete);
  EXPECT_EQ(s1.statistics.runs_used, 5);
  o.out_dir = dir / "mc2";
  o.threads = 2;
  const PreparedImageCampaign two = PrepareImageCampaign(o);
  const CampaignSummary s2 = RunCampaign(two.campaign, two.run);
  ASSERT_TRUE(s2.complete);
  EXPECT_EQ(SummaryWithoutWallTime(dir / "mc1"),
            SummaryWithoutWallTime(dir / "mc2"));
  EXPECT_EQ(ReadFileToString(dir / "mc1" / "epochs.csv"),
            ReadFileToString(dir / "mc2" / "epochs.csv"));
  // The runs differ from one another (the draws act).
  const uint64_t fp = Fnv1a64(one.campaign.FingerprintText());
  const auto r0 =
      DeserializeRunResult(ReadFileToString(RunResultPath(dir / "mc1", 0)), fp);
  const auto r1 =
      DeserializeRunResult(ReadFileToString(RunResultPath(dir / "mc1", 1)), fp);
  ASSERT_TRUE(r0 && r1);
  EXPECT_GT(
      (r0->epochs.back().pos_err_cam_km - r1->epochs.back().pos_err_cam_km)
          .norm(),
      1e-3);

  // Run 3 computed alone, in a fresh run function.
  o.out_dir = dir / "alone";
  const PreparedImageCampaign alone = PrepareImageCampaign(o);
  RunResult r3 = alone.run(
      3, DrawPerturbation(alone.campaign.uncertainty, alone.campaign.seed, 3));
  r3.run_index = 3;
  EXPECT_EQ(SerializeRunResult(r3, fp),
            ReadFileToString(RunResultPath(dir / "mc1", 3)));

  // Default output directories: mc, and mc-no-... with sources off.
  ImageMonteCarloOptions d = TinyOptions(dir);
  EXPECT_EQ(d.OutDir(), dir / "results" / "nominal-paper" / "mc");
  d.sources = ImageErrorSources::WithOff("focal,attitude");
  EXPECT_EQ(d.OutDir(),
            dir / "results" / "nominal-paper" / "mc-no-attitude-focal");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace limbnav
