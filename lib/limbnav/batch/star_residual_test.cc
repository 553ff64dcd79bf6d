#include "limbnav/batch/star_residual.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "limbnav/astro/star_catalog.h"
#include "limbnav/batch/batch.h"
#include "limbnav/batch/limb_residual.h"
#include "limbnav/batch/star_measurement.h"
#include "limbnav/batch/synthetic.h"
#include "limbnav/util/data_paths.h"

namespace limbnav {
namespace {

constexpr double kArcsec = M_PI / 180.0 / 3600.0;

const StarCatalog& Catalog() {
  static const StarCatalog* catalog =
      new StarCatalog(ReadBsc5Catalog(DatasetsDir() / "stars" / "bsc5.dat"));
  return *catalog;
}

Eigen::Quaterniond Mounting() {
  return Eigen::Quaterniond(
             Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()))
      .normalized();
}

TEST(StarDirectionResidual, ZeroAtTheTruthAgainstCameraModelProject) {
  // The templated projection of the catalogue direction against
  // CameraModel::Project (a different implementation of the same model).
  const CameraModel camera = SyntheticDistortedCamera();
  const Eigen::Quaterniond mounting = Mounting();
  const Eigen::Matrix3d body_from_j2000 =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.1, -1, 0.4).normalized())
          .toRotationMatrix();
  const Eigen::Matrix3d cam_from_j2000 =
      mounting.toRotationMatrix() * body_from_j2000;
  const auto stars = PredictStars(Catalog(), cam_from_j2000, camera, 0.0);
  ASSERT_GT(stars.size(), 20u);
  const auto intrinsics = ToIntrinsics(camera);
  const double q[4] = {mounting.x(), mounting.y(), mounting.z(), mounting.w()};
  const double zero[3] = {0.0, 0.0, 0.0};
  for (const auto& [index, uv] : stars) {
    StarObservation obs;
    obs.uv_px = uv;
    obs.dir_j2000 = Catalog().stars[index].dir_j2000;
    obs.body_from_j2000 = body_from_j2000;
    obs.sigma_px = 0.1;
    const StarDirectionResidual residual(obs);
    double r[2];
    ASSERT_TRUE(residual(intrinsics.data(), q, zero, r));
    EXPECT_LT(std::hypot(r[0], r[1]) * obs.sigma_px, 1e-9);
  }
}

