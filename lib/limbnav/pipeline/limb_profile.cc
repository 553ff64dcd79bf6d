#include "limbnav/pipeline/limb_profile.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "limbnav/util/error.h"

namespace limbnav {

void LimbProfileOptions::Check() const {
  photometry.Check();
  LIMBNAV_REQUIRE(samples_per_axis >= 1 && samples_per_axis <= 16,
                  "limb profile: samples_per_axis must be in [1, 16], got "
                      << samples_per_axis);
  LIMBNAV_REQUIRE(std::isfinite(max_correction_px) && max_correction_px > 0.0,
                  "limb profile: max_correction_px must be > 0, got "
                      << max_correction_px);
}

namespace internal {

cv::Mat SynthesizeLimbWindow(int row0,
                             int col0,
                             int size,
                             const PixelCircle& circle_px,
                             const Eigen::Vector3d& sun_in_cam,
                             const Eigen::Vector3d& los_cam,
                             double psf_sigma_px,
                             const Photometry& photometry,
                             int samples_per_axis,
                             double scale) {
  const Eigen::Vector3d e = los_cam.normalized();
  const Eigen::Vector3d s = sun_in_cam.normalized();
  const double phase_rad = std::acos(std::clamp(-s.dot(e), -1.0, 1.0));
  const Eigen::Vector2d c = circle_px.center_px;
  const double radius = circle_px.radius_px;
  const int pad = static_cast<int>(std::ceil(4.0 * psf_sigma_px));
  const int side = size + 2 * pad;
  cv::Mat image(side, side, CV_64FC1);
  auto value = [&](double u, double v) {
    const Eigen::Vector2d d(u - c.x(), v - c.y());
    const double dist = d.norm();
    const double rho = dist / radius;
    if (!(rho < 1.0)) return 0.0;
    if (!(dist > 0.0)) return photometry.RadianceFactor(-e.dot(s), 1.0, phase_rad);
    const double mu = std::sqrt(1.0 - rho * rho);
    Eigen::Vector3d r_hat(d.x() / dist, d.y() / dist, 0.0);
    r_hat = (r_hat - r_hat.dot(e) * e).normalized();
    const Eigen::Vector3d n = rho * r_hat - mu * e;
    return photometry.RadianceFactor(n.dot(s), mu, phase_rad);
  };
  const int m = samples_per_axis;
  for (int i = 0; i < side; ++i) {
    const double v0 = row0 - pad + i;
    for (int j = 0; j < side; ++j) {
      const double u0 = col0 - pad + j;
      const double d_edge = std::abs(std::hypot(u0 - c.x(), v0 - c.y()) - radius);
      double sum = 0.0;
      if (d_edge < 1.5 && m > 1) {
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
  if (psf_sigma_px > 0.0) {
    cv::GaussianBlur(image,
                     image,
                     cv::Size(2 * pad + 1, 2 * pad + 1),
                     psf_sigma_px,
                     psf_sigma_px,
                     cv::BORDER_REPLICATE);
  }
  return image(cv::Rect(pad, pad, size, size)).clone();
}

}  // namespace internal

LimbProfileCorrection CorrectLimbProfile(const std::vector<Window>& windows,
                                         const PixelCircle& circle_px,
                                         const Eigen::Vector3d& sun_in_cam,
                                         const CameraModel& camera,
                                         const ZernikeOptions& zernike,
                                         bool correct_edge_curvature,
                                         const LimbProfileOptions& options,
                                         std::vector<Eigen::Vector2d>* points) {
  LimbProfileCorrection out;
  out.n_points = static_cast<int>(points->size());
  const std::optional<Eigen::Vector3d> los =
      camera.PixelToRay(circle_px.center_px);
  if (!los || !(circle_px.radius_px > 0.0) || !sun_in_cam.allFinite() ||
      !(sun_in_cam.norm() > 0.0)) {
    return out;
  }
  // Photometry tabulates its phase terms on construction (2 M
  // instructions): one per thread, rebuilt only if the options change.
  thread_local std::unique_ptr<Photometry> cached;
  if (cached == nullptr ||
      cached->options().model != options.photometry.model ||
      cached->options().normal_albedo != options.photometry.normal_albedo ||
      cached->options().phase_function != options.photometry.phase_function) {
    cached = std::make_unique<Photometry>(options.photometry);
  }
  const Photometry& photometry = *cached;
  ZernikeOptions refine_options = zernike;
  refine_options.saturation_dn = std::numeric_limits<double>::infinity();
  const ZernikeEdgeRefiner refiner(refine_options);
  const double curvature =
      correct_edge_curvature ? 1.0 / circle_px.radius_px : 0.0;
  const Eigen::Vector2d c = circle_px.center_px;
  // Scale of the synthetic windows: the refiner's step threshold is in DN.
  constexpr double kScaleDn = 4000.0;
  double sum_delta = 0.0;
  std::vector<bool> done(points->size(), false);
  for (const Window& w : windows) {
    std::vector<int> inside;
    for (std::size_t k = 0; k < points->size(); ++k) {
      const Eigen::Vector2d& p = (*points)[k];
      if (!done[k] && p.x() >= w.col0 - 0.5 && p.x() < w.col0 + w.size - 0.5 &&
          p.y() >= w.row0 - 0.5 && p.y() < w.row0 + w.size - 0.5) {
        inside.push_back(static_cast<int>(k));
      }
    }
    if (inside.empty()) continue;
    const cv::Mat synthetic =
        internal::SynthesizeLimbWindow(w.row0,
                                       w.col0,
                                       w.size,
                                       circle_px,
                                       sun_in_cam,
                                       *los,
                                       zernike.edge_blur_sigma_px,
                                       photometry,
                                       options.samples_per_axis,
                                       kScaleDn);
    for (int k : inside) {
      done[k] = true;
      Eigen::Vector2d& p = (*points)[k];
      const int u = static_cast<int>(std::lround(p.x())) - w.col0;
      const int v = static_cast<int>(std::lround(p.y())) - w.row0;
      const ZernikeEdge edge = refiner.Refine(synthetic, u, v, curvature);
      if (edge.status != ZernikeEdgeStatus::kOk) continue;
      const Eigen::Vector2d q =
          edge.point_px + Eigen::Vector2d(w.col0, w.row0);
      const double delta = (q - c).norm() - circle_px.radius_px;
      if (!(std::abs(delta) <= options.max_correction_px)) continue;
      const Eigen::Vector2d radial = (p - c).normalized();
      p -= delta * radial;
      sum_delta += delta;
      ++out.n_corrected;
    }
  }
  if (out.n_corrected > 0) out.mean_delta_px = sum_delta / out.n_corrected;
  return out;
}

}  // namespace limbnav
