#include "limbnav/ip/circle_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "limbnav/util/error.h"
#include "limbnav/util/random.h"

namespace limbnav {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::vector<Eigen::Vector2d> ArcPoints(const Eigen::Vector2d& c,
                                       double r,
                                       double start_rad,
                                       double span_rad,
                                       int n) {
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < n; ++i) {
    const double a = start_rad + span_rad * i / (n - 1);
    points.push_back(c + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return points;
}

TEST(CircleFit, ExactPointsFullAndPartialArcs) {
  const Eigen::Vector2d c(512.3, 387.9);
  const double r = 93.7;
  for (double span_deg : {360.0, 180.0, 90.0, 30.0}) {
    const auto points = ArcPoints(c, r, 0.4, span_deg * kDeg, 40);
    for (CircleFitMethod method : {CircleFitMethod::kKasa,
                                   CircleFitMethod::kHyper,
                                   CircleFitMethod::kGeometric}) {
      const CircleFit fit = FitCircle(points, method);
      ASSERT_EQ(fit.status, LimbStatus::kOk)
          << CircleFitMethodName(method) << " span " << span_deg;
      EXPECT_NEAR((fit.circle.center_px - c).norm(), 0.0, 1e-9)
          << CircleFitMethodName(method) << " span " << span_deg;
      EXPECT_NEAR(fit.circle.radius_px, r, 1e-9)
          << CircleFitMethodName(method) << " span " << span_deg;
      EXPECT_LT(fit.rms_px, 1e-9);
    }
  }
}

TEST(CircleFit, ThreePointCircleMatchesConstruction) {
  PixelCircle circle;
  ASSERT_TRUE(
      internal::CircleThroughThreePoints({10, 0}, {0, 10}, {-10, 0}, &circle));
  EXPECT_NEAR(circle.center_px.norm(), 0.0, 1e-12);
  EXPECT_NEAR(circle.radius_px, 10.0, 1e-12);
  EXPECT_FALSE(
      internal::CircleThroughThreePoints({0, 0}, {1, 1}, {2, 2}, &circle));
}

// Kasa's fit shrinks the radius under noise on a partial arc; the Hyper fit
// removes that bias (Al-Sharadqa and Chernov 2009). Monte Carlo with a
// fixed seed; the truth is the generating circle.
TEST(CircleFit, HyperRemovesKasaRadiusBias) {
  const Eigen::Vector2d c(300.0, 200.0);
  const double r = 80.0;
  const double sigma = 1.0;
  const int trials = 2000;
  Rng rng(12345);
  double sum_kasa = 0.0, sum_hyper = 0.0, sum_geo = 0.0, sum2_hyper = 0.0;
  for (int t = 0; t < trials; ++t) {
    auto points = ArcPoints(c, r, 0.3, 120.0 * kDeg, 60);
    for (auto& p : points) {
      p += sigma * Eigen::Vector2d(StandardNormal(&rng), StandardNormal(&rng));
    }
    const CircleFit kasa = FitCircleKasa(points);
    const CircleFit hyper = FitCircleHyper(points);
    const CircleFit geo = FitCircle(points, CircleFitMethod::kGeometric);
    ASSERT_EQ(kasa.status, LimbStatus::kOk);
    ASSERT_EQ(hyper.status, LimbStatus::kOk);
    ASSERT_EQ(geo.status, LimbStatus::kOk);
    sum_kasa += kasa.circle.radius_px - r;
    sum_hyper += hyper.circle.radius_px - r;
    sum2_hyper += std::pow(hyper.circle.radius_px - r, 2);
    sum_geo += geo.circle.radius_px - r;
  }
  const double mean_kasa = sum_kasa / trials;
  const double mean_hyper = sum_hyper / trials;
  const double mean_geo = sum_geo / trials;
  const double se_hyper =
      std::sqrt((sum2_hyper / trials - mean_hyper * mean_hyper) / trials);
  RecordProperty("mean_radius_error_kasa_px", std::to_string(mean_kasa));
  RecordProperty("mean_radius_error_hyper_px", std::to_string(mean_hyper));
  RecordProperty("mean_radius_error_geometric_px", std::to_string(mean_geo));
  std::printf(
      "radius bias over %d trials: kasa %.4f px, hyper %.4f px "
      "(se %.4f), geometric %.4f px\n",
      trials,
      mean_kasa,
      mean_hyper,
      se_hyper,
      mean_geo);
  EXPECT_LT(mean_kasa, -3.0 * se_hyper);  // Kasa shrinks the circle
  EXPECT_LT(std::abs(mean_hyper), std::abs(mean_kasa));
  EXPECT_LT(std::abs(mean_hyper), 0.25 * std::abs(mean_kasa));
}

TEST(CircleFit, RansacRejectsThirtyPercentOutliers) {
  const Eigen::Vector2d c(420.0, 610.0);
  const double r = 75.0;
  auto points = ArcPoints(c, r, -0.5, 170.0 * kDeg, 70);
  Rng rng(7);
  int added = 0;
  while (added < 30) {  // outliers at least 3 px off the circle
    const Eigen::Vector2d p =
        c + Eigen::Vector2d(200.0 * Uniform01(&rng) - 100.0,
                            200.0 * Uniform01(&rng) - 100.0);
    if (std::abs((p - c).norm() - r) < 3.0) continue;
    points.push_back(p);
    ++added;
  }
  CircleFitOptions options;
  options.ransac.inlier_threshold_px = 1.0;
  for (CircleFitMethod method :
       {CircleFitMethod::kKasa, CircleFitMethod::kHyper}) {
    options.method = method;
    const RobustCircleFit fit = FitLimbCircle(points, options, nullptr);
    ASSERT_EQ(fit.status, LimbStatus::kOk);
    EXPECT_LT((fit.circle.center_px - c).norm(), 0.05);
    EXPECT_LT(std::abs(fit.circle.radius_px - r), 0.05);
    EXPECT_EQ(fit.n_inliers, 70);
    for (int i : fit.inlier_indices) EXPECT_LT(i, 70);
    EXPECT_LE(fit.iterations, options.ransac.max_iterations);
  }
  // Without RANSAC the outliers ruin the fit: the test has teeth.
  options.ransac.enabled = false;
  const RobustCircleFit plain = FitLimbCircle(points, options, nullptr);
  ASSERT_EQ(plain.status, LimbStatus::kOk);
  EXPECT_GT((plain.circle.center_px - c).norm() +
                std::abs(plain.circle.radius_px - r),
            1.0);
}

TEST(CircleFit, RansacIsReproducible) {
  const Eigen::Vector2d c(100.0, 100.0);
  auto points = ArcPoints(c, 50.0, 0.0, 200.0 * kDeg, 50);
  Rng rng(99);
  for (auto& p : points) {
    p += 0.3 * Eigen::Vector2d(StandardNormal(&rng), StandardNormal(&rng));
  }
  for (int i = 0; i < 20; ++i) {
    points.push_back(
        c + Eigen::Vector2d(80.0 * Uniform01(&rng), 80.0 * Uniform01(&rng)));
  }
  const CircleFitOptions options;
  const RobustCircleFit a = FitLimbCircle(points, options, nullptr);
  const RobustCircleFit b = FitLimbCircle(points, options, nullptr);
  ASSERT_EQ(a.status, LimbStatus::kOk);
  EXPECT_EQ(a.circle.center_px, b.circle.center_px);
  EXPECT_EQ(a.circle.radius_px, b.circle.radius_px);
  EXPECT_EQ(a.inlier_indices, b.inlier_indices);
  EXPECT_EQ(a.iterations, b.iterations);
}

// The documented RANSAC search written out plainly (every hypothesis
// scored over all points, no early exit): FitLimbCircle must draw the same
// hypotheses, stop after the same count and keep the same inliers.
TEST(CircleFit, RansacMatchesAPlainSearch) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    Rng data_rng(seed);
    std::vector<Eigen::Vector2d> points =
        ArcPoints(Eigen::Vector2d(300.0, 420.0), 85.0, 0.3, 200.0 * kDeg, 150);
    for (auto& p : points) {
      p += 0.3 * Eigen::Vector2d(StandardNormal(&data_rng),
                                 StandardNormal(&data_rng));
      if (Uniform01(&data_rng) < 0.3 + 0.05 * seed) {  // outliers
        p += Eigen::Vector2d(40.0 * Uniform01(&data_rng) - 20.0,
                             40.0 * Uniform01(&data_rng) - 20.0);
      }
    }
    CircleFitOptions options;
    options.ransac.refinement_passes = 0;
    options.ransac.seed = 1000 + seed;
    const RobustCircleFit fit = FitLimbCircle(points, options, nullptr);
    ASSERT_EQ(fit.status, LimbStatus::kOk);

    const int n = static_cast<int>(points.size());
    const double t = options.ransac.inlier_threshold_px;
    Rng rng(options.ransac.seed);
    double best_score = std::numeric_limits<double>::infinity();
    PixelCircle best;
    int needed = options.ransac.max_iterations, it = 0;
    for (; it < options.ransac.max_iterations; ++it) {
      if (it >= options.ransac.min_iterations && it >= needed) break;
      int idx[3];
      for (int& i : idx) {
        i = std::min(n - 1, static_cast<int>(Uniform01(&rng) * n));
      }
      if (idx[1] == idx[0] || idx[2] == idx[0] || idx[2] == idx[1]) continue;
      PixelCircle h;
      if (!internal::CircleThroughThreePoints(
              points[idx[0]], points[idx[1]], points[idx[2]], &h) ||
          h.radius_px < options.min_radius_px ||
          h.radius_px > options.max_radius_px) {
        continue;
      }
      double score = 0.0;
      int count = 0;
      for (const auto& p : points) {
        const double e = (p - h.center_px).norm() - h.radius_px;
        score += std::abs(e) < t ? e * e : t * t;
        count += std::abs(e) < t;
      }
      if (score < best_score) {
        best_score = score;
        best = h;
        const double w = static_cast<double>(count) / n;
        const double k = std::log(1.0 - options.ransac.confidence) /
                         std::log(1.0 - w * w * w);
        needed = static_cast<int>(
            std::min<double>(std::ceil(k), options.ransac.max_iterations));
      }
    }
    std::vector<int> inliers;
    for (int i = 0; i < n; ++i) {
      if (std::abs(CircleResidual(best, points[i])) < t) inliers.push_back(i);
    }
    EXPECT_EQ(fit.iterations, it) << "seed " << seed;
    EXPECT_EQ(fit.inlier_indices, inliers) << "seed " << seed;
  }
}

