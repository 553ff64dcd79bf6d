#include "limbnav/batch/batch.h"

#include <gtest/gtest.h>

#include <cmath>

#include "limbnav/batch/synthetic.h"
#include "limbnav/util/error.h"

namespace limbnav {
namespace {

constexpr double kArcsec = M_PI / 180.0 / 3600.0;

Eigen::Quaterniond TrueMounting() {
  return Eigen::Quaterniond(
             Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()))
      .normalized();
}

// The pre-flight calibration: the true camera with errors of the size of
// the reference study's Table 1 (1 px focal, 0.5 px centre, 0.1% of the
// distortion, 100 arcsec of misalignment), the radius bias unknown (0).
SensorCalibration PerturbedCalibration(const CameraModel& truth,
                                       const Eigen::Quaterniond& mounting) {
  SensorCalibration c;
  c.source = "manual";
  c.camera = truth;
  c.camera.fx_px += 1.0;
  c.camera.fy_px += 1.0;
  c.camera.cx_px += 0.5;
  c.camera.cy_px -= 0.4;
  c.camera.k1 *= 1.001;
  c.camera.k2 *= 0.999;
  const Eigen::Vector3d theta(100 * kArcsec, -80 * kArcsec, 60 * kArcsec);
  c.cam_from_body =
      Eigen::Quaterniond(Eigen::AngleAxisd(theta.norm(), theta.normalized())) *
      mounting;
  c.moon.shape = "sphere";
  return c;
}

struct Acceptance {
  SyntheticArc arc;
  SensorCalibration preflight;
  BatchResult result;
};

const Acceptance& NoiseFreeArc() {
  static const Acceptance* acceptance = [] {
    auto* a = new Acceptance;
    SyntheticArcOptions o;
    o.frames = 150;
    o.points_per_frame = 30;
    o.radius_bias_px = -0.053;
    o.max_off_axis_deg = 8.0;
    a->arc = MakeSyntheticArc(o, SyntheticDistortedCamera(), TrueMounting());
    a->preflight = PerturbedCalibration(a->arc.camera, a->arc.cam_from_body);
    BatchOptions options;
    options.focal = BatchParameterMode::kFree;
    options.center = BatchParameterMode::kFree;
    options.distortion = BatchParameterMode::kFree;
    options.misalignment = BatchParameterMode::kFree;
    options.radius_bias = BatchParameterMode::kFree;
    options.attitude_nuisance = false;
    options.huber_sigma = 0.0;
    a->result = SolveBatch(a->arc.frames, a->preflight, options);
    return a;
  }();
  return *acceptance;
}

TEST(Batch, NoiseFreeArcRecoversCalibrationAndTrajectory) {
  const Acceptance& a = NoiseFreeArc();
  const BatchResult& r = a.result;
  ASSERT_TRUE(r.usable) << r.full_report;
  EXPECT_TRUE(r.converged) << r.message;
  const auto truth = ToIntrinsics(a.arc.camera);
  const auto initial = ToIntrinsics(a.preflight.camera);
  EXPECT_NEAR(r.calibration[kIntrinsicK3].estimate,
              truth[kIntrinsicK3],
              1e-6 * std::abs(truth[kIntrinsicK3]));
  for (int i = 0; i <= kIntrinsicK2; ++i) {
    // 1e-6 relative to the value (the acceptance criterion).
    EXPECT_NEAR(r.calibration[i].estimate, truth[i], 1e-6 * std::abs(truth[i]))
        << IntrinsicName(i);
  }
  for (int i = 0; i <= kIntrinsicCy; ++i) {
    // Stronger for the well-determined ones: the pre-flight error (1 px,
    // 0.5 px) removed to 1e-6 of itself.
    EXPECT_NEAR(r.calibration[i].estimate,
                truth[i],
                1e-6 * std::abs(initial[i] - truth[i]))
        << IntrinsicName(i);
  }
  EXPECT_NEAR(r.radius_bias_px, -0.053, 1e-6 * 0.053);
  const Eigen::Quaterniond delta =
      r.cam_from_body * a.arc.cam_from_body.conjugate();
  EXPECT_LT(2.0 * delta.vec().norm() / kArcsec, 1e-6 * 141.0);
  double worst_m = 0.0;
  for (size_t k = 0; k < r.trajectory.size(); ++k) {
    worst_m = std::max(
        worst_m,
        1e3 * (r.trajectory[k].x.head<3>() - a.arc.states[k].head<3>()).norm());
  }
  EXPECT_LT(worst_m, 1.0);
  EXPECT_LT(r.weighted_rms, 1e-6);
}

TEST(Batch, CovarianceFlagsPrincipalPointAndMisalignment) {
  const BatchResult& r = NoiseFreeArc().result;
  ASSERT_TRUE(r.covariance_ok) << r.covariance_message;
  ASSERT_EQ(r.correlation.rows(), static_cast<int>(r.correlation_names.size()));
  for (int i = 0; i < r.correlation.rows(); ++i) {
    EXPECT_NEAR(r.correlation(i, i), 1.0, 1e-9);
  }
  EXPECT_TRUE(std::isfinite(r.calibration[kIntrinsicFx].sigma));
  EXPECT_GT(r.misalignment_sigma_arcsec.minCoeff(), 0.0);
  // A shift of the principal point by d px is a rotation of the camera by
  // d / f about the perpendicular axis, up to the distortion's centre: the
  // two are correlated at ~1 and the report says so.
  auto index = [&](const std::string& name) {
    for (size_t i = 0; i < r.correlation_names.size(); ++i) {
      if (r.correlation_names[i] == name) return static_cast<int>(i);
    }
    ADD_FAILURE() << name << " not in the correlation";
    return 0;
  };
  EXPECT_GT(std::abs(r.correlation(index("cx_px"), index("misalignment_y"))),
            0.99);
  EXPECT_GT(std::abs(r.correlation(index("cy_px"), index("misalignment_x"))),
            0.99);
  bool warned = false;
  for (const std::string& w : r.correlation_warnings) {
    warned |= w.find("cx_px and misalignment_y") != std::string::npos;
  }
  EXPECT_TRUE(warned);
}

// With noise: the weighted residual rms is ~1 for the noise the points
// carry, and the position errors are within a few of their sigmas.
TEST(Batch, NoisyArcIsConsistentWithItsCovariance) {
  SyntheticArcOptions o;
  o.frames = 100;
  o.points_per_frame = 30;
  o.noise_px = 0.2;
  o.seed = 7;
  const SyntheticArc arc =
      MakeSyntheticArc(o, SyntheticDistortedCamera(), TrueMounting());
  const SensorCalibration preflight =
      PerturbedCalibration(arc.camera, arc.cam_from_body);
  BatchOptions options;
  options.attitude_nuisance = false;
  options.radius_bias = BatchParameterMode::kFree;
  const BatchResult r = SolveBatch(arc.frames, preflight, options);
  ASSERT_TRUE(r.converged) << r.message;
  ASSERT_TRUE(r.covariance_ok) << r.covariance_message;
  EXPECT_NEAR(r.weighted_rms, 1.0, 0.05);
  double sum_sq = 0.0;
  for (size_t k = 0; k < r.trajectory.size(); ++k) {
    const Eigen::Vector3d e =
        r.trajectory[k].x.head<3>() - arc.states[k].head<3>();
    const Eigen::Matrix3d P = r.trajectory[k].cov_rv.topLeftCorner<3, 3>();
    sum_sq += e.dot(P.ldlt().solve(e));
  }
  // Frames are strongly correlated (one orbit), so this is one 6-dof
  // draw, not 300: a loose bound on the mean NEES per frame.
  EXPECT_LT(sum_sq / r.trajectory.size(), 16.0);
  EXPECT_GT(r.calibration[kIntrinsicFx].sigma, 0.0);
  EXPECT_LT(std::abs(r.calibration[kIntrinsicFx].estimate - arc.camera.fx_px),
            4.0 * r.calibration[kIntrinsicFx].sigma);
  EXPECT_DOUBLE_EQ(r.weighted_rms_points, r.weighted_rms);

  // Every sigma inflated three times (as for correlated window points):
  // the normalised residuals shrink to a third, those over the points' own
  // sigmas stay at the 0.2 px of the simulated noise.
  std::vector<BatchFrame> inflated = arc.frames;
  for (BatchFrame& f : inflated) f.sigma_inflation = 3.0;
  const BatchResult ri = SolveBatch(inflated, preflight, options);
  ASSERT_TRUE(ri.converged) << ri.message;
  EXPECT_NEAR(ri.weighted_rms, 1.0 / 3.0, 0.02);
  EXPECT_NEAR(ri.weighted_rms_points, 1.0, 0.05);
}

// Honesty where the model is right: over independent noise and pointing
// seeds (0.1 px points, 6 arcsec white attitude knowledge error modelled by
// the nuisance, Table 1 calibration errors with their priors), the errors
// of fx and of the radius bias divided by their sigmas have a spread near 1
// (bounds: 16 draws, the sample standard deviation within about 3 of its
// own 18% spread), and the mean position NEES per frame near 3.
TEST(Batch, NormalisedErrorsOverSeedsHaveUnitSpread) {
  std::vector<double> z_fx, z_bias, nees;
  for (int seed = 1; seed <= 16; ++seed) {
    SyntheticArcOptions o;
    o.frames = 60;
    o.points_per_frame = 30;
    o.noise_px = 0.1;
    o.attitude_white_arcsec = 6.0;
    o.radius_bias_px = -0.05;
    o.seed = 100 + seed;
    const SyntheticArc arc =
        MakeSyntheticArc(o, SyntheticDistortedCamera(), TrueMounting());
    SensorCalibration c = PerturbedCalibration(arc.camera, arc.cam_from_body);
    c.uncertainty.attitude.white_arcsec = 6.0;
    c.uncertainty.attitude.markov_arcsec = 0.0;
    BatchOptions options;
    options.distortion = BatchParameterMode::kFixed;
    c.camera.k1 = arc.camera.k1;
    c.camera.k2 = arc.camera.k2;
    const BatchResult r = SolveBatch(arc.frames, c, options);
    ASSERT_TRUE(r.converged) << r.message;
    ASSERT_TRUE(r.covariance_ok) << r.covariance_message;
    z_fx.push_back((r.calibration[kIntrinsicFx].estimate - arc.camera.fx_px) /
                   r.calibration[kIntrinsicFx].sigma);
    z_bias.push_back((r.radius_bias_px - o.radius_bias_px) /
                     r.calibration.back().sigma);
    double sum = 0.0;
    for (size_t k = 0; k < r.trajectory.size(); ++k) {
      const Eigen::Vector3d e =
          r.trajectory[k].x.head<3>() - arc.states[k].head<3>();
      sum +=
          e.dot(r.trajectory[k].cov_rv.topLeftCorner<3, 3>().ldlt().solve(e));
    }
    nees.push_back(sum / r.trajectory.size());
  }
  auto rms = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x * x;
    return std::sqrt(s / v.size());
  };
  EXPECT_GT(rms(z_fx), 0.5);
  EXPECT_LT(rms(z_fx), 1.6);
  EXPECT_GT(rms(z_bias), 0.5);
  EXPECT_LT(rms(z_bias), 1.6);
  double mean_nees = 0.0;
  for (double x : nees) mean_nees += x / nees.size();
  // Frames of one arc share their error (one orbit), so each arc is about
  // one 3-dof draw: 16 draws of a chi-square with 3 dof, mean 3, spread
  // sqrt(6/16) = 0.6.
  EXPECT_GT(mean_nees, 1.2);
  EXPECT_LT(mean_nees, 5.0);
  RecordProperty("rms_z_fx", std::to_string(rms(z_fx)));
  RecordProperty("rms_z_bias", std::to_string(rms(z_bias)));
  RecordProperty("mean_nees", std::to_string(mean_nees));
}

