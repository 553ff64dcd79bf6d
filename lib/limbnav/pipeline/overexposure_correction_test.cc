#include "limbnav/pipeline/overexposure_correction.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "limbnav/util/error.h"
#include "limbnav/util/random.h"

namespace limbnav {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

CameraModel Camera() { return CameraModel::FromFov(1024, 1024, 20.0 * kDeg); }

// The Moon far from the principal point (no ghost overlap) and the scenario
// calibration of the default over-exposed set.
OverexposureScene Scene(double phase_deg, double alpha_deg) {
  OverexposureScene scene;
  scene.exposure_s = 0.010;
  scene.sun_distance_km = 1.4709e8;
  scene.phase_rad = phase_deg * kDeg;
  scene.alpha_sun_rad = alpha_deg * kDeg;
  return scene;
}

// The ghost sum with its far blocks skipped against the sum over every
// cell (ghost_cut_relative = 0), with the Moon near the principal point so
// that the ghost of the disk lies on its own limb: S may differ by at most
// ghost_cut_relative T (plus rounding), the crossing radii by far less
// than a micro-pixel; and the ghost itself is not negligible there.
TEST(LimbSpreadModel, SkippedGhostBlocksChangeTheSignalByUnderTheBound) {
  const CameraModel camera = Camera();
  const OverexposureScene scene = Scene(40.0, 30.0);
  OverexposureCalibration full;
  full.ghost_cut_relative = 0.0;
  OverexposureCalibration cut = full;
  cut.ghost_cut_relative = 1e-9;
  OverexposureCalibration no_ghost = full;
  no_ghost.ghost_fraction = 0.0;
  Rng rng(77);
  auto uniform = [&rng](double lo, double hi) {
    return lo + (hi - lo) * Uniform01(&rng);
  };
  double worst_s = 0.0, worst_r = 0.0, ghost_part = 0.0;
  double threshold = 0.0;
  for (int trial = 0; trial < 6; ++trial) {
    PixelCircle circle;
    circle.center_px = Eigen::Vector2d(camera.cx_px + uniform(-40, 40),
                                       camera.cy_px + uniform(-40, 40));
    circle.radius_px = uniform(90.0, 220.0);
    const LimbSpreadModel a(full, camera, scene, circle);
    const LimbSpreadModel b(cut, camera, scene, circle);
    const LimbSpreadModel c(no_ghost, camera, scene, circle);
    threshold = a.ThresholdElectrons();
    for (int k = 0; k < 40; ++k) {
      const double theta = uniform(-kPi, kPi);
      const double r = circle.radius_px + uniform(-5.0, 40.0);
      const Eigen::Vector2d p =
          circle.center_px + r * Eigen::Vector2d(std::sin(theta),
                                                 -std::cos(theta));
      const double sa = a.ExpectedElectrons(p);
      worst_s = std::max(worst_s,
                         std::abs(b.ExpectedElectrons(p) - sa) - 1e-13 * sa);
      ghost_part = std::max(ghost_part, sa - c.ExpectedElectrons(p));
    }
    for (int k = 0; k < 6; ++k) {
      const double theta = -kPi + 2.0 * kPi * (k + 0.5) / 6;
      const std::optional<double> ra = a.CrossingRadius(theta);
      const std::optional<double> rb = b.CrossingRadius(theta);
      ASSERT_EQ(ra.has_value(), rb.has_value());
      if (ra) worst_r = std::max(worst_r, std::abs(*ra - *rb));
    }
  }
  EXPECT_LE(worst_s, 1e-9 * threshold);
  EXPECT_LT(worst_r, 1e-6);
  EXPECT_GT(ghost_part, 1e-4 * threshold);  // the ghost is on the limb
}

// The halo sum for beta = 1.5 runs two sources at a time in SSE2 lanes;
// any other beta takes the scalar loop with std::pow. With beta 1e-12
// (relative) away from 1.5 the kernel changes by about 2e-11 relative, so
// the two paths must agree to 1e-10 in S, the crossings to 1e-8 px and the
// slopes of ln S there (analytic dS/dr) to 1e-8; the halo is switched on
// alone (no ghost, no stray light).
TEST(LimbSpreadModel, VectorHaloSumMatchesTheScalarLoop) {
  const CameraModel camera = Camera();
  const OverexposureScene scene = Scene(35.0, -60.0);
  Rng rng(91);
  auto uniform = [&rng](double lo, double hi) {
    return lo + (hi - lo) * Uniform01(&rng);
  };
  double worst_relative = 0.0, worst_r = 0.0, worst_slope = 0.0;
  int crossings = 0;
  // With smoothing the near cells take the smoothed kernel; without (the
  // chain's setting) the plain one.
  for (int trial = 0; trial < 10; ++trial) {
    OverexposureCalibration lanes;
    lanes.halo_exponent = 1.5;
    lanes.halo_smoothing_px = trial % 2 == 0 ? 1.5 : 0.0;
    lanes.ghost_fraction = 0.0;
    lanes.stray_fraction = 0.0;
    OverexposureCalibration scalar = lanes;
    scalar.halo_exponent = 1.5 * (1.0 + 1e-12);
    PixelCircle circle;
    circle.center_px =
        Eigen::Vector2d(uniform(300.0, 700.0), uniform(300.0, 700.0));
    circle.radius_px = uniform(70.0, 200.0) + 0.25 * trial;  // odd counts too
    const LimbSpreadModel a(lanes, camera, scene, circle);
    const LimbSpreadModel b(scalar, camera, scene, circle);
    for (int k = 0; k < 40; ++k) {
      const double theta = uniform(-kPi, kPi);
      const double r = circle.radius_px + uniform(-20.0, 60.0);
      const Eigen::Vector2d p =
          circle.center_px +
          r * Eigen::Vector2d(std::sin(theta), -std::cos(theta));
      const double sa = a.ExpectedElectrons(p), sb = b.ExpectedElectrons(p);
      ASSERT_GT(sb, 0.0);
      worst_relative = std::max(worst_relative, std::abs(sa - sb) / sb);
    }
    for (int k = 0; k < 8; ++k) {
      const double theta = -kPi + 2.0 * kPi * (k + 0.5) / 8;
      double slope_a = 0.0, slope_b = 0.0;
      const std::optional<double> ra = a.CrossingRadius(theta, 0.0, &slope_a);
      const std::optional<double> rb = b.CrossingRadius(theta, 0.0, &slope_b);
      ASSERT_EQ(ra.has_value(), rb.has_value());
      if (!ra) continue;
      ++crossings;
      worst_r = std::max(worst_r, std::abs(*ra - *rb));
      // d ln S / dr from the analytic derivative of each path.
      worst_slope = std::max(worst_slope,
                             std::abs(slope_a - slope_b) / std::abs(slope_b));
    }
  }
  EXPECT_LT(worst_relative, 1e-10);
  EXPECT_LT(worst_r, 1e-8);
  EXPECT_LT(worst_slope, 1e-8);
  EXPECT_GT(crossings, 20);
}

// The disk integration takes interior cells two at a time in SSE2 lanes
// and skips the blocks beyond the circle; the former loop (every cell
// through the general edge-cell formula) is kept as the reference. Both
// give the same cells with the same energies, only the blocks' sums are
// added in another order (by lanes). A block's variance comes from raw
// second moments (|u|^2 ~ 3e5 px^2 against ~5 px^2: about 5 digits lost),
// so the reordering moves the far blocks' smoothing term by ~1e-11 and S
// by a few 1e-13: S must agree to 1e-12 relative, the crossings and their
// slopes to 1e-9. The cases cover odd and even half-widths, cell
// sizes, a terminator across the disk and a phase where L(alpha) < 0 (some
// lit cells then have a negative radiance factor and are dropped). The
// ghost is off: its sum differs by rounding (next test).
TEST(LimbSpreadModel, PairedDiskIntegrationEqualsTheCellByCellLoop) {
  const CameraModel camera = Camera();
  Rng rng(123);
  auto uniform = [&rng](double lo, double hi) {
    return lo + (hi - lo) * Uniform01(&rng);
  };
  int compared = 0, crossings = 0;
  for (int trial = 0; trial < 8; ++trial) {
    const OverexposureScene scene =
        Scene(trial == 7 ? 145.0 : uniform(0.0, 120.0), uniform(-180, 180));
    OverexposureCalibration cal;
    cal.cell_px = trial % 3 == 0 ? 1.5 : 2.0;
    cal.ghost_fraction = 0.0;  // its factored sum: the next test
    PixelCircle circle;
    circle.center_px = Eigen::Vector2d(uniform(200.0, 800.0),
                                       uniform(200.0, 800.0));
    circle.radius_px = uniform(40.0, 240.0);
    const LimbSpreadModel paired(cal, camera, scene, circle);
    const LimbSpreadModel reference(cal, camera, scene, circle,
                                    /*reference_disk_integration=*/true);
    ASSERT_GT(reference.num_cells(), 100);
    ASSERT_EQ(paired.num_cells(), reference.num_cells());
    for (int k = 0; k < 30; ++k) {
      const double theta = uniform(-kPi, kPi);
      const double r = circle.radius_px + uniform(-30.0, 40.0);
      const Eigen::Vector2d p =
          circle.center_px +
          r * Eigen::Vector2d(std::sin(theta), -std::cos(theta));
      const double sr = reference.ExpectedElectrons(p);
      ASSERT_GT(sr, 0.0);
      EXPECT_NEAR(paired.ExpectedElectrons(p), sr, 1e-12 * sr);
      ++compared;
    }
    for (int k = 0; k < 6; ++k) {
      const double theta = -kPi + 2.0 * kPi * (k + 0.5) / 6;
      double slope_p = 0.0, slope_r = 0.0;
      const std::optional<double> rp =
          paired.CrossingRadius(theta, 0.0, &slope_p);
      const std::optional<double> rr =
          reference.CrossingRadius(theta, 0.0, &slope_r);
      ASSERT_EQ(rp.has_value(), rr.has_value());
      if (!rp) continue;
      ++crossings;
      EXPECT_NEAR(*rp, *rr, 1e-9);
      EXPECT_NEAR(slope_p, slope_r, 1e-9 * std::abs(slope_r));
    }
  }
  EXPECT_EQ(compared, 240);
  EXPECT_GT(crossings, 20);
}

// On blocks of interior cells the ghost's Gaussian is factored into one
// exp per row and one per column; the reference takes one exp per cell.
// The terms agree to a few units of rounding of the exponent (< 30 at the
// cut-off); with the reordered block sums of the disk integration (test
// above) S must agree to 1e-12 relative and the crossings to 1e-9 px, with
// the Moon near the principal point so that the ghost lies on its limb.
TEST(LimbSpreadModel, FactoredGhostSumEqualsThePerCellExp) {
  const CameraModel camera = Camera();
  Rng rng(321);
  auto uniform = [&rng](double lo, double hi) {
    return lo + (hi - lo) * Uniform01(&rng);
  };
  const OverexposureCalibration cal;
  OverexposureCalibration no_ghost = cal;
  no_ghost.ghost_fraction = 0.0;
  double worst_relative = 0.0, worst_r = 0.0, ghost_part = 0.0;
  double threshold = 0.0;
  int crossings = 0;
  for (int trial = 0; trial < 5; ++trial) {
    const OverexposureScene scene = Scene(uniform(10.0, 80.0), uniform(-180, 180));
    PixelCircle circle;
    circle.center_px = Eigen::Vector2d(camera.cx_px + uniform(-30, 30),
                                       camera.cy_px + uniform(-30, 30));
    circle.radius_px = uniform(80.0, 220.0);
    const LimbSpreadModel factored(cal, camera, scene, circle);
    const LimbSpreadModel reference(cal, camera, scene, circle,
                                    /*reference_disk_integration=*/true);
    const LimbSpreadModel without(no_ghost, camera, scene, circle);
    threshold = factored.ThresholdElectrons();
    for (int k = 0; k < 30; ++k) {
      const double theta = uniform(-kPi, kPi);
      const double r = circle.radius_px + uniform(-5.0, 40.0);
      const Eigen::Vector2d p =
          circle.center_px +
          r * Eigen::Vector2d(std::sin(theta), -std::cos(theta));
      const double sr = reference.ExpectedElectrons(p);
      ASSERT_GT(sr, 0.0);
      worst_relative = std::max(
          worst_relative, std::abs(factored.ExpectedElectrons(p) - sr) / sr);
      ghost_part = std::max(ghost_part, sr - without.ExpectedElectrons(p));
    }
    for (int k = 0; k < 6; ++k) {
      const double theta = -kPi + 2.0 * kPi * (k + 0.5) / 6;
      const std::optional<double> rf = factored.CrossingRadius(theta);
      const std::optional<double> rr = reference.CrossingRadius(theta);
      ASSERT_EQ(rf.has_value(), rr.has_value());
      if (!rf) continue;
      ++crossings;
      worst_r = std::max(worst_r, std::abs(*rf - *rr));
    }
  }
  EXPECT_LT(worst_relative, 1e-12);
  EXPECT_LT(worst_r, 1e-9);
  EXPECT_GT(crossings, 10);
  EXPECT_GT(ghost_part, 1e-4 * threshold);  // the ghost is on the limb
}

TEST(LunarLambert, NormalAlbedoAtZeroPhase) {
  // At alpha = 0, i = e: I/F = A for every mu (the definition of the normal
  // albedo for a Lommel-Seeliger-like law), with or without f(alpha).
  for (double mu : {0.1, 0.5, 1.0}) {
    EXPECT_NEAR(
        LunarLambertRadianceFactor(mu, mu, 0.0, 0.12, true), 0.12, 1e-12);
    EXPECT_NEAR(
        LunarLambertRadianceFactor(mu, mu, 0.0, 0.12, false), 0.12, 1e-12);
  }
  EXPECT_EQ(LunarLambertRadianceFactor(0.0, 0.5, 0.3, 0.12, true), 0.0);
  EXPECT_EQ(LunarLambertRadianceFactor(0.5, 0.0, 0.3, 0.12, true), 0.0);
}

// The phase function must make the disk-integrated brightness follow the
// Krisciunas-Schaefer phase curve: integrate I/F numerically over the
// visible disk (orthographic view, Sun at phase alpha) and compare.
TEST(LunarLambert, DiskIntegralFollowsThePhaseCurve) {
  auto disk_integral = [](double alpha) {
    const int n = 800;
    double sum = 0.0;
    const Eigen::Vector3d sun(std::sin(alpha), 0.0, std::cos(alpha));
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const double x = -1.0 + (i + 0.5) * 2.0 / n;
        const double y = -1.0 + (j + 0.5) * 2.0 / n;
        const double rho2 = x * x + y * y;
        if (rho2 >= 1.0) continue;
        const Eigen::Vector3d normal(x, y, std::sqrt(1.0 - rho2));
        sum += LunarLambertRadianceFactor(
            normal.dot(sun), normal.z(), alpha, 0.12, true);
      }
    }
    return sum * 4.0 / (n * n);
  };
  const double full = disk_integral(0.0);
  for (double alpha_deg : {30.0, 60.0, 90.0, 120.0}) {
    const double expected = std::pow(
        10.0, -0.4 * (0.026 * alpha_deg + 4e-9 * std::pow(alpha_deg, 4)));
    EXPECT_NEAR(
        disk_integral(alpha_deg * kDeg) / full, expected, 2e-3 * expected)
        << alpha_deg;
  }
}

