#include "limbnav/pipeline/limb_profile.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <vector>

#include "limbnav/util/error.h"

namespace limbnav {

void LimbProfileOptions::Check() const {
  photometry.Check();
  LIMBNAV_REQUIRE(samples_per_axis >= 1 && samples_per_axis <= 16,
                  "limb profile: samples_per_axis must be in [1, 16], got "
                      << samples_per_axis);
  LIMBNAV_REQUIRE(
      std::isfinite(max_correction_px) && max_correction_px > 0.0,
      "limb profile: max_correction_px must be > 0, got " << max_correction_px);
}

namespace internal {

namespace {

// The cv::GaussianBlur kernel of this size and sigma (cached per thread).
const std::vector<double>& BlurKernel(int taps, double sigma_px) {
  thread_local int cached_taps = 0;
  thread_local double cached_sigma = 0.0;
  thread_local std::vector<double> kernel;
  if (taps != cached_taps || sigma_px != cached_sigma) {
    const cv::Mat k = cv::getGaussianKernel(taps, sigma_px, CV_64F);
    kernel.assign(k.ptr<double>(0), k.ptr<double>(0) + taps);
    cached_taps = taps;
    cached_sigma = sigma_px;
  }
  return kernel;
}

}  // namespace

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
  const double radius2 = radius * radius, inv_radius2 = 1.0 / radius2;
  // For a sample at d = p - c (dist = |d|, inside the circle): with
  // d0 = (d, 0) / dist, r_hat = (d0 - (d0.e) e) / sqrt(1 - (d0.e)^2), so
  //   mu0 = n.s = rho r_hat.s - mu e.s
  //       = (d.k) / (R sqrt(1 - (d.e)^2 / dist^2)) - mu e.s,
  //   k = (s_x - e_x e.s, s_y - e_y e.s),  mu = sqrt(1 - dist^2 / R^2):
  // two square roots and one division a sample.
  const double es = e.dot(s);
  const double kx = s.x() - e.x() * es, ky = s.y() - e.y() * es;
  double albedo_f = 0.0, weight_l = 0.0;
  const bool lunar_lambert =
      photometry.LunarLambertTerms(phase_rad, &albedo_f, &weight_l);
  auto value = [&](double u, double v) {
    const double dx = u - c.x(), dy = v - c.y();
    const double dist2 = dx * dx + dy * dy;
    if (!(dist2 < radius2)) return 0.0;
    if (!(dist2 > 0.0)) return photometry.RadianceFactor(-es, 1.0, phase_rad);
    const double mu = std::sqrt(1.0 - dist2 * inv_radius2);
    const double de = dx * e.x() + dy * e.y();
    const double mu0 =
        (dx * kx + dy * ky) / (radius * std::sqrt(1.0 - de * de / dist2)) -
        mu * es;
    if (!lunar_lambert) return photometry.RadianceFactor(mu0, mu, phase_rad);
    return Photometry::LunarLambertFromTerms(albedo_f, weight_l, mu0, mu);
  };
  const int pad =
      psf_sigma_px > 0.0 ? static_cast<int>(std::ceil(4.0 * psf_sigma_px)) : 0;
  const int side = size + 2 * pad;
  thread_local std::vector<double> raw, rows;
  raw.resize(static_cast<std::size_t>(side) * side);
  const int m = samples_per_axis;
  const double inv_m2 = 1.0 / (m * m);
  // Pixels within 1.5 px of the circle: |dist - R| < 1.5, i.e. dist^2 in
  // ((R - 1.5)^2, (R + 1.5)^2) (R > 1.5; else every pixel near the centre).
  const double near_lo2 = radius > 1.5 ? (radius - 1.5) * (radius - 1.5) : -1.0;
  const double near_hi2 = (radius + 1.5) * (radius + 1.5);
  for (int i = 0; i < side; ++i) {
    const double v0 = row0 - pad + i;
    for (int j = 0; j < side; ++j) {
      const double u0 = col0 - pad + j;
      const double du = u0 - c.x(), dv = v0 - c.y();
      const double d2 = du * du + dv * dv;
      double sum = 0.0;
      if (d2 > near_lo2 && d2 < near_hi2 && m > 1) {
        for (int a = 0; a < m; ++a) {
          for (int b = 0; b < m; ++b) {
            sum += value(u0 - 0.5 + (b + 0.5) / m, v0 - 0.5 + (a + 0.5) / m);
          }
        }
        sum *= inv_m2;
      } else {
        sum = value(u0, v0);
      }
      raw[static_cast<std::size_t>(i) * side + j] = scale * sum;
    }
  }
  cv::Mat out(size, size, CV_64FC1);
  if (pad == 0) {
    for (int i = 0; i < size; ++i) {
      for (int j = 0; j < size; ++j) out.at<double>(i, j) = raw[i * side + j];
    }
    return out;
  }
  // The PSF: cv::GaussianBlur's kernel, rows then columns, computed only
  // for the size x size output (each tap reads a synthesised pixel, so
  // the border rule never enters).
  const int taps = 2 * pad + 1;
  const std::vector<double>& kernel = BlurKernel(taps, psf_sigma_px);
  rows.resize(static_cast<std::size_t>(side) * size);
  for (int i = 0; i < side; ++i) {
    const double* in = &raw[static_cast<std::size_t>(i) * side];
    double* row = &rows[static_cast<std::size_t>(i) * size];
    for (int j = 0; j < size; ++j) {
      double sum = 0.0;
      for (int k = 0; k < taps; ++k) sum += kernel[k] * in[j + k];
      row[j] = sum;
    }
  }
  for (int i = 0; i < size; ++i) {
    double* o = out.ptr<double>(i);
    for (int j = 0; j < size; ++j) {
      double sum = 0.0;
      for (int k = 0; k < taps; ++k) {
        sum += kernel[k] * rows[static_cast<std::size_t>(i + k) * size + j];
      }
      o[j] = sum;
    }
  }
  return out;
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
      const Eigen::Vector2d q = edge.point_px + Eigen::Vector2d(w.col0, w.row0);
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