TEST(Batch, FramesWithoutPointsAreBridgedByTheDynamics) {
  SyntheticArcOptions o;
  o.frames = 40;
  o.points_per_frame = 20;
  SyntheticArc arc =
      MakeSyntheticArc(o, SyntheticDistortedCamera(), TrueMounting());
  for (int k = 10; k < 14; ++k) {
    arc.frames[k].points_uv_px.clear();
    arc.frames[k].sigma_px.clear();
  }
  SensorCalibration truth_calibration;
  truth_calibration.camera = arc.camera;
  truth_calibration.cam_from_body = arc.cam_from_body;
  BatchOptions options;
  options.focal = options.center = options.distortion = options.misalignment =
      BatchParameterMode::kFixed;
  options.radius_bias = BatchParameterMode::kFixed;
  options.attitude_nuisance = false;
  const BatchResult r = SolveBatch(arc.frames, truth_calibration, options);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_EQ(r.n_frames, 40);
  EXPECT_EQ(r.n_frames_with_points, 36);
  for (int k = 10; k < 14; ++k) {
    EXPECT_EQ(r.trajectory[k].n_points, 0);
    EXPECT_LT((r.trajectory[k].x.head<3>() - arc.states[k].head<3>()).norm(),
              1e-3);
  }
}

// Points 0.05 px outside the limb with that offset given per frame: with
// the radius bias held at 0 the trajectory is recovered as if there were no
// offset; without the offset it is not.
TEST(Batch, KnownLimbOffsetsAreRemoved) {
  SyntheticArcOptions o;
  o.frames = 40;
  o.points_per_frame = 20;
  o.radius_bias_px = 0.05;
  SyntheticArc arc =
      MakeSyntheticArc(o, SyntheticDistortedCamera(), TrueMounting());
  SensorCalibration c;
  c.camera = arc.camera;
  c.cam_from_body = arc.cam_from_body;
  BatchOptions options;
  options.focal = options.center = options.distortion = options.misalignment =
      options.radius_bias = BatchParameterMode::kFixed;
  options.attitude_nuisance = false;
  options.covariance = false;
  auto worst_km = [&](const BatchResult& r) {
    double worst = 0.0;
    for (size_t k = 0; k < r.trajectory.size(); ++k) {
      worst = std::max(
          worst,
          (r.trajectory[k].x.head<3>() - arc.states[k].head<3>()).norm());
    }
    return worst;
  };
  const BatchResult without = SolveBatch(arc.frames, c, options);
  for (BatchFrame& f : arc.frames) f.limb_offset_px = 0.05;
  const BatchResult with = SolveBatch(arc.frames, c, options);
  ASSERT_TRUE(with.converged) << with.message;
  EXPECT_LT(worst_km(with), 1e-3);
  EXPECT_GT(worst_km(without), 1.0);
  EXPECT_LT(with.weighted_rms, 1e-6);
}