// The run-end expectation against a direct simulation of the rule: rows of
// independent pixels, above threshold with probability Phi(-x / sigma),
// edge = outer edge of the last pixel of the last run of >= 3 pixels.
TEST(RunEndOffset, MatchesMonteCarloOfTheSegmentRule) {
  EXPECT_NEAR(ExpectedRunEndOffset(1e-4), 0.0, 1e-12);
  Rng rng(20240607);
  for (double sigma : {0.3, 1.0, 3.0}) {
    const int trials = 40000;
    double sum = 0.0, sum2 = 0.0;
    const int half = static_cast<int>(std::ceil(9 * sigma)) + 6;
    for (int t = 0; t < trials; ++t) {
      const double phi = Uniform01(&rng);
      int run = 0;
      double edge = NAN;
      for (int k = -half; k <= half; ++k) {
        const double x = phi + k;
        // Pixel above threshold: the signal minus the threshold, in units
        // of the noise, is -x / sigma; noise N(0, 1) is added.
        const bool is_above = -x / sigma + StandardNormal(&rng) > 0.0;
        run = is_above ? run + 1 : 0;
        if (run >= 3) edge = x + 0.5;
      }
      sum += edge;
      sum2 += edge * edge;
    }
    const double mean = sum / trials;
    const double se = std::sqrt((sum2 / trials - mean * mean) / trials);
    EXPECT_NEAR(ExpectedRunEndOffset(sigma), mean, 4.0 * se + 1e-3) << sigma;
  }
}