TEST(StarDirectionResidual, AutodiffJacobiansMatchNumericDerivatives) {
  const CameraModel camera = SyntheticDistortedCamera();
  auto intrinsics = ToIntrinsics(camera);
  intrinsics[kIntrinsicP1] = 2e-5;
  intrinsics[kIntrinsicP2] = -1e-5;
  const Eigen::Quaterniond mounting = Mounting();
  double q[4] = {mounting.x(), mounting.y(), mounting.z(), mounting.w()};
  double dtheta[3] = {20 * kArcsec, -15 * kArcsec, 30 * kArcsec};
  StarObservation obs;
  obs.dir_j2000 = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  // The attitude that puts the star about 7 deg off the boresight.
  obs.body_from_j2000 =
      mounting.conjugate().toRotationMatrix() *
      Eigen::AngleAxisd(0.12, Eigen::Vector3d(0.5, 1, 0).normalized())
          .toRotationMatrix() *
      Eigen::Quaterniond::FromTwoVectors(obs.dir_j2000,
                                         Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  obs.uv_px = Eigen::Vector2d(700.0, 300.0);
  obs.sigma_px = 0.15;
  std::unique_ptr<ceres::CostFunction> cost(StarDirectionResidual::Create(obs));
  double* blocks[3] = {intrinsics.data(), q, dtheta};
  const int sizes[3] = {kIntrinsicsSize, 4, 3};
  double residual[2];
  std::vector<std::vector<double>> jac(3);
  double* jac_ptr[3];
  for (int b = 0; b < 3; ++b) {
    jac[b].resize(2 * sizes[b]);
    jac_ptr[b] = jac[b].data();
  }
  ASSERT_TRUE(cost->Evaluate(blocks, residual, jac_ptr));
  const StarDirectionResidual functor(obs);
  for (int b = 0; b < 3; ++b) {
    for (int j = 0; j < sizes[b]; ++j) {
      const double value = blocks[b][j];
      const double h = std::max(1e-7, 1e-6 * std::abs(value));
      double rp[2], rm[2];
      blocks[b][j] = value + h;
      ASSERT_TRUE(functor(blocks[0], blocks[1], blocks[2], rp));
      blocks[b][j] = value - h;
      ASSERT_TRUE(functor(blocks[0], blocks[1], blocks[2], rm));
      blocks[b][j] = value;
      for (int i = 0; i < 2; ++i) {
        const double numeric = (rp[i] - rm[i]) / (2 * h);
        const double analytic = jac[b][i * sizes[b] + j];
        EXPECT_NEAR(analytic, numeric, 1e-5 * std::max(1.0, std::abs(numeric)))
            << "block " << b << " entry " << j << " residual " << i;
      }
    }
  }
}

// Synthetic star frames (batch/synthetic.h), every 12th frame.
std::vector<BatchStarFrame> SyntheticStarFrames(
    const CameraModel& camera,
    const Eigen::Quaterniond& mounting,
    int frames,
    double noise_px,
    uint64_t seed) {
  return limbnav::SyntheticStarFrames(
      Catalog(), camera, mounting, frames, 12, noise_px, seed);
}

TEST(StarDirectionResidual, StarsAloneRecoverFocalLengthAndDistortion) {
  // Noise-free star frames with exact attitude knowledge: the focal
  // lengths, principal point, k1 and the mounting are recovered from the
  // stars alone (no limb), from Table 1 sized errors and a 5% error of k1,
  // with the per-frame attitude nuisance (prior 10 arcsec) in the problem.
  const CameraModel truth = SyntheticDistortedCamera();
  const Eigen::Quaterniond mounting = Mounting();
  const auto frames = SyntheticStarFrames(truth, mounting, 20, 0.0, 3);
  CameraModel initial = truth;
  initial.fx_px += 1.0;
  initial.fy_px -= 0.8;
  initial.cx_px += 0.5;
  initial.cy_px -= 0.4;
  initial.k1 *= 1.05;
  auto intrinsics = ToIntrinsics(initial);
  const Eigen::Quaterniond q0 =
      Eigen::Quaterniond(Eigen::AngleAxisd(
          141 * kArcsec, Eigen::Vector3d(1, -0.8, 0.6).normalized())) *
      mounting;
  double q[4] = {q0.x(), q0.y(), q0.z(), q0.w()};
  std::vector<std::array<double, 3>> dtheta(frames.size(), {0.0, 0.0, 0.0});
  ceres::Problem problem;
  int stars = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    for (size_t i = 0; i < frames[k].uv_px.size(); ++i) {
      StarObservation obs;
      obs.uv_px = frames[k].uv_px[i];
      obs.dir_j2000 = frames[k].dir_j2000[i];
      obs.body_from_j2000 = frames[k].body_from_j2000.toRotationMatrix();
      obs.sigma_px = 0.1;
      problem.AddResidualBlock(StarDirectionResidual::Create(obs),
                               nullptr,
                               intrinsics.data(),
                               q,
                               dtheta[k].data());
      ++stars;
    }
    problem.AddResidualBlock(
        BlockPrior<3>::Create(Eigen::Vector3d::Zero(),
                              Eigen::Vector3d::Constant(10 * kArcsec)),
        nullptr,
        dtheta[k].data());
  }
  ASSERT_GT(stars, 300);
  RecordProperty("stars", stars);
  problem.SetManifold(q, new ceres::EigenQuaternionManifold);
  // k2, k3, p1, p2 held.
  problem.SetManifold(intrinsics.data(),
                      new ceres::SubsetManifold(kIntrinsicsSize, {5, 6, 7, 8}));
  ceres::Solver::Options options;
  options.max_num_iterations = 100;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.FullReport();
  const auto t = ToIntrinsics(truth);
  EXPECT_NEAR(intrinsics[kIntrinsicFx], t[kIntrinsicFx], 1e-6);
  EXPECT_NEAR(intrinsics[kIntrinsicFy], t[kIntrinsicFy], 1e-6);
  EXPECT_NEAR(intrinsics[kIntrinsicCx], t[kIntrinsicCx], 1e-5);
  EXPECT_NEAR(intrinsics[kIntrinsicCy], t[kIntrinsicCy], 1e-5);
  EXPECT_NEAR(intrinsics[kIntrinsicK1],
              t[kIntrinsicK1],
              1e-6 * std::abs(t[kIntrinsicK1]));
  const Eigen::Quaterniond q_est(q[3], q[0], q[1], q[2]);
  EXPECT_LT(q_est.angularDistance(mounting) / kArcsec, 1e-3);
}