// A radius bias that steps by 0.01 px every 2 h (made with the known
// offsets: the residual is d - b - offset, so offsets of -0.01 j px on the
// frames of segment j are a bias of b_true + 0.01 j px to the batch). The
// drifting model, with a random walk loose enough (10 px per sqrt(day))
// not to pull the steps, recovers every segment's bias on noise-free
// points, and the trajectory; the constant model cannot fit them; with a
// random walk of 1e-5 px per sqrt(day) the drifting model is the constant
// one (same mean bias).
TEST(Batch, DriftingRadiusBiasIsRecoveredPerSegment) {
  SyntheticArcOptions o;
  o.frames = 120;  // 10 h at 300 s
  o.points_per_frame = 20;
  o.radius_bias_px = -0.053;
  SyntheticArc arc =
      MakeSyntheticArc(o, SyntheticDistortedCamera(), TrueMounting());
  const double segment_s = 7200.0;
  const double t0 = arc.frames.front().tdb_s;
  for (BatchFrame& f : arc.frames) {
    const int j = static_cast<int>(std::floor((f.tdb_s - t0) / segment_s));
    f.limb_offset_px = -0.01 * j;
  }
  SensorCalibration c;
  c.camera = arc.camera;
  c.cam_from_body = arc.cam_from_body;
  BatchOptions options;
  options.focal = options.center = options.distortion = options.misalignment =
      BatchParameterMode::kFixed;
  options.radius_bias = BatchParameterMode::kFree;
  options.attitude_nuisance = false;
  options.huber_sigma = 0.0;
  const BatchResult constant = SolveBatch(arc.frames, c, options);
  options.radius_bias_segment_s = segment_s;
  options.radius_bias_drift_px = 10.0;
  const BatchResult drifting = SolveBatch(arc.frames, c, options);
  ASSERT_TRUE(drifting.converged) << drifting.message;
  ASSERT_EQ(drifting.radius_bias_segments.size(), 5u);
  double mean = 0.0;
  int points = 0;
  for (size_t j = 0; j < drifting.radius_bias_segments.size(); ++j) {
    const auto& g = drifting.radius_bias_segments[j];
    EXPECT_NEAR(g.estimate_px, -0.053 + 0.01 * j, 1e-5) << "segment " << j;
    EXPECT_NEAR(g.t0_s, segment_s * j, 1e-9);
    EXPECT_TRUE(std::isfinite(g.sigma_px) && g.sigma_px > 0.0);
    EXPECT_EQ(g.n_points, 24 * 20);
    mean += g.n_points * g.estimate_px;
    points += g.n_points;
  }
  EXPECT_NEAR(drifting.radius_bias_px, mean / points, 1e-12);
  EXPECT_NEAR(drifting.calibration.back().estimate, mean / points, 1e-12);
  EXPECT_TRUE(std::isfinite(drifting.calibration.back().sigma));
  EXPECT_LT(drifting.weighted_rms, 1e-4);
  double worst_km = 0.0;
  for (size_t k = 0; k < drifting.trajectory.size(); ++k) {
    worst_km = std::max(worst_km, (drifting.trajectory[k].x.head<3>() -
                                   arc.states[k].head<3>())
                                      .norm());
  }
  EXPECT_LT(worst_km, 1e-3);
  // The constant model leaves the steps in its residuals.
  EXPECT_GT(constant.weighted_rms, 1e-3);
  EXPECT_TRUE(constant.radius_bias_segments.empty());
  // A random walk too tight to move: the constant model again.
  options.radius_bias_drift_px = 1e-5;
  const BatchResult tight = SolveBatch(arc.frames, c, options);
  EXPECT_NEAR(tight.radius_bias_px, constant.radius_bias_px, 1e-5);
  EXPECT_NEAR(tight.calibration.back().sigma, constant.calibration.back().sigma,
              1e-3 * constant.calibration.back().sigma);
}