// Halo of a uniform disk (phase 0) against a brute-force polar integration
// of the Moffat kernel over the disk, far enough out that PSF and stray
// light are negligible (they are switched off).
TEST(LimbSpreadModel, HaloMatchesDirectIntegration) {
  OverexposureCalibration cal;
  cal.ghost_fraction = 0.0;
  cal.stray_fraction = 0.0;
  const PixelCircle circle{Eigen::Vector2d(300.0, 340.0), 90.0};
  const LimbSpreadModel model(cal, Camera(), Scene(0.0, 0.0), circle);
  const double b = model.ElectronsPerUnitRadianceFactor() * 0.12;  // I/F = A
  const double r0 = cal.halo_core_px, beta = cal.halo_exponent;
  for (double d : {8.0, 20.0, 40.0, 120.0}) {
    const Eigen::Vector2d p =
        circle.center_px + Eigen::Vector2d(0.0, -(90.0 + d));
    double sum = 0.0;
    const int nr = 600, nt = 1440;
    for (int i = 0; i < nr; ++i) {
      const double r = (i + 0.5) * 90.0 / nr;
      for (int j = 0; j < nt; ++j) {
        const double t = (j + 0.5) * 2.0 * kPi / nt;
        const Eigen::Vector2d q =
            circle.center_px + r * Eigen::Vector2d(std::cos(t), std::sin(t));
        const double q2 = (p - q).squaredNorm() / (r0 * r0);
        sum += r * std::pow(1.0 + q2, -beta);
      }
    }
    const double expected = cal.halo_fraction * b * (beta - 1.0) /
                            (kPi * r0 * r0) * sum * (90.0 / nr) *
                            (2.0 * kPi / nt);
    EXPECT_NEAR(model.ExpectedElectrons(p), expected, 4e-3 * expected) << d;
  }
}

