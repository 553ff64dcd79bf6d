#include "limbnav/ip/windows_cycle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <set>
#include <utility>
#include <vector>

#include "limbnav/ip/ip_synthetic_test_util.h"
#include "limbnav/ip/light.h"
#include "limbnav/ip/limb_options.h"
#include "limbnav/ip/segments_cycle.h"
#include "limbnav/util/error.h"
#include "limbnav/util/random.h"

namespace limbnav {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

CameraModel TestCamera() {
  return CameraModel::FromFov(1024, 1024, 20.0 * kDeg);
}

double AngleDifference(double a, double b) {
  return std::remainder(a - b, 2.0 * std::numbers::pi);
}

TEST(PlaceLimbWindows, EqualArcsOnTheLitHalfWithMargin) {
  const CameraModel camera = TestCamera();
  WindowsCycleOptions options;
  options.n_windows = 12;
  options.max_windows = 16;
  const double alpha = 60.0 * kDeg;
  const CoarseLimb coarse{PixelCircle{Eigen::Vector2d(500.0, 520.0), 90.0},
                          false};
  const WindowPlan plan = PlaceLimbWindows(coarse, alpha, camera, options);
  ASSERT_EQ(plan.status, LimbStatus::kOk);
  ASSERT_EQ(plan.windows.size(), 12u);
  const double half_arc = 90.0 * kDeg - options.junction_margin_rad;
  const double spacing = 2.0 * half_arc / 12.0;
  for (size_t k = 0; k < plan.windows.size(); ++k) {
    const Window& w = plan.windows[k];
    EXPECT_EQ(w.size, 15);
    EXPECT_TRUE(w.pixels.empty());
    // Position angle on the arc, equally spaced, centred on alpha.
    const double expected = alpha - half_arc + (k + 0.5) * spacing;
    EXPECT_NEAR(AngleDifference(plan.limb_angle_rad[k], expected), 0.0, 1e-3);
    // The window centre is the rounded limb point.
    const Eigen::Vector2d limb =
        coarse.circle.center_px +
        coarse.circle.radius_px * TowardSunInImage(expected);
    EXPECT_LE(std::abs(w.col0 + 7 - limb.x()), 0.5 + 1e-9);
    EXPECT_LE(std::abs(w.row0 + 7 - limb.y()), 0.5 + 1e-9);
    // Away from the junctions (alpha +- 90 deg) by the margin.
    EXPECT_LT(std::abs(AngleDifference(plan.limb_angle_rad[k], alpha)),
              half_arc);
  }
  options.n_windows = 40;  // more than the STR allows
  EXPECT_EQ(PlaceLimbWindows(coarse, alpha, camera, options).windows.size(),
            16u);
}

TEST(PlaceLimbWindows, RespectsTheDetectorBounds) {
  const CameraModel camera = TestCamera();
  const WindowsCycleOptions options;
  // Moon at the left edge, lit from the left: much of the arc is outside.
  const CoarseLimb coarse{PixelCircle{Eigen::Vector2d(40.0, 500.0), 90.0},
                          false};
  const WindowPlan plan =
      PlaceLimbWindows(coarse, 270.0 * kDeg, camera, options);
  ASSERT_EQ(plan.status, LimbStatus::kOk);
  EXPECT_FALSE(plan.windows.empty());
  for (const Window& w : plan.windows) {
    EXPECT_GE(w.col0, 0);
    EXPECT_GE(w.row0, 0);
    EXPECT_LE(w.col0 + w.size, 1024);
    EXPECT_LE(w.row0 + w.size, 1024);
  }
  // Entirely off the detector: no windows.
  const CoarseLimb outside{PixelCircle{Eigen::Vector2d(-500.0, 500.0), 90.0},
                           false};
  EXPECT_EQ(PlaceLimbWindows(outside, 0.0, camera, options).status,
            LimbStatus::kNoWindows);
  const CoarseLimb bad{
      PixelCircle{Eigen::Vector2d(std::numeric_limits<double>::quiet_NaN(), 1),
                  90.0},
      false};
  EXPECT_EQ(PlaceLimbWindows(bad, 0.0, camera, options).status,
            LimbStatus::kBadInput);
}

struct SyntheticMoon {
  Eigen::Vector2d center{487.6, 530.2};
  double radius = 85.3;
  double alpha = 60.0 * kDeg;
  double sigma = 1.0;
  cv::Mat image;
};

SyntheticMoon MakeMoon(double noise_dn, uint64_t seed) {
  SyntheticMoon moon;
  moon.image = testing::RenderBlurredDisk(1024,
                                          1024,
                                          moon.center,
                                          moon.radius,
                                          moon.sigma,
                                          100.0,
                                          3000.0,
                                          TowardSunInImage(moon.alpha));
  if (noise_dn > 0.0) {
    Rng rng(seed);
    for (int v = 0; v < moon.image.rows; ++v) {
      for (int u = 0; u < moon.image.cols; ++u) {
        moon.image.at<double>(v, u) += noise_dn * StandardNormal(&rng);
      }
    }
  }
  return moon;
}

std::vector<Window> ReadPlan(const WindowPlan& plan,
                             const cv::Mat& image,
                             double saturation = 4095.0) {
  std::vector<Window> windows;
  for (const Window& w : plan.windows) {
    windows.push_back(
        testing::ReadWindow(image, w.row0, w.col0, w.size, saturation));
  }
  return windows;
}

WindowsCycleResult RunOnMoon(const SyntheticMoon& moon,
                             const CoarseLimb& coarse,
                             const WindowsCycleOptions& options) {
  const CameraModel camera = TestCamera();
  const WindowPlan plan = PlaceLimbWindows(coarse, moon.alpha, camera, options);
  EXPECT_EQ(plan.status, LimbStatus::kOk);
  return RunWindowsCycle(ReadPlan(plan, moon.image), coarse, camera, options);
}

// Half-lit disk convolved with a Gaussian PSF (sigma 1 px) and pixel
// integrated, coarse circle off by about a pixel: the default windows cycle
// recovers the geometric radius and centre to better than 0.1 px (measured:
// a few thousandths).
TEST(WindowsCycle, RecoversSmoothDiskRadius) {
  const SyntheticMoon moon = MakeMoon(0.0, 0);
  const CoarseLimb coarse{
      PixelCircle{moon.center + Eigen::Vector2d(0.8, -0.6), moon.radius + 1.2},
      false};
  LimbExtractionOptions options = LimbExtractionOptions::DefaultOptions();
  options.windows.zernike.edge_blur_sigma_px = moon.sigma;
  const WindowsCycleResult result = RunOnMoon(moon, coarse, options.windows);
  ASSERT_EQ(result.status, LimbStatus::kOk);
  std::printf(
      "default: radius error %+.4f px, centre error %.4f px, "
      "%d refined, %d inliers, rms %.3f px\n",
      result.fit.circle.radius_px - moon.radius,
      (result.fit.circle.center_px - moon.center).norm(),
      result.n_refined,
      result.fit.n_inliers,
      result.fit.rms_px);
  EXPECT_NEAR(result.fit.circle.radius_px, moon.radius, 0.1);
  EXPECT_LT((result.fit.circle.center_px - moon.center).norm(), 0.1);
  EXPECT_GT(result.n_refined, 100);
  EXPECT_EQ(result.n_windows, 16);
  for (const auto& p : result.limb_points_px) {
    EXPECT_LT(std::abs((p - moon.center).norm() - moon.radius), 0.05);
  }
  // Without the curvature correction the curved limb biases the radius
  // outwards by ~(sigma_eff^2 + 0.07 R^2) / R_px (zernike.h).
  LimbExtractionOptions flat = options;
  flat.windows.correct_edge_curvature = false;
  const WindowsCycleResult uncorrected = RunOnMoon(moon, coarse, flat.windows);
  ASSERT_EQ(uncorrected.status, LimbStatus::kOk);
  std::printf("no curvature correction: radius error %+.4f px\n",
              uncorrected.fit.circle.radius_px - moon.radius);
  EXPECT_GT(uncorrected.fit.circle.radius_px - moon.radius, 0.01);
  EXPECT_LT(std::abs(result.fit.circle.radius_px - moon.radius),
            0.5 * (uncorrected.fit.circle.radius_px - moon.radius));
  // The study's settings (5 x 5 step operator, no blur correction) on the
  // same data: the step model pulls each point towards its mask centre, a
  // subpixel-phase dependent error that shows as scatter about the circle.
  const WindowsCycleResult paper =
      RunOnMoon(moon, coarse, LimbExtractionOptions::PaperOptions().windows);
  ASSERT_EQ(paper.status, LimbStatus::kOk);
  std::printf(
      "paper:   radius error %+.4f px, centre error %.4f px, "
      "rms %.3f px\n",
      paper.fit.circle.radius_px - moon.radius,
      (paper.fit.circle.center_px - moon.center).norm(),
      paper.fit.rms_px);
  EXPECT_GT(paper.fit.rms_px, 5.0 * result.fit.rms_px);
}

TEST(WindowsCycle, RecoversSmoothDiskRadiusWithNoise) {
  const SyntheticMoon moon = MakeMoon(15.0, 2024);
  const CoarseLimb coarse{
      PixelCircle{moon.center + Eigen::Vector2d(-1.0, 0.7), moon.radius - 0.9},
      false};
  WindowsCycleOptions options = LimbExtractionOptions::DefaultOptions().windows;
  options.zernike.edge_blur_sigma_px = moon.sigma;
  const WindowsCycleResult result = RunOnMoon(moon, coarse, options);
  ASSERT_EQ(result.status, LimbStatus::kOk);
  std::printf(
      "noisy (15 DN on a 2900 DN step): radius error %+.4f px, "
      "centre error %.4f px, rms %.3f px\n",
      result.fit.circle.radius_px - moon.radius,
      (result.fit.circle.center_px - moon.center).norm(),
      result.fit.rms_px);
  EXPECT_NEAR(result.fit.circle.radius_px, moon.radius, 0.1);
  EXPECT_LT((result.fit.circle.center_px - moon.center).norm(), 0.15);
}

// Full chain on one synthetic image: segments (threshold) -> coarse circle
// -> window placement -> windows -> subpixel circle.
TEST(WindowsCycle, ChainFromSegments) {
  const SyntheticMoon moon = MakeMoon(0.0, 0);
  const CameraModel camera = TestCamera();
  const LimbExtractionOptions options = LimbExtractionOptions::DefaultOptions();
  const SegmentSet segments = testing::ThresholdSegments(moon.image, 400.0);
  const SegmentsCycleResult coarse_fit =
      RunSegmentsCycle(segments, moon.alpha, camera, options.segments);
  ASSERT_EQ(coarse_fit.status, LimbStatus::kOk);
  const CoarseLimb coarse{coarse_fit.fit.circle,
                          coarse_fit.fit.in_undistorted_pixels};
  // A low threshold puts the segment limb outside the geometric one.
  EXPECT_GT(coarse.circle.radius_px, moon.radius);
  const WindowsCycleResult fine = RunOnMoon(moon, coarse, options.windows);
  ASSERT_EQ(fine.status, LimbStatus::kOk);
  EXPECT_NEAR(fine.fit.circle.radius_px, moon.radius, 0.1);
  EXPECT_LT((fine.fit.circle.center_px - moon.center).norm(), 0.1);
}

TEST(WindowsCycle, BadInputsGiveStatusCodes) {
  const CameraModel camera = TestCamera();
  const WindowsCycleOptions options;
  const CoarseLimb coarse{PixelCircle{Eigen::Vector2d(500, 500), 80.0}, false};
  EXPECT_EQ(RunWindowsCycle({}, coarse, camera, options).status,
            LimbStatus::kNoWindows);
  // All windows saturated.
  std::vector<Window> saturated(4);
  for (int k = 0; k < 4; ++k) {
    saturated[k].row0 = 400 + 20 * k;
    saturated[k].col0 = 560;
    saturated[k].size = 15;
    saturated[k].pixels.assign(15 * 15, 4095);
  }
  EXPECT_EQ(RunWindowsCycle(saturated, coarse, camera, options).status,
            LimbStatus::kAllSaturated);
  // Wrong pixel count.
  std::vector<Window> broken(1);
  broken[0].size = 15;
  broken[0].pixels.assign(10, 0);
  EXPECT_EQ(RunWindowsCycle(broken, coarse, camera, options).status,
            LimbStatus::kBadInput);
  // Flat windows (no edge): too few points.
  std::vector<Window> flat = saturated;
  for (auto& w : flat) w.pixels.assign(15 * 15, 800);
  const WindowsCycleResult flat_result =
      RunWindowsCycle(flat, coarse, camera, options);
  EXPECT_EQ(flat_result.status, LimbStatus::kTooFewPoints);
  EXPECT_EQ(flat_result.n_windows_no_edge, 4);
  // NaN coarse circle.
  CoarseLimb nan_coarse = coarse;
  nan_coarse.circle.radius_px = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(RunWindowsCycle(flat, nan_coarse, camera, options).status,
            LimbStatus::kBadInput);
}

TEST(WindowsCycle, LogKernelIsZeroSumAndNegativeAtCentre) {
  const cv::Mat k = internal::LogKernel(1.0);
  EXPECT_EQ(k.rows, 7);
  EXPECT_NEAR(cv::sum(k)[0], 0.0, 1e-15);
  EXPECT_LT(k.at<double>(3, 3), 0.0);
  EXPECT_GT(k.at<double>(3, 0), 0.0);
}

// The hand-written filters against OpenCV's (an independent
// implementation): the LoG correlation to rounding, on the full image and
// on a sub-range (entries outside it untouched); the Sobel magnitude
// exactly (integer data).
TEST(WindowsCycleFilters, MatchOpenCv) {
  Rng rng(7);
  const cv::Mat kernel = internal::LogKernel(1.0);
  for (const auto& [rows, cols] : {std::pair{15, 15}, std::pair{9, 13}}) {
    std::vector<uint16_t> pixels(rows * cols);
    cv::Mat image(rows, cols, CV_64FC1);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        pixels[r * cols + c] = static_cast<uint16_t>(4095 * Uniform01(&rng));
        image.at<double>(r, c) = pixels[r * cols + c];
      }
    }
    cv::Mat reference;
    cv::filter2D(image,
                 reference,
                 CV_64F,
                 kernel,
                 cv::Point(-1, -1),
                 0.0,
                 cv::BORDER_REPLICATE);
    std::vector<double> out(rows * cols, -12345.0);
    internal::CorrelateReplicated(
        image.ptr<double>(0), rows, cols, kernel, 0, rows, 0, cols, out.data());
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        EXPECT_NEAR(out[r * cols + c], reference.at<double>(r, c), 1e-10)
            << r << ", " << c;
      }
    }
    std::vector<double> part(rows * cols, -12345.0);
    internal::CorrelateReplicated(image.ptr<double>(0),
                                  rows,
                                  cols,
                                  kernel,
                                  2,
                                  rows - 1,
                                  1,
                                  cols - 3,
                                  part.data());
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const bool inside = r >= 2 && r < rows - 1 && c >= 1 && c < cols - 3;
        EXPECT_EQ(part[r * cols + c], inside ? out[r * cols + c] : -12345.0);
      }
    }
    cv::Mat gu, gv;
    cv::Sobel(image, gu, CV_64F, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
    cv::Sobel(image, gv, CV_64F, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
    std::vector<int64_t> g2(rows * cols);
    internal::SobelSquaredMagnitude(pixels.data(), rows, cols, g2.data());
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const double u = gu.at<double>(r, c), v = gv.at<double>(r, c);
        EXPECT_EQ(static_cast<double>(g2[r * cols + c]), u * u + v * v);
      }
    }
  }
}