TEST(Batch, DriftingRadiusBiasNeedsItsDrift) {
  BatchOptions options;
  options.radius_bias_segment_s = 3600.0;
  EXPECT_THROW(options.Check(), Error);
  options.radius_bias_drift_px = 0.02;
  EXPECT_NO_THROW(options.Check());
  options.radius_bias = BatchParameterMode::kFixed;
  EXPECT_THROW(options.Check(), Error);
}

TEST(Batch, NoFrameWithPointsIsRefused) {
  SyntheticArcOptions o;
  o.frames = 5;
  SyntheticArc arc =
      MakeSyntheticArc(o, SyntheticDistortedCamera(), TrueMounting());
  for (auto& f : arc.frames) {
    f.points_uv_px.clear();
    f.sigma_px.clear();
  }
  SensorCalibration c;
  c.camera = arc.camera;
  try {
    SolveBatch(arc.frames, c, BatchOptions{});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no frame has limb points"),
              std::string::npos)
        << e.what();
  }
}

// One frame cannot start a trajectory through the dynamics: refused with
// the frame named.
TEST(Batch, SingleFrameWithDynamicsIsRefused) {
  SyntheticArcOptions o;
  o.frames = 2;
  SyntheticArc arc =
      MakeSyntheticArc(o, SyntheticDistortedCamera(), TrueMounting());
  arc.frames.resize(1);
  SensorCalibration c;
  c.camera = arc.camera;
  c.cam_from_body = arc.cam_from_body;
  try {
    SolveBatch(arc.frames, c, BatchOptions{});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 0: cannot initialise"),
              std::string::npos)
        << e.what();
  }
}