// At the crossing the model signal equals the threshold, and the slope
// returned matches a finite difference of ln S.
TEST(LimbSpreadModel, CrossingIsOnTheThresholdWithItsSlope) {
  const OverexposureCalibration cal;
  const PixelCircle circle{Eigen::Vector2d(700.0, 400.0), 80.0};
  const LimbSpreadModel model(cal, Camera(), Scene(70.0, 40.0), circle);
  for (double theta_deg : {-20.0, 40.0, 100.0}) {
    const double theta = theta_deg * kDeg;
    double slope = 0.0;
    const std::optional<double> r = model.CrossingRadius(theta, 0.0, &slope);
    ASSERT_TRUE(r.has_value());
    EXPECT_GT(*r, 80.0);
    const Eigen::Vector2d u(std::sin(theta), -std::cos(theta));
    const double s = model.ExpectedElectrons(circle.center_px + *r * u);
    EXPECT_NEAR(
        s, model.ThresholdElectrons(), 1e-3 * model.ThresholdElectrons());
    const double h = 0.01;
    const double fd =
        (std::log(model.ExpectedElectrons(circle.center_px + (*r + h) * u)) -
         std::log(model.ExpectedElectrons(circle.center_px + (*r - h) * u))) /
        (2 * h);
    EXPECT_NEAR(slope, fd, 1e-3 * std::abs(fd));
    // From a guess on either side the same crossing is found.
    EXPECT_NEAR(*model.CrossingRadius(theta, *r + 7.0), *r, 2e-3);
    EXPECT_NEAR(*model.CrossingRadius(theta, *r - 7.0), *r, 2e-3);
  }
  // Sun on the far side (theta opposite): the dark limb has no crossing
  // beyond the disk from the direct image, yet the halo of the lit side
  // may still exceed the threshold; in a short exposure it must not.
  OverexposureScene dim = Scene(70.0, 40.0);
  dim.exposure_s = 1e-5;
  const LimbSpreadModel faint(cal, Camera(), dim, circle);
  EXPECT_FALSE(faint.CrossingRadius((40.0 + 180.0) * kDeg).has_value());
}