TEST(CircleFit, UndistortedOptionFitsTheIdealCircle) {
  CameraModel camera = CameraModel::FromFov(1024, 1024, 20.0 * kDeg);
  camera.k1 = -0.12;
  camera.k2 = 0.05;
  camera.k3 = -0.02;
  const Eigen::Vector2d c(850.0, 180.0);  // far off-axis: strong distortion
  const double r = 90.0;
  std::vector<Eigen::Vector2d> distorted;
  for (const auto& p : ArcPoints(c, r, 0.0, 2.0 * std::numbers::pi, 120)) {
    distorted.push_back(camera.DistortPixel(p));
  }
  CircleFitOptions options;
  options.fit_in_undistorted_pixels = true;
  const RobustCircleFit ideal = FitLimbCircle(distorted, options, &camera);
  ASSERT_EQ(ideal.status, LimbStatus::kOk);
  EXPECT_TRUE(ideal.in_undistorted_pixels);
  EXPECT_NEAR((ideal.circle.center_px - c).norm(), 0.0, 1e-6);
  EXPECT_NEAR(ideal.circle.radius_px, r, 1e-6);
  options.fit_in_undistorted_pixels = false;
  options.ransac.enabled = false;
  const RobustCircleFit raw = FitLimbCircle(distorted, options, &camera);
  ASSERT_EQ(raw.status, LimbStatus::kOk);
  EXPECT_GT((raw.circle.center_px - c).norm(), 1.0);
}