TEST(Batch, PriorWithoutSigmaIsRefused) {
  SyntheticArcOptions o;
  o.frames = 5;
  const SyntheticArc arc =
      MakeSyntheticArc(o, SyntheticDistortedCamera(), TrueMounting());
  SensorCalibration c;
  c.camera = arc.camera;
  BatchOptions options;
  options.radius_bias = BatchParameterMode::kPrior;  // file's sigma is 0
  EXPECT_THROW(SolveBatch(arc.frames, c, options), Error);
}

// Focal length and radius bias free, positions free per frame (no
// dynamics): the image scale and the limb offset trade against each
// frame's range, so the set is not observable and must be reported so.
TEST(Batch, UnobservableSetIsReported) {
  SyntheticArcOptions o;
  o.frames = 30;
  o.points_per_frame = 30;
  o.noise_px = 0.1;
  const SyntheticArc arc =
      MakeSyntheticArc(o, SyntheticDistortedCamera(), TrueMounting());
  SensorCalibration c;
  c.camera = arc.camera;
  c.cam_from_body = arc.cam_from_body;
  BatchOptions options;
  options.dynamics = false;
  options.focal = BatchParameterMode::kFree;
  options.radius_bias = BatchParameterMode::kFree;
  options.center = options.distortion = options.misalignment =
      BatchParameterMode::kFixed;
  options.attitude_nuisance = false;
  const BatchResult r = SolveBatch(arc.frames, c, options);
  bool named = false;
  for (const std::string& w : r.correlation_warnings) {
    if (w.find("fx_px") != std::string::npos &&
        w.find("radius_bias_px") != std::string::npos) {
      named = true;
    }
  }
  EXPECT_TRUE(!r.covariance_ok || named)
      << "covariance ok and no warning; sigma fx "
      << r.calibration[kIntrinsicFx].sigma;
  if (!r.covariance_ok) {
    EXPECT_NE(r.covariance_message.find("not observable"), std::string::npos);
  }
}

TEST(Batch, NonConvergenceIsReported) {
  const Acceptance& a = NoiseFreeArc();
  BatchOptions options;
  options.focal = BatchParameterMode::kFree;
  options.max_iterations = 1;
  options.covariance = false;
  const BatchResult r = SolveBatch(a.arc.frames, a.preflight, options);
  EXPECT_FALSE(r.converged);
  EXPECT_FALSE(r.message.empty());
}

}  // namespace
}  // namespace limbnav