// Round trip: points placed on the contour the model predicts for a known
// circle (plus the noise bias) are moved back onto that circle.
TEST(CorrectOverexposedLimb, RecoversTheCircleFromItsPredictedContour) {
  OverexposureCalibration cal;
  const PixelCircle truth{Eigen::Vector2d(620.0, 380.0), 95.0};
  const OverexposureScene scene = Scene(65.0, 120.0);
  const LimbSpreadModel model(cal, Camera(), scene, truth);
  std::vector<Eigen::Vector2d> points;
  for (int k = 0; k <= 60; ++k) {
    const double theta = (120.0 - 70.0 + 140.0 * k / 60.0) * kDeg;
    double slope = 0.0;
    const std::optional<double> r = model.CrossingRadius(theta, 0.0, &slope);
    ASSERT_TRUE(r.has_value());
    const double ux = std::max(std::abs(std::sin(theta)), 0.05);
    const double sigma_r =
        model.ThresholdNoiseElectrons() / (-slope * model.ThresholdElectrons());
    const double noise = ExpectedRunEndOffset(sigma_r / ux) * ux;
    points.push_back(truth.center_px +
                     (*r + noise) *
                         Eigen::Vector2d(std::sin(theta), -std::cos(theta)));
  }
  const CircleFit inflated = FitCircle(points, CircleFitMethod::kHyper);
  ASSERT_EQ(inflated.status, LimbStatus::kOk);
  EXPECT_GT(inflated.circle.radius_px, truth.radius_px + 5.0);
  const OverexposureCorrection c = CorrectOverexposedLimb(
      points, inflated.circle, cal, Camera(), scene, CircleFitMethod::kHyper);
  ASSERT_TRUE(c.ok) << c.reason;
  EXPECT_TRUE(c.converged);
  EXPECT_LE(c.iterations, 8);
  EXPECT_NEAR(c.circle.radius_px, truth.radius_px, 0.03);
  EXPECT_NEAR((c.circle.center_px - truth.center_px).norm(), 0.0, 0.03);
  EXPECT_GT(c.mean_shift_px, 5.0);
}

