#include "limbnav/pipeline/limb_profile.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "limbnav/util/random.h"

namespace limbnav {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The synthetic window as the header comment defines it, computed the
// direct way: the surface normal built as a vector (r_hat normalised in
// 3D), Photometry::RadianceFactor per sample, cv::GaussianBlur on the
// padded window (the computation before the closed-form mu0 and the
// output-only blur).
cv::Mat DirectWindow(int row0,
                     int col0,
                     int size,
                     const PixelCircle& circle,
                     const Eigen::Vector3d& sun,
                     const Eigen::Vector3d& los,
                     double sigma,
                     const Photometry& photometry,
                     int m,
                     double scale) {
  const Eigen::Vector3d e = los.normalized();
  const Eigen::Vector3d s = sun.normalized();
  const double phase = std::acos(std::clamp(-s.dot(e), -1.0, 1.0));
  const Eigen::Vector2d c = circle.center_px;
  const double radius = circle.radius_px;
  const int pad = static_cast<int>(std::ceil(4.0 * sigma));
  const int side = size + 2 * pad;
  cv::Mat image(side, side, CV_64FC1);
  auto value = [&](double u, double v) {
    const Eigen::Vector2d d(u - c.x(), v - c.y());
    const double dist = d.norm();
    const double rho = dist / radius;
    if (!(rho < 1.0)) return 0.0;
    const double mu = std::sqrt(1.0 - rho * rho);
    Eigen::Vector3d r_hat(d.x() / dist, d.y() / dist, 0.0);
    r_hat = (r_hat - r_hat.dot(e) * e).normalized();
    const Eigen::Vector3d n = rho * r_hat - mu * e;
    return photometry.RadianceFactor(n.dot(s), mu, phase);
  };
  for (int i = 0; i < side; ++i) {
    for (int j = 0; j < side; ++j) {
      const double u0 = col0 - pad + j, v0 = row0 - pad + i;
      double sum = 0.0;
      if (std::abs(std::hypot(u0 - c.x(), v0 - c.y()) - radius) < 1.5) {
        for (int a = 0; a < m; ++a) {
          for (int b = 0; b < m; ++b) {
            sum += value(u0 - 0.5 + (b + 0.5) / m, v0 - 0.5 + (a + 0.5) / m);
          }
        }
        sum /= m * m;
      } else {
        sum = value(u0, v0);
      }
      image.at<double>(i, j) = scale * sum;
    }
  }
  cv::GaussianBlur(image, image, cv::Size(2 * pad + 1, 2 * pad + 1), sigma,
                   sigma, cv::BORDER_REPLICATE);
  return image(cv::Rect(pad, pad, size, size)).clone();
}

// Random limb windows (circle, Sun, line of sight, window on the lit
// limb), lunar-Lambert and Lommel-Seeliger: SynthesizeLimbWindow equals the
// direct computation to rounding, and the refiner finds the same edge
// points on both to 1e-9 px.
TEST(LimbProfile, SynthesisMatchesTheDirectComputation) {
  ZernikeOptions zernike;
  zernike.edge_blur_sigma_px = 0.7;
  const ZernikeEdgeRefiner refiner(zernike);
  Rng rng(4242);
  auto uniform = [&rng](double lo, double hi) {
    return lo + (hi - lo) * Uniform01(&rng);
  };
  const int size = 15;
  double worst_value = 0.0, worst_point_px = 0.0;
  int refined = 0;
  for (ReflectanceModel model :
       {ReflectanceModel::kLunarLambert, ReflectanceModel::kLommelSeeliger}) {
    PhotometryOptions options;
    options.model = model;
    const Photometry photometry(options);
    for (int trial = 0; trial < 40; ++trial) {
      PixelCircle circle;
      circle.center_px = Eigen::Vector2d(uniform(300, 700), uniform(300, 700));
      circle.radius_px = uniform(60.0, 130.0);
      const double phase = uniform(0.2, 2.0), alpha = uniform(-kPi, kPi);
      const Eigen::Vector3d los =
          Eigen::Vector3d(uniform(-0.1, 0.1), uniform(-0.1, 0.1), 1.0)
              .normalized();
      const Eigen::Vector3d toward(std::sin(alpha), -std::cos(alpha), 0.0);
      const Eigen::Vector3d across =
          (toward - toward.dot(los) * los).normalized();
      const Eigen::Vector3d sun =
          std::cos(phase) * (-los) + std::sin(phase) * across;
      const double theta = alpha + uniform(-0.8, 0.8);
      const Eigen::Vector2d on_limb =
          circle.center_px + circle.radius_px * Eigen::Vector2d(
                                                    std::sin(theta),
                                                    -std::cos(theta));
      const int col0 = static_cast<int>(std::lround(on_limb.x())) - size / 2;
      const int row0 = static_cast<int>(std::lround(on_limb.y())) - size / 2;
      const double sigma = zernike.edge_blur_sigma_px;
      const cv::Mat direct = DirectWindow(row0, col0, size, circle, sun, los,
                                          sigma, photometry, 4, 4000.0);
      const cv::Mat fast = internal::SynthesizeLimbWindow(
          row0, col0, size, circle, sun, los, sigma, photometry, 4, 4000.0);
      double peak = 0.0;
      for (int v = 0; v < size; ++v) {
        for (int u = 0; u < size; ++u) {
          peak = std::max(peak, direct.at<double>(v, u));
        }
      }
      ASSERT_GT(peak, 100.0);  // the window holds the lit limb
      for (int v = 0; v < size; ++v) {
        for (int u = 0; u < size; ++u) {
          worst_value = std::max(
              worst_value,
              std::abs(fast.at<double>(v, u) - direct.at<double>(v, u)) /
                  peak);
        }
      }
      for (int k = -12; k <= 12; k += 3) {
        const double t = theta + k / circle.radius_px;
        const Eigen::Vector2d p =
            circle.center_px +
            circle.radius_px * Eigen::Vector2d(std::sin(t), -std::cos(t));
        const int u = static_cast<int>(std::lround(p.x())) - col0;
        const int v = static_cast<int>(std::lround(p.y())) - row0;
        const ZernikeEdge a =
            refiner.Refine(direct, u, v, 1.0 / circle.radius_px);
        const ZernikeEdge b =
            refiner.Refine(fast, u, v, 1.0 / circle.radius_px);
        ASSERT_EQ(a.status, b.status);
        if (a.status != ZernikeEdgeStatus::kOk) continue;
        ++refined;
        worst_point_px =
            std::max(worst_point_px, (a.point_px - b.point_px).norm());
      }
    }
  }
  EXPECT_LT(worst_value, 1e-13);
  EXPECT_LT(worst_point_px, 1e-9);
  EXPECT_GT(refined, 200);
}

}  // namespace
}  // namespace limbnav
