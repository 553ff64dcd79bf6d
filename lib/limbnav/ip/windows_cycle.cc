#include "limbnav/ip/windows_cycle.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <set>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "limbnav/ip/light.h"
#include "limbnav/util/error.h"

namespace limbnav {

void WindowsCycleOptions::Check() const {
  LIMBNAV_REQUIRE(n_windows >= 1,
                  "windows.n_windows: " << n_windows << " must be >= 1");
  LIMBNAV_REQUIRE(max_windows >= 1,
                  "windows.max_windows: " << max_windows << " must be >= 1");
  LIMBNAV_REQUIRE(
      window_size_px >= 5 && window_size_px <= 255 && window_size_px % 2 == 1,
      "windows.window_size_px: " << window_size_px
                                 << " must be odd, in [5, 255]");
  LIMBNAV_REQUIRE(window_size_px >= zernike.mask_size,
                  "windows.window_size_px: "
                      << window_size_px << " must be >= zernike.mask_size ("
                      << zernike.mask_size << ")");
  LIMBNAV_REQUIRE(std::isfinite(junction_margin_rad) &&
                      junction_margin_rad >= 0.0 &&
                      junction_margin_rad < std::numbers::pi / 2.0,
                  "windows.junction_margin_rad: " << junction_margin_rad
                                                  << " must be in [0, pi/2)");
  LIMBNAV_REQUIRE(
      std::isfinite(log_sigma_px) && log_sigma_px >= 0.5 && log_sigma_px <= 5.0,
      "windows.log_sigma_px: " << log_sigma_px << " must be in [0.5, 5]");
  LIMBNAV_REQUIRE(min_gradient_fraction >= 0.0 && min_gradient_fraction < 1.0,
                  "windows.min_gradient_fraction: " << min_gradient_fraction
                                                    << " must be in [0, 1)");
  LIMBNAV_REQUIRE(
      std::isfinite(min_window_contrast_dn) && min_window_contrast_dn >= 0.0,
      "windows.min_window_contrast_dn: " << min_window_contrast_dn
                                         << " must be >= 0");
  LIMBNAV_REQUIRE(
      max_normal_error_rad > 0.0 && max_normal_error_rad <= std::numbers::pi,
      "windows.max_normal_error_rad: " << max_normal_error_rad
                                       << " must be in (0, pi]");
  LIMBNAV_REQUIRE(std::isfinite(saturation_dn) && saturation_dn > 0.0,
                  "windows.saturation_dn: " << saturation_dn << " must be > 0");
  zernike.Check();
  fit.Check();
}

namespace internal {

cv::Mat LogKernel(double sigma_px) {
  const int radius = static_cast<int>(std::ceil(3.0 * sigma_px));
  const int size = 2 * radius + 1;
  cv::Mat kernel(size, size, CV_64FC1);
  const double s2 = sigma_px * sigma_px;
  double sum = 0.0;
  for (int r = 0; r < size; ++r) {
    for (int c = 0; c < size; ++c) {
      const double x = c - radius, y = r - radius;
      const double q = (x * x + y * y) / (2.0 * s2);
      const double value =
          (q - 1.0) * std::exp(-q) / (std::numbers::pi * s2 * s2);
      kernel.at<double>(r, c) = value;
      sum += value;
    }
  }
  kernel -= sum / (size * size);  // zero response on flat regions
  return kernel;
}

void CorrelateReplicated(const double* image,
                         int rows,
                         int cols,
                         const cv::Mat& kernel,
                         int r0,
                         int r1,
                         int c0,
                         int c1,
                         double* out) {
  CHECK(kernel.type() == CV_64FC1 && kernel.rows == kernel.cols &&
        kernel.rows % 2 == 1)
      << "CorrelateReplicated: square odd CV_64FC1 kernel";
  CHECK(rows >= 1 && cols >= 1 && 0 <= r0 && r1 <= rows && 0 <= c0 &&
        c1 <= cols)
      << "CorrelateReplicated: range outside the image";
  if (r0 >= r1 || c0 >= c1) return;
  const int k = kernel.rows;
  const int h = k / 2;
  // The rows [r0 - h, r1 + h) x columns [c0 - h, c1 + h) of the image with
  // its border replicated, so the taps need no clamping.
  const int pr = r1 - r0 + 2 * h, pc = c1 - c0 + 2 * h;
  std::vector<double> padded(static_cast<size_t>(pr) * pc);
  for (int r = 0; r < pr; ++r) {
    const double* src = image + std::clamp(r0 - h + r, 0, rows - 1) * cols;
    double* dst = padded.data() + static_cast<size_t>(r) * pc;
    for (int c = 0; c < pc; ++c)
      dst[c] = src[std::clamp(c0 - h + c, 0, cols - 1)];
  }
  const double* kw = kernel.ptr<double>(0);  // continuous (k x k)
  // Each output's sum runs over the taps in row-major order from 0, one
  // multiply and one add per tap (no fused multiply-add, so SSE2 lanes and
  // scalar code give the same bits); neighbouring outputs of a row are
  // accumulated side by side, four, two, then one at a time.
  for (int r = r0; r < r1; ++r) {
    const double* top = padded.data() + static_cast<size_t>(r - r0) * pc;
    double* dst = out + static_cast<size_t>(r) * cols;
    int c = c0;
#if defined(__SSE2__)
    for (; c + 4 <= c1; c += 4) {
      __m128d s01 = _mm_setzero_pd(), s23 = _mm_setzero_pd();
      for (int i = 0; i < k; ++i) {
        const double* src = top + static_cast<size_t>(i) * pc + (c - c0);
        const double* weights = kw + i * k;
        for (int j = 0; j < k; ++j) {
          const __m128d weight = _mm_set1_pd(weights[j]);
          s01 = _mm_add_pd(s01, _mm_mul_pd(weight, _mm_loadu_pd(src + j)));
          s23 = _mm_add_pd(s23, _mm_mul_pd(weight, _mm_loadu_pd(src + j + 2)));
        }
      }
      _mm_storeu_pd(dst + c, s01);
      _mm_storeu_pd(dst + c + 2, s23);
    }
    for (; c + 2 <= c1; c += 2) {
      __m128d s01 = _mm_setzero_pd();
      for (int i = 0; i < k; ++i) {
        const double* src = top + static_cast<size_t>(i) * pc + (c - c0);
        const double* weights = kw + i * k;
        for (int j = 0; j < k; ++j) {
          s01 = _mm_add_pd(
              s01, _mm_mul_pd(_mm_set1_pd(weights[j]), _mm_loadu_pd(src + j)));
        }
      }
      _mm_storeu_pd(dst + c, s01);
    }
#endif
    for (; c < c1; ++c) {
      double sum = 0.0;
      for (int i = 0; i < k; ++i) {
        const double* src = top + static_cast<size_t>(i) * pc + (c - c0);
        const double* weights = kw + i * k;
        for (int j = 0; j < k; ++j) sum += weights[j] * src[j];
      }
      dst[c] = sum;
    }
  }
}

void SobelSquaredMagnitude(const uint16_t* pixels,
                           int rows,
                           int cols,
                           int64_t* out) {
  CHECK(rows >= 1 && cols >= 1) << "SobelSquaredMagnitude: empty image";
  // The image with a replicated border of one pixel.
  const int pc = cols + 2;
  std::vector<int32_t> padded(static_cast<size_t>(rows + 2) * pc);
  for (int r = 0; r < rows + 2; ++r) {
    const uint16_t* src = pixels + std::clamp(r - 1, 0, rows - 1) * cols;
    int32_t* dst = padded.data() + static_cast<size_t>(r) * pc;
    dst[0] = src[0];
    for (int c = 0; c < cols; ++c) dst[c + 1] = src[c];
    dst[cols + 1] = src[cols - 1];
  }
  for (int r = 0; r < rows; ++r) {
    const int32_t* up = padded.data() + static_cast<size_t>(r) * pc + 1;
    const int32_t* mid = up + pc;
    const int32_t* down = mid + pc;
    int64_t* dst = out + static_cast<size_t>(r) * cols;
    for (int c = 0; c < cols; ++c) {
      const int64_t gu = (up[c + 1] - up[c - 1]) +
                         2 * (mid[c + 1] - mid[c - 1]) +
                         (down[c + 1] - down[c - 1]);
      const int64_t gv = (down[c - 1] - up[c - 1]) + 2 * (down[c] - up[c]) +
                         (down[c + 1] - up[c + 1]);
      dst[c] = gu * gu + gv * gv;
    }
  }
}

}  // namespace internal

namespace {

// Limb point at position angle theta on the coarse circle, in distorted
// image pixels.
Eigen::Vector2d LimbPointInImage(const CoarseLimb& coarse,
                                 const CameraModel& camera,
                                 double theta_rad) {
  const Eigen::Vector2d p =
      coarse.circle.center_px +
      coarse.circle.radius_px * TowardSunInImage(theta_rad);
  return coarse.in_undistorted_pixels ? camera.DistortPixel(p) : p;
}

bool CoarseIsValid(const CoarseLimb& coarse) {
  return coarse.circle.center_px.allFinite() &&
         std::isfinite(coarse.circle.radius_px) &&
         coarse.circle.radius_px > 0.0;
}

}  // namespace

WindowPlan PlaceLimbWindows(const CoarseLimb& coarse,
                            double alpha_sun_rad,
                            const CameraModel& camera,
                            const WindowsCycleOptions& options) {
  WindowPlan plan;
  if (!CoarseIsValid(coarse) || !std::isfinite(alpha_sun_rad)) {
    plan.status = LimbStatus::kBadInput;
    return plan;
  }
  const int w = options.window_size_px;
  const int half = w / 2;
  // Top-left corner of the window centred on the limb point at theta, if
  // the window lies inside the detector.
  auto corner_if_inside =
      [&](double theta) -> std::optional<std::pair<int, int>> {
    const Eigen::Vector2d p = LimbPointInImage(coarse, camera, theta);
    if (!p.allFinite() || std::abs(p.x()) > 1e7 || std::abs(p.y()) > 1e7) {
      return std::nullopt;
    }
    const int col0 = static_cast<int>(std::lround(p.x())) - half;
    const int row0 = static_cast<int>(std::lround(p.y())) - half;
    if (row0 >= 0 && col0 >= 0 && row0 + w <= camera.height_px &&
        col0 + w <= camera.width_px) {
      return std::pair<int, int>(row0, col0);
    }
    return std::nullopt;
  };
  auto fits = [&](double theta) { return corner_if_inside(theta).has_value(); };
  // Usable arc, sampled every 0.25 deg; keep the longest run that fits.
  const double half_arc = std::numbers::pi / 2.0 - options.junction_margin_rad;
  const double step = 0.25 * std::numbers::pi / 180.0;
  const int samples = std::max(2, static_cast<int>(2.0 * half_arc / step) + 1);
  int best_begin = -1, best_len = 0, run_begin = -1;
  for (int i = 0; i <= samples; ++i) {
    const bool ok = i < samples && fits(alpha_sun_rad - half_arc +
                                        2.0 * half_arc * i / (samples - 1));
    if (ok && run_begin < 0) run_begin = i;
    if (!ok && run_begin >= 0) {
      if (i - run_begin > best_len) {
        best_len = i - run_begin;
        best_begin = run_begin;
      }
      run_begin = -1;
    }
  }
  if (best_len == 0) {
    plan.status = LimbStatus::kNoWindows;
    return plan;
  }
  plan.arc_begin_rad =
      alpha_sun_rad - half_arc + 2.0 * half_arc * best_begin / (samples - 1);
  plan.arc_end_rad =
      alpha_sun_rad - half_arc +
      2.0 * half_arc * (best_begin + best_len - 1) / (samples - 1);
  const int n = std::min(options.n_windows, options.max_windows);
  std::set<std::pair<int, int>> used;
  for (int k = 0; k < n; ++k) {
    const double theta =
        plan.arc_begin_rad +
        (plan.arc_end_rad - plan.arc_begin_rad) * (k + 0.5) / n;
    const auto inside = corner_if_inside(theta);
    if (!inside) continue;  // the run's ends are exact samples only
    const std::pair<int, int> position = *inside;
    if (!used.insert(position).second) continue;
    Window window;
    window.row0 = position.first;
    window.col0 = position.second;
    window.size = w;
    plan.windows.push_back(std::move(window));
    plan.limb_angle_rad.push_back(theta);
  }
  plan.status = plan.windows.empty() ? LimbStatus::kNoWindows : LimbStatus::kOk;
  return plan;
}

WindowsCycleResult RunWindowsCycle(const std::vector<Window>& windows,
                                   const CoarseLimb& coarse,
                                   const CameraModel& camera,
                                   const WindowsCycleOptions& options) {
  WindowsCycleResult out;
  out.n_windows = static_cast<int>(windows.size());
  out.fit.in_undistorted_pixels = options.fit.fit_in_undistorted_pixels;
  if (!CoarseIsValid(coarse)) {
    out.status = LimbStatus::kBadInput;
    return out;
  }
  if (windows.empty()) {
    out.status = LimbStatus::kNoWindows;
    return out;
  }
  ZernikeOptions zernike_options = options.zernike;
  zernike_options.saturation_dn = options.saturation_dn;
  const ZernikeEdgeRefiner refiner(zernike_options);
  const int mask_half = zernike_options.mask_size / 2;
  const cv::Mat log_kernel = internal::LogKernel(options.log_sigma_px);
  const Eigen::Vector2d center_in_image =
      coarse.in_undistorted_pixels
          ? camera.DistortPixel(coarse.circle.center_px)
          : coarse.circle.center_px;
  const double min_normal_cos = std::cos(options.max_normal_error_rad);
  const double curvature_per_px =
      options.correct_edge_curvature ? 1.0 / coarse.circle.radius_px : 0.0;

  // Buffers reused from window to window.
  cv::Mat image;                // the window as CV_64FC1 (Zernike input)
  std::vector<double> log;      // LoG response, row-major
  std::vector<int64_t> grad2;   // squared Sobel magnitude, row-major
  std::vector<char> candidate;  // zero-crossing candidates, row-major
  std::vector<std::pair<int, int>> refined_centres;

  for (const Window& window : windows) {
    const int w = window.size;
    if (w < zernike_options.mask_size ||
        window.pixels.size() != static_cast<size_t>(w) * w) {
      ++out.n_windows_bad;
      continue;
    }
    image.create(w, w, CV_64FC1);
    double lo = window.pixels[0], hi = window.pixels[0];
    int saturated = 0;
    for (int r = 0; r < w; ++r) {
      double* row = image.ptr<double>(r);
      for (int c = 0; c < w; ++c) {
        const double value = window.at(r, c);
        row[c] = value;
        lo = std::min(lo, value);
        hi = std::max(hi, value);
        if (value >= options.saturation_dn) ++saturated;
      }
    }
    if (saturated == w * w) {
      ++out.n_windows_saturated;
      continue;
    }
    if (hi - lo < options.min_window_contrast_dn) {
      ++out.n_windows_no_edge;
      continue;
    }
    // A candidate lies in [mask_half, w - mask_half) and its zero-crossing
    // partner one pixel further at most: the LoG is needed only there.
    const int span_lo = std::max(0, mask_half - 1);
    const int span_hi = std::min(w, w - mask_half + 1);
    const size_t count = static_cast<size_t>(w) * w;
    log.assign(count, 0.0);
    grad2.resize(count);
    candidate.assign(count, 0);
    internal::CorrelateReplicated(image.ptr<double>(0),
                                  w,
                                  w,
                                  log_kernel,
                                  span_lo,
                                  span_hi,
                                  span_lo,
                                  span_hi,
                                  log.data());
    internal::SobelSquaredMagnitude(window.pixels.data(), w, w, grad2.data());
    // sqrt is monotonic and exact-rounded: the largest magnitude is the
    // root of the largest square (integers below 2^53, exact in double).
    const double grad_max = std::sqrt(
        static_cast<double>(*std::max_element(grad2.begin(), grad2.end())));
    const double grad_min = options.min_gradient_fraction * grad_max;

    // LoG zero crossings between 4-neighbours, inside the mask's reach.
    auto consider = [&](int r0, int c0, int r1, int c1) {
      const double a = log[r0 * w + c0];
      const double b = log[r1 * w + c1];
      if (!(a * b < 0.0)) return;
      const bool first = std::abs(a) <= std::abs(b);
      const int r = first ? r0 : r1, c = first ? c0 : c1;
      if (r < mask_half || c < mask_half || r >= w - mask_half ||
          c >= w - mask_half) {
        return;
      }
      const double grad = std::sqrt(static_cast<double>(grad2[r * w + c]));
      if (grad < grad_min || !(grad_max > 0.0)) return;
      candidate[r * w + c] = 1;
    };
    for (int r = span_lo; r < span_hi; ++r) {
      for (int c = span_lo; c < span_hi; ++c) {
        if (c + 1 < span_hi) consider(r, c, r, c + 1);
        if (r + 1 < span_hi) consider(r, c, r + 1, c);
      }
    }

    // Candidates in (row, column) order.
    refined_centres.clear();
    for (int r = mask_half; r < w - mask_half; ++r) {
      for (int c = mask_half; c < w - mask_half; ++c) {
        if (!candidate[r * w + c]) continue;
        ++out.n_candidates;
        const ZernikeEdge edge = refiner.Refine(image, c, r, curvature_per_px);
        if (edge.status != ZernikeEdgeStatus::kOk) {
          ++out.n_rejected_zernike;
          continue;
        }
        const Eigen::Vector2d point =
            edge.point_px + Eigen::Vector2d(window.col0, window.row0);
        const Eigen::Vector2d inward = center_in_image - point;
        if (!(inward.norm() > 0.0) ||
            edge.normal.dot(inward.normalized()) < min_normal_cos) {
          ++out.n_rejected_normal;
          continue;
        }
        const std::pair<int, int> centre(edge.center_v, edge.center_u);
        if (std::find(refined_centres.begin(), refined_centres.end(), centre) !=
            refined_centres.end()) {
          continue;  // same edge pixel as an earlier candidate
        }
        refined_centres.push_back(centre);
        out.refined_points_px.push_back(point);
      }
    }
  }
  out.n_refined = static_cast<int>(out.refined_points_px.size());
  const int usable = out.n_windows - out.n_windows_bad;
  if (usable == 0) {
    out.status = LimbStatus::kBadInput;
    return out;
  }
  if (out.n_windows_saturated == usable) {
    out.status = LimbStatus::kAllSaturated;
    return out;
  }
  out.fit = FitLimbCircle(out.refined_points_px, options.fit, &camera);
  out.status = out.fit.status;
  if (out.status != LimbStatus::kOk) return out;
  for (int idx : out.fit.inlier_indices) {
    out.limb_points_px.push_back(out.refined_points_px[idx]);
  }
  return out;
}

}  // namespace limbnav