// Through SolveBatch: a noisy synthetic arc with and without star frames.
// The stars determine the focal length far better than the limbs (their
// sigma is smaller by more than 3x), and the estimate stays within 4 of
// its sigmas of the truth; stars_used counts the star residuals.
TEST(StarDirectionResidual, BatchWithStarFramesIsConsistentAndSharper) {
  SyntheticArcOptions o;
  o.frames = 60;
  o.points_per_frame = 30;
  o.noise_px = 0.2;
  o.seed = 11;
  const SyntheticArc arc =
      MakeSyntheticArc(o, SyntheticDistortedCamera(), Mounting());
  SensorCalibration preflight;
  preflight.source = "manual";
  preflight.camera = arc.camera;
  preflight.camera.fx_px += 1.0;
  preflight.camera.fy_px += 1.0;
  preflight.camera.cx_px += 0.5;
  preflight.camera.cy_px -= 0.4;
  preflight.cam_from_body =
      Eigen::Quaterniond(Eigen::AngleAxisd(
          120 * kArcsec, Eigen::Vector3d(1, -0.8, 0.6).normalized())) *
      arc.cam_from_body;
  preflight.moon.shape = "sphere";
  const double star_noise_px = 0.15;
  const auto stars =
      SyntheticStarFrames(arc.camera, arc.cam_from_body, 40, star_noise_px, 5);
  BatchOptions options;
  options.attitude_nuisance = false;  // exact knowledge in the arc
  options.star_sigma_px = star_noise_px;
  const BatchResult limbs = SolveBatch(arc.frames, preflight, options);
  const BatchResult both = SolveBatch(arc.frames, preflight, options, stars);
  ASSERT_TRUE(limbs.covariance_ok && both.covariance_ok);
  EXPECT_EQ(limbs.stars_used, 0);
  int expected = 0;
  for (const auto& f : stars) expected += static_cast<int>(f.uv_px.size());
  EXPECT_EQ(both.stars_used, expected);
  EXPECT_EQ(both.star_frames_used, 40);
  EXPECT_NEAR(both.star_weighted_rms, 1.0, 0.1);
  const double fx_truth = arc.camera.fx_px;
  const auto& fx_limbs = limbs.calibration[kIntrinsicFx];
  const auto& fx_both = both.calibration[kIntrinsicFx];
  EXPECT_LT(fx_both.sigma, fx_limbs.sigma / 3.0);
  EXPECT_LT(std::abs(fx_both.estimate - fx_truth), 4.0 * fx_both.sigma);
  EXPECT_LT(std::abs(both.calibration[kIntrinsicK1].estimate - arc.camera.k1),
            4.0 * both.calibration[kIntrinsicK1].sigma);
  // Switched off: the same as without them.
  options.stars = false;
  const BatchResult off = SolveBatch(arc.frames, preflight, options, stars);
  EXPECT_EQ(off.stars_used, 0);
  EXPECT_DOUBLE_EQ(off.calibration[kIntrinsicFx].estimate, fx_limbs.estimate);
}

}  // namespace
}  // namespace limbnav