// The crossing searches start from the shift of the previous hypothesis
// (or angle) instead of the previous crossing radius (R + 5 sigma at
// first): the roots are the same to the search's tolerance (it stops on a
// Newton step or a bracket under 1e-3 px), so the corrected circle and the
// mean shift agree to 1e-3 px, in fewer signal evaluations.
TEST(CorrectOverexposedLimb, PredictedSearchStartsGiveTheSameCircle) {
  Rng rng(5);
  auto uniform = [&rng](double lo, double hi) {
    return lo + (hi - lo) * Uniform01(&rng);
  };
  long evaluations_old = 0, evaluations_new = 0;
  for (int trial = 0; trial < 4; ++trial) {
    OverexposureCalibration former;
    OverexposureCalibration predicted = former;
    predicted.predict_crossing_guess = true;
    const double alpha_deg = uniform(-180.0, 180.0);
    const OverexposureScene scene = Scene(uniform(20.0, 90.0), alpha_deg);
    // One draw per statement (the order of a call's arguments is the
    // compiler's: clang drew another scene than GCC); GCC's order.
    const double v_px = uniform(300.0, 700.0);
    const double u_px = uniform(300.0, 700.0);
    const double radius_px = uniform(80.0, 200.0);
    const PixelCircle truth{Eigen::Vector2d(u_px, v_px), radius_px};
    const LimbSpreadModel model(predicted, Camera(), scene, truth);
    std::vector<Eigen::Vector2d> points;
    for (int k = 0; k <= 40; ++k) {
      const double theta = (alpha_deg - 60.0 + 120.0 * k / 40.0) * kDeg;
      const std::optional<double> r = model.CrossingRadius(theta);
      ASSERT_TRUE(r.has_value());
      points.push_back(truth.center_px +
                       *r * Eigen::Vector2d(std::sin(theta), -std::cos(theta)));
    }
    const CircleFit inflated = FitCircle(points, CircleFitMethod::kHyper);
    ASSERT_EQ(inflated.status, LimbStatus::kOk);
    const OverexposureCorrection a = CorrectOverexposedLimb(
        points, inflated.circle, former, Camera(), scene,
        CircleFitMethod::kHyper);
    const OverexposureCorrection b = CorrectOverexposedLimb(
        points, inflated.circle, predicted, Camera(), scene,
        CircleFitMethod::kHyper);
    ASSERT_TRUE(a.ok) << a.reason;
    ASSERT_TRUE(b.ok) << b.reason;
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_NEAR(b.circle.radius_px, a.circle.radius_px, 1e-3);
    EXPECT_NEAR((b.circle.center_px - a.circle.center_px).norm(), 0.0, 1e-3);
    EXPECT_NEAR(b.mean_shift_px, a.mean_shift_px, 1e-3);
    evaluations_old += a.signal_evaluations;
    evaluations_new += b.signal_evaluations;
  }
  EXPECT_GT(evaluations_old, 0);
  EXPECT_LT(evaluations_new, evaluations_old);
}