// Zero-crossing candidates of each window against a direct search over the
// whole window with OpenCV's filters (LoG everywhere, Sobel, magnitude):
// restricting the LoG to the mask's reach must not change them.
TEST(WindowsCycle, CandidatesMatchAWholeWindowOpenCvSearch) {
  const CameraModel camera = TestCamera();
  for (int mask : {3, 5, 7}) {
    for (uint64_t seed : {1u, 2u}) {
      const SyntheticMoon moon = MakeMoon(20.0, seed);
      const CoarseLimb coarse{
          PixelCircle{moon.center + Eigen::Vector2d(0.6, -0.4),
                      moon.radius + 0.8},
          false};
      WindowsCycleOptions options =
          LimbExtractionOptions::DefaultOptions().windows;
      options.zernike.mask_size = mask;
      const WindowPlan plan =
          PlaceLimbWindows(coarse, moon.alpha, camera, options);
      ASSERT_EQ(plan.status, LimbStatus::kOk);
      const cv::Mat kernel = internal::LogKernel(options.log_sigma_px);
      int total = 0;
      for (const Window& window : ReadPlan(plan, moon.image)) {
        const int w = window.size, half = mask / 2;
        cv::Mat image(w, w, CV_64FC1);
        for (int r = 0; r < w; ++r) {
          for (int c = 0; c < w; ++c) image.at<double>(r, c) = window.at(r, c);
        }
        cv::Mat log, gu, gv, grad;
        cv::filter2D(image,
                     log,
                     CV_64F,
                     kernel,
                     cv::Point(-1, -1),
                     0.0,
                     cv::BORDER_REPLICATE);
        cv::Sobel(image, gu, CV_64F, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
        cv::Sobel(image, gv, CV_64F, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
        cv::magnitude(gu, gv, grad);
        double grad_max = 0.0;
        cv::minMaxLoc(grad, nullptr, &grad_max);
        std::set<std::pair<int, int>> expected;
        for (int r = 0; r < w; ++r) {
          for (int c = 0; c < w; ++c) {
            for (const auto& [r1, c1] :
                 {std::pair{r, c + 1}, std::pair{r + 1, c}}) {
              if (r1 >= w || c1 >= w) continue;
              const double a = log.at<double>(r, c), b = log.at<double>(r1, c1);
              if (!(a * b < 0.0)) continue;
              const bool first = std::abs(a) <= std::abs(b);
              const int rr = first ? r : r1, cc = first ? c : c1;
              if (rr < half || cc < half || rr >= w - half || cc >= w - half) {
                continue;
              }
              if (grad.at<double>(rr, cc) <
                  options.min_gradient_fraction * grad_max) {
                continue;
              }
              expected.emplace(rr, cc);
            }
          }
        }
        const WindowsCycleResult one =
            RunWindowsCycle({window}, coarse, camera, options);
        EXPECT_EQ(one.n_candidates, static_cast<int>(expected.size()))
            << "mask " << mask << " window at " << window.row0 << ", "
            << window.col0;
        total += one.n_candidates;
      }
      EXPECT_GT(total, 50);
    }
  }
}

TEST(WindowsCycle, OptionsCheck) {
  WindowsCycleOptions options;
  options.window_size_px = 14;
  EXPECT_THROW(options.Check(), Error);
  options = WindowsCycleOptions{};
  options.junction_margin_rad = 2.0;
  EXPECT_THROW(options.Check(), Error);
  options = WindowsCycleOptions{};
  options.window_size_px = 5;
  options.zernike.mask_size = 7;
  EXPECT_THROW(options.Check(), Error);
}

}  // namespace
}  // namespace limbnav