TEST(CircleFit, BadInputsGiveStatusCodes) {
  const std::vector<Eigen::Vector2d> collinear = {
      {0, 0}, {1, 2}, {2, 4}, {3, 6}, {4, 8}, {5, 10}};
  for (CircleFitMethod method : {CircleFitMethod::kKasa,
                                 CircleFitMethod::kHyper,
                                 CircleFitMethod::kGeometric}) {
    EXPECT_EQ(FitCircle(collinear, method).status, LimbStatus::kDegenerate);
    EXPECT_EQ(FitCircle({{0, 0}, {1, 1}}, method).status,
              LimbStatus::kTooFewPoints);
    EXPECT_EQ(FitCircle({}, method).status, LimbStatus::kTooFewPoints);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(FitCircle({{0, 0}, {1, nan}, {2, 0}, {1, 1}}, method).status,
              LimbStatus::kBadInput);
    EXPECT_EQ(FitCircle({{3, 3}, {3, 3}, {3, 3}, {3, 3}}, method).status,
              LimbStatus::kDegenerate);
  }
  const CircleFitOptions options;
  EXPECT_EQ(FitLimbCircle(collinear, options, nullptr).status,
            LimbStatus::kDegenerate);
  EXPECT_EQ(FitLimbCircle({}, options, nullptr).status,
            LimbStatus::kTooFewPoints);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(FitLimbCircle({{nan, nan}, {nan, 1}}, options, nullptr).status,
            LimbStatus::kBadInput);
  // NaN points among good ones are skipped.
  auto points = ArcPoints({50, 50}, 20, 0, 3.0, 30);
  points.push_back({nan, 3});
  const RobustCircleFit fit = FitLimbCircle(points, options, nullptr);
  EXPECT_EQ(fit.status, LimbStatus::kOk);
  EXPECT_EQ(fit.n_usable, 30);
  // A radius outside the bounds is degenerate.
  CircleFitOptions small = options;
  small.max_radius_px = 10.0;
  EXPECT_EQ(
      FitLimbCircle(ArcPoints({50, 50}, 20, 0, 3.0, 30), small, nullptr).status,
      LimbStatus::kDegenerate);
}

TEST(CircleFit, OptionsCheckNamesTheField) {
  CircleFitOptions options;
  options.ransac.confidence = 1.0;
  try {
    options.Check();
    FAIL() << "expected limbnav::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ransac.confidence"),
              std::string::npos);
  }
  options = CircleFitOptions{};
  options.max_radius_px = 1.0;
  EXPECT_THROW(options.Check(), Error);
}

}  // namespace
}  // namespace limbnav