// The spread grows with the photon count: longer exposure, larger shift.
TEST(LimbSpreadModel, ShiftGrowsWithExposure) {
  const OverexposureCalibration cal;
  const PixelCircle circle{Eigen::Vector2d(300.0, 300.0), 90.0};
  double previous = 0.0;
  for (double t : {0.002, 0.010, 0.050, 0.200}) {
    OverexposureScene scene = Scene(60.0, 90.0);
    scene.exposure_s = t;
    const LimbSpreadModel model(cal, Camera(), scene, circle);
    const std::optional<double> r = model.CrossingRadius(90.0 * kDeg);
    ASSERT_TRUE(r.has_value());
    EXPECT_GT(*r - 90.0, previous) << t;
    previous = *r - 90.0;
  }
}

TEST(CorrectOverexposedLimb, ReportsBadInputs) {
  const OverexposureCalibration cal;
  const PixelCircle circle{Eigen::Vector2d(300.0, 300.0), 90.0};
  std::vector<Eigen::Vector2d> few = {{300, 200}, {310, 201}};
  EXPECT_FALSE(
      CorrectOverexposedLimb(
          few, circle, cal, Camera(), Scene(60, 90), CircleFitMethod::kHyper)
          .ok);
  std::vector<Eigen::Vector2d> nan_points(10, Eigen::Vector2d(300, 200));
  nan_points[3].x() = NAN;
  const OverexposureCorrection c =
      CorrectOverexposedLimb(nan_points,
                             circle,
                             cal,
                             Camera(),
                             Scene(60, 90),
                             CircleFitMethod::kHyper);
  EXPECT_FALSE(c.ok);
  EXPECT_FALSE(c.reason.empty());
}

TEST(OverexposureCalibration, CheckNamesTheField) {
  OverexposureCalibration cal;
  cal.halo_exponent = 0.5;
  try {
    cal.Check();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("halo_exponent"), std::string::npos);
  }
}

}  // namespace
}  // namespace limbnav
