#include "limbnav/pipeline/overexposure_correction.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <sstream>

#include "limbnav/util/error.h"

namespace limbnav {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kPlanckJs = 6.62607015e-34;    // h, exact (SI 2019)
constexpr double kLightSpeedMps = 299792458.0;  // c, exact
constexpr double kAuKm = 149597870.7;           // IAU 2012 B2
constexpr double kDeg = kPi / 180.0;

// McEwen (1991) limb-darkening weight L(alpha), alpha in degrees.
double McEwenWeight(double alpha_deg) {
  return 1.0 - 0.019 * alpha_deg + 2.42e-4 * alpha_deg * alpha_deg -
         1.46e-6 * alpha_deg * alpha_deg * alpha_deg;
}

// Disk integrals of the Lommel-Seeliger bracket 2 mu0 / (mu0 + mu) and of
// the Lambert term mu0 over the unit disk at phase alpha (Hapke 2012,
// Sec. 9.4): pi [1 - sin(a/2) tan(a/2) ln cot(a/4)] and
// (2/3) [sin a + (pi - a) cos a].
double LommelSeeligerIntegral(double a) {
  if (a < 1e-8) return kPi;
  return kPi * (1.0 - std::sin(0.5 * a) * std::tan(0.5 * a) *
                          std::log(1.0 / std::tan(0.25 * a)));
}
double LambertIntegral(double a) {
  return (2.0 / 3.0) * (std::sin(a) + (kPi - a) * std::cos(a));
}

// f(alpha): the observed phase curve relative to full Moon (Krisciunas and
// Schaefer 1991, Eq. 9) over the model's own disk integral (normalised to
// pi at alpha = 0, where L = 1), held beyond 150 deg.
double PhaseFactor(double phase_rad) {
  const double a = std::min(std::abs(phase_rad), 150.0 * kDeg);
  const double a_deg = a / kDeg;
  const double observed =
      std::pow(10.0, -0.4 * (0.026 * a_deg + 4e-9 * std::pow(a_deg, 4)));
  const double l = McEwenWeight(a_deg);
  const double model =
      l * LommelSeeligerIntegral(a) + (1.0 - l) * LambertIntegral(a);
  return observed * kPi / model;
}

}  // namespace

void OverexposureCalibration::Check() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  LIMBNAV_REQUIRE(positive(psf_sigma_px),
                  "overexposure calibration: psf_sigma_px must be > 0");
  LIMBNAV_REQUIRE(halo_fraction >= 0.0 && halo_fraction < 0.5,
                  "overexposure calibration: halo_fraction must be in [0, "
                  "0.5), got "
                      << halo_fraction);
  LIMBNAV_REQUIRE(positive(halo_core_px),
                  "overexposure calibration: halo_core_px must be > 0");
  LIMBNAV_REQUIRE(halo_exponent > 1.0 && halo_exponent <= 5.0,
                  "overexposure calibration: halo_exponent must be in (1, 5]");
  LIMBNAV_REQUIRE(std::isfinite(halo_support_px) && halo_support_px >= 0.0,
                  "overexposure calibration: halo_support_px must be >= 0");
  LIMBNAV_REQUIRE(std::isfinite(halo_smoothing_px) &&
                      halo_smoothing_px >= 0.0 &&
                      halo_smoothing_px < halo_core_px,
                  "overexposure calibration: halo_smoothing_px must be in [0, "
                  "halo_core_px)");
  LIMBNAV_REQUIRE(ghost_fraction >= 0.0 && ghost_fraction < 0.1,
                  "overexposure calibration: ghost_fraction must be in [0, "
                  "0.1)");
  LIMBNAV_REQUIRE(positive(ghost_blur_sigma_px),
                  "overexposure calibration: ghost_blur_sigma_px must be > 0");
  LIMBNAV_REQUIRE(positive(ghost_magnification),
                  "overexposure calibration: ghost_magnification must be > 0");
  LIMBNAV_REQUIRE(stray_fraction >= 0.0 && stray_fraction < 0.1,
                  "overexposure calibration: stray_fraction must be in [0, "
                  "0.1)");
  LIMBNAV_REQUIRE(stray_gradient >= 0.0 && stray_gradient < 1.0,
                  "overexposure calibration: stray_gradient must be in [0, 1)");
  LIMBNAV_REQUIRE(
      halo_fraction + ghost_fraction + stray_fraction < 1.0,
      "overexposure calibration: halo + ghost + stray fractions must be < 1");
  LIMBNAV_REQUIRE(positive(gain_e_per_dn),
                  "overexposure calibration: gain_e_per_dn must be > 0");
  LIMBNAV_REQUIRE(std::isfinite(bias_dn) && bias_dn >= 0.0,
                  "overexposure calibration: bias_dn must be >= 0");
  LIMBNAV_REQUIRE(std::isfinite(dark_current_e_s) && dark_current_e_s >= 0.0,
                  "overexposure calibration: dark_current_e_s must be >= 0");
  LIMBNAV_REQUIRE(std::isfinite(read_noise_e) && read_noise_e >= 0.0,
                  "overexposure calibration: read_noise_e must be >= 0");
  LIMBNAV_REQUIRE(std::isfinite(prnu_rms) && prnu_rms >= 0.0 && prnu_rms < 1.0,
                  "overexposure calibration: prnu_rms must be in [0, 1)");
  LIMBNAV_REQUIRE(threshold_dn + 0.5 > bias_dn,
                  "overexposure calibration: threshold_dn ("
                      << threshold_dn << ") must be above bias_dn (" << bias_dn
                      << ")");
  LIMBNAV_REQUIRE(positive(solar_irradiance_1au_w_m2),
                  "overexposure calibration: solar_irradiance_1au_w_m2 must "
                  "be > 0");
  LIMBNAV_REQUIRE(positive(aperture_diameter_m),
                  "overexposure calibration: aperture_diameter_m must be > 0");
  LIMBNAV_REQUIRE(optical_transmission > 0.0 && optical_transmission <= 1.0,
                  "overexposure calibration: optical_transmission must be in "
                  "(0, 1]");
  LIMBNAV_REQUIRE(quantum_efficiency > 0.0 && quantum_efficiency <= 1.0,
                  "overexposure calibration: quantum_efficiency must be in "
                  "(0, 1]");
  LIMBNAV_REQUIRE(positive(effective_wavelength_m),
                  "overexposure calibration: effective_wavelength_m must be "
                  "> 0");
  LIMBNAV_REQUIRE(normal_albedo > 0.0 && normal_albedo <= 1.0,
                  "overexposure calibration: normal_albedo must be in (0, 1]");
  LIMBNAV_REQUIRE(cell_px >= 0.25 && cell_px <= 8.0,
                  "overexposure calibration: cell_px must be in [0.25, 8]");
  LIMBNAV_REQUIRE(n_angles >= 2 && n_angles <= 180,
                  "overexposure calibration: n_angles must be in [2, 180]");
  LIMBNAV_REQUIRE(max_iterations >= 1 && max_iterations <= 100,
                  "overexposure calibration: max_iterations must be in [1, "
                  "100]");
  LIMBNAV_REQUIRE(positive(tolerance_px),
                  "overexposure calibration: tolerance_px must be > 0");
  LIMBNAV_REQUIRE(std::isfinite(ghost_cut_relative) &&
                      ghost_cut_relative >= 0.0 && ghost_cut_relative <= 1e-3,
                  "overexposure calibration: ghost_cut_relative must be in "
                  "[0, 1e-3], got "
                      << ghost_cut_relative);
}

double LunarLambertRadianceFactor(double mu0,
                                  double mu,
                                  double phase_rad,
                                  double normal_albedo,
                                  bool phase_function) {
  if (!(mu0 > 0.0) || !(mu > 0.0)) return 0.0;
  const double l = McEwenWeight(std::abs(phase_rad) / kDeg);
  const double f = phase_function ? PhaseFactor(phase_rad) : 1.0;
  return normal_albedo * f * (2.0 * l * mu0 / (mu0 + mu) + (1.0 - l) * mu0);
}

namespace {

constexpr int kBlock = 4;           // cells per block side
constexpr double kFarBlocks = 2.5;  // far-field distance in block sizes

}  // namespace

LimbSpreadModel::LimbSpreadModel(const OverexposureCalibration& calibration,
                                 const CameraModel& camera,
                                 const OverexposureScene& scene,
                                 const PixelCircle& circle,
                                 bool reference_disk_integration)
    : cal_(calibration), circle_(circle) {
  LIMBNAV_REQUIRE(circle.radius_px > 0.0 && circle.center_px.allFinite(),
                  "LimbSpreadModel: the limb circle must be finite with a "
                  "positive radius");
  LIMBNAV_REQUIRE(scene.exposure_s > 0.0 && scene.sun_distance_km > 0.0 &&
                      std::isfinite(scene.phase_rad) &&
                      std::isfinite(scene.alpha_sun_rad),
                  "LimbSpreadModel: bad scene (exposure, Sun distance, "
                  "phase, alpha)");
  principal_px_ = Eigen::Vector2d(camera.cx_px, camera.cy_px);
  width_px_ = camera.width_px;
  height_px_ = camera.height_px;
  half_diagonal_px_ = 0.5 * std::hypot(width_px_, height_px_);
  albedo_f_ = cal_.normal_albedo *
              (cal_.phase_function ? PhaseFactor(scene.phase_rad) : 1.0);
  weight_l_ = McEwenWeight(std::abs(scene.phase_rad) / kDeg);
  sin_g_ = std::sin(scene.phase_rad);
  cos_g_ = std::cos(scene.phase_rad);
  toward_sun_ = Eigen::Vector2d(std::sin(scene.alpha_sun_rad),
                                -std::cos(scene.alpha_sun_rad));
  sigma_eff_px_ = std::sqrt(cal_.psf_sigma_px * cal_.psf_sigma_px + 1.0 / 12.0);

  // Electrons per pixel for I/F = 1: L = E_sun / pi, times the pixel solid
  // angle, aperture, throughput, QE and exposure, over the photon energy.
  const double irradiance = cal_.solar_irradiance_1au_w_m2 *
                            (kAuKm / scene.sun_distance_km) *
                            (kAuKm / scene.sun_distance_km);
  const double aperture_m2 =
      0.25 * kPi * cal_.aperture_diameter_m * cal_.aperture_diameter_m;
  const double photon_j =
      kPlanckJs * kLightSpeedMps / cal_.effective_wavelength_m;
  e_per_if_ = irradiance / kPi / (camera.fx_px * camera.fy_px) * aperture_m2 *
              cal_.optical_transmission * cal_.quantum_efficiency *
              scene.exposure_s / photon_j;
  const double level_e =
      (cal_.threshold_dn + 0.5 - cal_.bias_dn) * cal_.gain_e_per_dn;
  threshold_e_ = level_e - cal_.dark_current_e_s * scene.exposure_s;
  // Shot noise of the charge, read noise, PRNU of the signal, quantisation.
  threshold_noise_e_ = std::sqrt(
      std::max(level_e, 0.0) + cal_.read_noise_e * cal_.read_noise_e +
      (cal_.prnu_rms * threshold_e_) * (cal_.prnu_rms * threshold_e_) +
      cal_.gain_e_per_dn * cal_.gain_e_per_dn / 12.0);

  // Halo kernel constants.
  const double beta = cal_.halo_exponent;
  inv_r0_2_ = 1.0 / (cal_.halo_core_px * cal_.halo_core_px);
  halo_norm_ = (beta - 1.0) * inv_r0_2_ / kPi;
  if (cal_.halo_support_px > 0.0) {
    const double q_max =
        1.0 + cal_.halo_support_px * cal_.halo_support_px * inv_r0_2_;
    halo_norm_ /= 1.0 - std::pow(q_max, 1.0 - beta);
  }
  halo_c_ =
      2.0 * beta * cal_.halo_smoothing_px * cal_.halo_smoothing_px * inv_r0_2_;

  // Lit cells of the disk, block by block.
  const double h = cal_.cell_px;
  const double radius = circle_.radius_px;
  const int n_blocks =
      static_cast<int>(std::ceil((radius / h + 1.0) / kBlock));  // per half
  const double block_px = kBlock * h;
  far_distance2_px2_ = (kFarBlocks * block_px) * (kFarBlocks * block_px);
  // Cells whose centre is beyond R + h/2 have no coverage.
  const double outer2 = (radius + 0.5 * h) * (radius + 0.5 * h);
  const double inv_radius = 1.0 / radius;
  // Room for every cell of the square of blocks, not initialised (no
  // capacity test per cell, no clearing).
  const std::size_t capacity = static_cast<std::size_t>(2 * n_blocks * kBlock) *
                               static_cast<std::size_t>(2 * n_blocks * kBlock);
  cell_u_.reset(new double[capacity]);
  cell_v_.reset(new double[capacity]);
  cell_e_.reset(new double[capacity]);
  double* const su = cell_u_.get();
  double* const sv = cell_v_.get();
  double* const se = cell_e_.get();
  int n_cells = 0;
  double sum_u = 0.0, sum_v = 0.0;
  double be = 0.0, bu = 0.0, bv = 0.0, buu = 0.0;  // the current block
  int interior_stored = 0;  // cells of the current block from interior_pair
  auto store_cell = [&](double u, double v, double e) {
    su[n_cells] = u;
    sv[n_cells] = v;
    se[n_cells] = e;
    ++n_cells;
    be += e;
    bu += e * u;
    bv += e * v;
    buu += e * (u * u + v * v);
  };
  // Any cell (centre at (dx, dy) from the circle's centre).
  auto general_cell = [&](double dx, double dy, double r2) {
    if (r2 >= outer2) return;  // no coverage
    const double r = std::sqrt(r2);
    const double coverage = std::min(1.0, (radius - r) / h + 0.5);
    // Middle of the covered radial part of an edge cell.
    const double scale =
        coverage < 1.0 && r > 0.0 ? 0.5 * (r - 0.5 * h + radius) / r : 1.0;
    const double b =
        BrightnessAt(dx * scale * inv_radius, dy * scale * inv_radius);
    if (b <= 0.0) return;
    store_cell(circle_.center_px.x() + dx * scale,
               circle_.center_px.y() + dy * scale, b * coverage * h * h);
  };
  // A block wholly beyond R + h/2 has no cell with coverage. Cells whose
  // centre lies within R - h/2 (less a margin far above the rounding of r)
  // have coverage 1 and scale 1 in general_cell: the same terms without its
  // square root and min.
#if defined(__SSE2__)
  static_assert(kBlock % 2 == 0, "cells are taken in pairs along a row");
  const double inner = radius - 0.5 * h - 1e-6 * h;
  const double inner2 = inner > 0.0 ? inner * inner : -1.0;
  const bool pairs = !reference_disk_integration;
  const double k_if = e_per_if_ * albedo_f_;
  const __m128d v_inv_radius = _mm_set1_pd(inv_radius);
  const __m128d v_one = _mm_set1_pd(1.0);
  const __m128d v_tsx = _mm_set1_pd(toward_sun_.x());
  const __m128d v_sin_g = _mm_set1_pd(sin_g_), v_cos_g = _mm_set1_pd(cos_g_);
  const __m128d v_k = _mm_set1_pd(k_if);
  const __m128d v_two_l = _mm_set1_pd(2.0 * weight_l_);
  const __m128d v_one_minus_l = _mm_set1_pd(1.0 - weight_l_);
  const __m128d v_zero = _mm_setzero_pd();
  const __m128d v_h = _mm_set1_pd(h);
  const __m128d v_cu = _mm_set1_pd(circle_.center_px.x());
  // The block's sums over the cells stored in pairs, by lane.
  __m128d ve = v_zero, vu = v_zero, vv = v_zero, vuu = v_zero;
  // Two interior cells of a row at a time: BrightnessAt's terms in SSE2
  // lanes (the same operations in the same order, so the same values);
  // y = dy / R, y2 = y y, y_sun = y toward_sun.y, v the row's image v.
  auto interior_pair = [&](double dx0, double dx1, __m128d y2, __m128d y_sun,
                           double v) {
    const __m128d dx = _mm_set_pd(dx1, dx0);
    const __m128d x = _mm_mul_pd(dx, v_inv_radius);
    const __m128d rho2 = _mm_add_pd(_mm_mul_pd(x, x), y2);
    const __m128d mu = _mm_sqrt_pd(_mm_sub_pd(v_one, rho2));
    const __m128d mu0 =
        _mm_add_pd(_mm_mul_pd(v_sin_g, _mm_add_pd(_mm_mul_pd(x, v_tsx), y_sun)),
                   _mm_mul_pd(v_cos_g, mu));
    const __m128d bracket = _mm_add_pd(
        _mm_div_pd(_mm_mul_pd(v_two_l, mu0), _mm_add_pd(mu0, mu)),
        _mm_mul_pd(v_one_minus_l, mu0));
    const __m128d b = _mm_mul_pd(v_k, bracket);
    // BrightnessAt's zero for rho >= 1 or mu0 <= 0, then b <= 0 skipped.
    const int lit = _mm_movemask_pd(
        _mm_and_pd(_mm_cmplt_pd(rho2, v_one),
                   _mm_and_pd(_mm_cmpgt_pd(mu0, v_zero),
                              _mm_cmpgt_pd(b, v_zero))));
    if (lit == 3) {
      const __m128d e = _mm_mul_pd(_mm_mul_pd(b, v_h), v_h);
      const __m128d u = _mm_add_pd(v_cu, dx);
      const __m128d vr = _mm_set1_pd(v);
      _mm_storeu_pd(su + n_cells, u);
      _mm_storeu_pd(sv + n_cells, vr);
      _mm_storeu_pd(se + n_cells, e);
      n_cells += 2;
      ve = _mm_add_pd(ve, e);
      vu = _mm_add_pd(vu, _mm_mul_pd(e, u));
      vv = _mm_add_pd(vv, _mm_mul_pd(e, vr));
      vuu = _mm_add_pd(
          vuu, _mm_mul_pd(e, _mm_add_pd(_mm_mul_pd(u, u), _mm_mul_pd(vr, vr))));
      interior_stored += 2;
      return;
    }
    double b_l[2];
    _mm_storeu_pd(b_l, b);
    if (lit & 1) store_cell(circle_.center_px.x() + dx0, v, b_l[0] * h * h);
    if (lit & 2) store_cell(circle_.center_px.x() + dx1, v, b_l[1] * h * h);
  };
  // Adds the pair sums to the block's.
  auto flush_pairs = [&]() {
    double l[2];
    _mm_storeu_pd(l, ve);
    be += l[0] + l[1];
    _mm_storeu_pd(l, vu);
    bu += l[0] + l[1];
    _mm_storeu_pd(l, vv);
    bv += l[0] + l[1];
    _mm_storeu_pd(l, vuu);
    buu += l[0] + l[1];
    ve = vu = vv = vuu = v_zero;
  };
#endif
  // One block of cells (bi, bj) and its aggregates.
  auto integrate_block = [&](int bi, int bj) {
    const int begin = n_cells;
    be = bu = bv = buu = 0.0;
    interior_stored = 0;
    // Nearest point of the block's square of cell centres.
    const double x_near = std::clamp(
        0.0, (bi * kBlock + 0.5) * h, ((bi + 1) * kBlock - 0.5) * h);
    const double y_near = std::clamp(
        0.0, (bj * kBlock + 0.5) * h, ((bj + 1) * kBlock - 0.5) * h);
    if (!reference_disk_integration &&
        x_near * x_near + y_near * y_near >= outer2) {
      return;
    }
    for (int j = bj * kBlock; j < (bj + 1) * kBlock; ++j) {
      const double dy = (j + 0.5) * h;
#if defined(__SSE2__)
      if (pairs) {
        const double dy2 = dy * dy;
        const double y = dy * inv_radius;
        const __m128d y2 = _mm_set1_pd(y * y);
        const __m128d y_sun = _mm_set1_pd(y * toward_sun_.y());
        const double v = circle_.center_px.y() + dy;
        for (int i = bi * kBlock; i < (bi + 1) * kBlock; i += 2) {
          const double dx0 = (i + 0.5) * h, dx1 = (i + 1.5) * h;
          const double r2_0 = dx0 * dx0 + dy2;
          const double r2_1 = dx1 * dx1 + dy2;
          if (r2_0 < inner2 && r2_1 < inner2) {
            interior_pair(dx0, dx1, y2, y_sun, v);
          } else {
            general_cell(dx0, dy, r2_0);
            general_cell(dx1, dy, r2_1);
          }
        }
        continue;
      }
#endif
      for (int i = bi * kBlock; i < (bi + 1) * kBlock; ++i) {
        const double dx = (i + 0.5) * h;
        general_cell(dx, dy, dx * dx + dy * dy);
      }
    }
#if defined(__SSE2__)
    flush_pairs();
#endif
    const int end = n_cells;
    if (end == begin) return;
    const double cu = bu / be, cv = bv / be;
    block_u_.push_back(cu);
    block_v_.push_back(cv);
    block_e_.push_back(be);
    // Per-axis variance of the block's energy, plus that of one cell.
    block_s2_.push_back(std::max(0.0, 0.5 * (buu / be - cu * cu - cv * cv)) +
                        h * h / 12.0);
    block_c_.push_back(halo_c_ + 2.0 * cal_.halo_exponent *
                                     block_s2_.back() * inv_r0_2_);
    block_begin_.push_back(begin);
    block_end_.push_back(end);
    // Every cell interior and lit: a regular grid, row by row.
    block_regular_.push_back(interior_stored == kBlock * kBlock);
    // Every cell of the block lies in its square of cells, or at most
    // h/2 inside the circle from it (the edge cells' radial shift): the
    // farthest corner of the square from the centroid, plus h, bounds
    // the distance of its cells from the centroid.
    double corner2 = 0.0;
    for (int corner = 0; corner < 4; ++corner) {
      const double x = circle_.center_px.x() +
                       (corner & 1 ? bi + 1 : bi) * kBlock * h - cu;
      const double y = circle_.center_px.y() +
                       (corner & 2 ? bj + 1 : bj) * kBlock * h - cv;
      corner2 = std::max(corner2, x * x + y * y);
    }
    block_radius_.push_back(std::sqrt(corner2) + h);
    total_e_ += be;
    sum_u += bu;
    sum_v += bv;
  };
  for (int bj = -n_blocks; bj < n_blocks; ++bj) {
    for (int bi = -n_blocks; bi < n_blocks; ++bi) integrate_block(bi, bj);
  }
  n_cells_ = n_cells;
  FillHaloCoefficients();
  // Ghost cut-off: a cell at distance d (ghost plane) from the evaluation
  // point adds at most its energy times exp(-d^2 / (2 s_g^2)) (scaled by
  // f_g / (2 pi s_g^2)), and at most 2 d / (2 s_g^2) times that to dS/dr.
  // Blocks whose every cell lies beyond ghost_cut_px_ are skipped; all the
  // skipped cells together then add less than
  //   f_g / (2 pi s_g^2) E_tot exp(-cut^2 / (2 s_g^2)) = eps T
  // to S (T the threshold level, eps = ghost_cut_relative), i.e. a change
  // of ln S at the crossing under eps (1e-9: below 1e-7 px of crossing
  // radius at the halo's slopes), and less than 2 cut / (2 s_g^2) times
  // that to dS/dr.
  {
    const double sg = cal_.ghost_blur_sigma_px;
    const double inv_2s2 = 0.5 / (sg * sg);
    const double worst = cal_.ghost_fraction * inv_2s2 / kPi * total_e_;
    const double allowed = cal_.ghost_cut_relative * threshold_e_;
    ghost_cut_px_ = std::numeric_limits<double>::infinity();
    if (allowed > 0.0 && worst > 0.0) {
      ghost_cut_px_ =
          worst > allowed ? std::sqrt(std::log(worst / allowed) / inv_2s2)
                          : 0.0;
    }
  }
  stray_base_e_ = cal_.stray_fraction * total_e_ /
                  (static_cast<double>(width_px_) * height_px_);
  if (total_e_ > 0.0) {
    const Eigen::Vector2d toward =
        Eigen::Vector2d(sum_u / total_e_, sum_v / total_e_) - principal_px_;
    if (toward.norm() > 1e-9) stray_dir_ = toward.normalized();
  }
}

void LimbSpreadModel::FillHaloCoefficients() {
  const double beta = cal_.halo_exponent;
  const std::size_t n = block_e_.size();
  halo_coef_.reserve(5 * n);
  for (std::size_t b = 0; b < n; ++b) {
    halo_coef_.push_back(block_e_[b] * block_c_[b] * beta);
  }
  for (std::size_t b = 0; b < n; ++b) {
    halo_coef_.push_back(block_e_[b] * block_c_[b] * (beta + 1.0));
  }
  for (std::size_t b = 0; b < n; ++b) halo_coef_.push_back(-beta * block_e_[b]);
  for (std::size_t b = 0; b < n; ++b) {
    halo_coef_.push_back(-(beta + 1.0) * halo_coef_[b]);
  }
  for (std::size_t b = 0; b < n; ++b) {
    halo_coef_.push_back((beta + 2.0) * halo_coef_[n + b]);
  }
}

double LimbSpreadModel::BrightnessAt(double x, double y) const {
  const double rho2 = x * x + y * y;
  if (rho2 >= 1.0) return 0.0;
  const double mu = std::sqrt(1.0 - rho2);
  const double mu0 =
      sin_g_ * (x * toward_sun_.x() + y * toward_sun_.y()) + cos_g_ * mu;
  if (!(mu0 > 0.0)) return 0.0;
  return e_per_if_ * albedo_f_ *
         (2.0 * weight_l_ * mu0 / (mu0 + mu) + (1.0 - weight_l_) * mu0);
}

double LimbSpreadModel::Direct(double r, const Eigen::Vector2d& unit) const {
  const double radius = circle_.radius_px;
  const double s = sigma_eff_px_;
  const double lo = std::max(0.0, r - 6.0 * s);
  const double hi = std::min(radius, r + 6.0 * s);
  if (!(hi > lo)) return 0.0;
  constexpr int kSamples = 48;
  const double step = (hi - lo) / kSamples;
  const double norm = 1.0 / (std::sqrt(2.0 * kPi) * s);
  double sum = 0.0;
  for (int k = 0; k < kSamples; ++k) {
    const double rp = lo + (k + 0.5) * step;
    const double w = norm * std::exp(-0.5 * (r - rp) * (r - rp) / (s * s));
    sum += w * BrightnessAt(unit.x() * rp / radius, unit.y() * rp / radius);
  }
  return sum * step;
}

void LimbSpreadModel::Evaluate(double r,
                               const Eigen::Vector2d& unit,
                               double* signal,
                               double* derivative) const {
  const Eigen::Vector2d p_px = circle_.center_px + r * unit;
  const double pu = p_px.x(), pv = p_px.y();
  const double direct_fraction =
      1.0 - cal_.halo_fraction - cal_.ghost_fraction - cal_.stray_fraction;
  double s = direct_fraction * Direct(r, unit);
  double ds = 0.0;
  if (derivative != nullptr && r > circle_.radius_px - 7.0 * sigma_eff_px_) {
    constexpr double kStep = 0.05;
    ds = direct_fraction * (Direct(r + kStep, unit) - Direct(r - kStep, unit)) /
         (2.0 * kStep);
  }
  if (cal_.halo_fraction > 0.0) {
    // Kernel f(q) = q^-beta (1 + c (beta q - beta - 1) / q^2) and df/dq,
    // q = 1 + |p - x|^2 / r0^2; dq/dr = 2 (p - x).u / r0^2.
    const double beta = cal_.halo_exponent;
    const double b1 = beta + 1.0;
    const bool fast = beta == 1.5;
    double sum = 0.0, dsum = 0.0;
    auto add = [&](double du, double dv, double e, double c) {
      const double q = 1.0 + (du * du + dv * dv) * inv_r0_2_;
      const double iq = 1.0 / q;
      const double qb = fast ? iq / std::sqrt(q) : std::pow(q, -beta);
      const double a = 1.0 + c * (beta * iq - b1 * iq * iq);
      sum += e * qb * a;
      if (derivative != nullptr) {
        const double da = c * (-beta * iq * iq + 2.0 * b1 * iq * iq * iq);
        const double df = -beta * qb * iq * a + qb * da;
        dsum += e * df * 2.0 * (du * unit.x() + dv * unit.y()) * inv_r0_2_;
      }
    };
#if defined(__SSE2__)
    if (fast) {
      HaloSumSse2(pu, pv, unit, &sum, &dsum);
    } else  // NOLINT(readability/braces)
#endif
    {
      const std::size_t n_blocks = block_e_.size();
      for (std::size_t b = 0; b < n_blocks; ++b) {
        const double bu = pu - block_u_[b], bv = pv - block_v_[b];
        if (bu * bu + bv * bv > far_distance2_px2_) {
          add(bu, bv, block_e_[b], block_c_[b]);
          continue;
        }
        for (int i = block_begin_[b]; i < block_end_[b]; ++i) {
          add(pu - cell_u_[i], pv - cell_v_[i], cell_e_[i], halo_c_);
        }
      }
    }
    s += cal_.halo_fraction * halo_norm_ * sum;
    ds += cal_.halo_fraction * halo_norm_ * dsum;
  }
  if (cal_.ghost_fraction > 0.0) {
    // Scene point x appears at pp - m (x - pp); skip when far from the
    // ghost of the disk.
    const double m = cal_.ghost_magnification;
    const Eigen::Vector2d ghost_center =
        principal_px_ - m * (circle_.center_px - principal_px_);
    const double sg = cal_.ghost_blur_sigma_px;
    if ((p_px - ghost_center).norm() <
        m * circle_.radius_px + 6.0 * sg + cal_.cell_px) {
      const double inv_2s2 = 0.5 / (sg * sg);
      const double gu = principal_px_.x() * (1.0 + m) - pu;
      const double gv = principal_px_.y() * (1.0 + m) - pv;
      double sum = 0.0, dsum = 0.0;
      const std::size_t n_blocks = block_e_.size();
      for (std::size_t b = 0; b < n_blocks; ++b) {
        // Nearest possible cell of the block, in the ghost plane (the
        // cells are magnified by m about the principal point).
        const double du = gu - m * block_u_[b], dv = gv - m * block_v_[b];
        const double reach = ghost_cut_px_ + m * block_radius_[b];
        if (du * du + dv * dv > reach * reach) continue;  // see constructor
        if (block_regular_[b]) {
          // Cells on a grid: the Gaussian factors into one exp per column
          // and one per row (the same terms to rounding).
          const int i0 = block_begin_[b];
          double cu[kBlock], cv[kBlock], eu[kBlock], ev[kBlock];
          for (int k = 0; k < kBlock; ++k) {
            cu[k] = gu - m * cell_u_[i0 + k];
            cv[k] = gv - m * cell_v_[i0 + k * kBlock];
            eu[k] = std::exp(-(cu[k] * cu[k]) * inv_2s2);
            ev[k] = std::exp(-(cv[k] * cv[k]) * inv_2s2);
          }
          for (int row = 0; row < kBlock; ++row) {
            for (int col = 0; col < kBlock; ++col) {
              const double w =
                  cell_e_[i0 + row * kBlock + col] * (eu[col] * ev[row]);
              sum += w;
              dsum += w * 2.0 * inv_2s2 *
                      (cu[col] * unit.x() + cv[row] * unit.y());
            }
          }
          continue;
        }
        for (int i = block_begin_[b]; i < block_end_[b]; ++i) {
          const double cu = gu - m * cell_u_[i], cv = gv - m * cell_v_[i];
          const double w =
              cell_e_[i] * std::exp(-(cu * cu + cv * cv) * inv_2s2);
          sum += w;
          dsum += w * 2.0 * inv_2s2 * (cu * unit.x() + cv * unit.y());
        }
      }
      s += cal_.ghost_fraction * sum * inv_2s2 / kPi;
      ds += cal_.ghost_fraction * dsum * inv_2s2 / kPi;
    }
  }
  s += stray_base_e_ *
       (1.0 + cal_.stray_gradient * stray_dir_.dot(p_px - principal_px_) /
                  half_diagonal_px_);
  ds += stray_base_e_ * cal_.stray_gradient * stray_dir_.dot(unit) /
        half_diagonal_px_;
  *signal = s;
  if (derivative != nullptr) *derivative = ds;
}

#if defined(__SSE2__)
// The halo sum of Evaluate for beta = 1.5, two sources at a time in SSE2
// lanes: the same terms (kernel q^-1.5 (1 + c (1.5 / q - 2.5 / q^2)) and
// its r derivative), far blocks as one source, the cells of the near ones.
// The terms are regrouped with the energy folded into per-source
// coefficients (FillHaloCoefficients), which changes only their rounding:
// with i = 1/q, b = beta,
//   e q^-b a      = q^-b (e + i (e c b - e c (b+1) i)),
//   e df/dq       = q^-b i (-b e + i (-(b+1) e c b + (b+2) e c (b+1) i)),
// and the factor 2/r0^2 of dq/dr applied once to the sum. Cells of the
// near blocks have c = halo_c_ (0 without smoothing: then just e q^-b and
// -b e q^-b i). The additions run in another order (two lanes, far blocks
// first).
void LimbSpreadModel::HaloSumSse2(double pu,
                                  double pv,
                                  const Eigen::Vector2d& unit,
                                  double* sum,
                                  double* dsum) const {
  const __m128d one = _mm_set1_pd(1.0);
  const __m128d inv_r02 = _mm_set1_pd(inv_r0_2_);
  const __m128d vpu = _mm_set1_pd(pu), vpv = _mm_set1_pd(pv);
  const __m128d ux = _mm_set1_pd(unit.x()), uy = _mm_set1_pd(unit.y());
  __m128d acc = _mm_setzero_pd(), dacc = _mm_setzero_pd();
  // q^-b and 1/q of sources at offsets (du, dv), and the offset along u.
  auto kernel = [&](__m128d du, __m128d dv, __m128d* qb, __m128d* iq,
                    __m128d* along) {
    const __m128d q = _mm_add_pd(
        one,
        _mm_mul_pd(_mm_add_pd(_mm_mul_pd(du, du), _mm_mul_pd(dv, dv)),
                   inv_r02));
    *iq = _mm_div_pd(one, q);
    *qb = _mm_div_pd(*iq, _mm_sqrt_pd(q));
    *along = _mm_add_pd(_mm_mul_pd(du, ux), _mm_mul_pd(dv, uy));
  };
  // Sources with coefficients (e, A = e c b, B = e c (b+1), P0 = -b e,
  // P1 = -(b+1) A, P2 = (b+2) B) in the lanes selected by mask.
  auto add_smoothed = [&](__m128d du, __m128d dv, __m128d e, __m128d ca,
                          __m128d cb, __m128d p0, __m128d p1, __m128d p2,
                          __m128d mask) {
    __m128d qb, iq, along;
    kernel(du, dv, &qb, &iq, &along);
    const __m128d value = _mm_mul_pd(
        qb, _mm_add_pd(e, _mm_mul_pd(iq, _mm_sub_pd(ca, _mm_mul_pd(cb, iq)))));
    acc = _mm_add_pd(acc, _mm_and_pd(mask, value));
    const __m128d slope = _mm_mul_pd(
        _mm_mul_pd(qb, iq),
        _mm_add_pd(p0, _mm_mul_pd(iq, _mm_add_pd(p1, _mm_mul_pd(p2, iq)))));
    dacc = _mm_add_pd(dacc, _mm_and_pd(mask, _mm_mul_pd(slope, along)));
  };
  const double beta = 1.5;
  const std::size_t nb = block_e_.size();
  const double* const ca = halo_coef_.data();
  const double* const cb = ca + nb;
  const double* const p0 = cb + nb;
  const double* const p1 = p0 + nb;
  const double* const p2 = p1 + nb;
  auto add_blocks = [&](int b, __m128d du, __m128d dv, __m128d mask) {
    add_smoothed(du, dv, _mm_loadu_pd(&block_e_[b]), _mm_loadu_pd(ca + b),
                 _mm_loadu_pd(cb + b), _mm_loadu_pd(p0 + b),
                 _mm_loadu_pd(p1 + b), _mm_loadu_pd(p2 + b), mask);
  };
  auto add_block = [&](int b, double du, double dv, __m128d mask) {
    add_smoothed(_mm_set1_pd(du), _mm_set1_pd(dv), _mm_set1_pd(block_e_[b]),
                 _mm_set1_pd(ca[b]), _mm_set1_pd(cb[b]), _mm_set1_pd(p0[b]),
                 _mm_set1_pd(p1[b]), _mm_set1_pd(p2[b]), mask);
  };
  const __m128d cell_ca = _mm_set1_pd(halo_c_ * beta);
  const __m128d cell_cb = _mm_set1_pd(halo_c_ * (beta + 1.0));
  const __m128d minus_beta = _mm_set1_pd(-beta);
  const __m128d cell_p1 = _mm_set1_pd(-(beta + 1.0) * halo_c_ * beta);
  const __m128d cell_p2 = _mm_set1_pd((beta + 2.0) * halo_c_ * (beta + 1.0));
  const bool plain_cells = halo_c_ == 0.0;
  auto add_cells = [&](__m128d du, __m128d dv, __m128d e, __m128d mask) {
    if (plain_cells) {
      __m128d qb, iq, along;
      kernel(du, dv, &qb, &iq, &along);
      const __m128d value = _mm_mul_pd(e, qb);
      acc = _mm_add_pd(acc, _mm_and_pd(mask, value));
      dacc = _mm_add_pd(
          dacc,
          _mm_and_pd(mask, _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(minus_beta, value),
                                                 iq),
                                      along)));
      return;
    }
    add_smoothed(du, dv, e, _mm_mul_pd(e, cell_ca), _mm_mul_pd(e, cell_cb),
                 _mm_mul_pd(minus_beta, e), _mm_mul_pd(e, cell_p1),
                 _mm_mul_pd(e, cell_p2), mask);
  };
  const __m128d all = _mm_castsi128_pd(_mm_set1_epi32(-1));
  const __m128d lane0 = _mm_castsi128_pd(_mm_set_epi32(0, 0, -1, -1));
  const __m128d far2 = _mm_set1_pd(far_distance2_px2_);
  thread_local std::vector<int> near;
  near.clear();
  const int n_blocks = static_cast<int>(block_e_.size());
  int b = 0;
  for (; b + 1 < n_blocks; b += 2) {
    const __m128d du = _mm_sub_pd(vpu, _mm_loadu_pd(&block_u_[b]));
    const __m128d dv = _mm_sub_pd(vpv, _mm_loadu_pd(&block_v_[b]));
    const __m128d d2 = _mm_add_pd(_mm_mul_pd(du, du), _mm_mul_pd(dv, dv));
    const __m128d far = _mm_cmpgt_pd(d2, far2);
    const int bits = _mm_movemask_pd(far);
    if (bits != 0) add_blocks(b, du, dv, far);
    if (!(bits & 1)) near.push_back(b);
    if (!(bits & 2)) near.push_back(b + 1);
  }
  for (; b < n_blocks; ++b) {
    const double du = pu - block_u_[b], dv = pv - block_v_[b];
    if (du * du + dv * dv > far_distance2_px2_) {
      add_block(b, du, dv, lane0);
    } else {
      near.push_back(b);
    }
  }
  for (int nb : near) {
    int i = block_begin_[nb];
    const int end = block_end_[nb];
    for (; i + 1 < end; i += 2) {
      add_cells(_mm_sub_pd(vpu, _mm_loadu_pd(&cell_u_[i])),
                _mm_sub_pd(vpv, _mm_loadu_pd(&cell_v_[i])),
                _mm_loadu_pd(&cell_e_[i]), all);
    }
    if (i < end) {
      add_cells(_mm_set1_pd(pu - cell_u_[i]), _mm_set1_pd(pv - cell_v_[i]),
                _mm_set1_pd(cell_e_[i]), lane0);
    }
  }
  double lanes[2], dlanes[2];
  _mm_storeu_pd(lanes, acc);
  _mm_storeu_pd(dlanes, dacc);
  *sum = lanes[0] + lanes[1];
  *dsum = (dlanes[0] + dlanes[1]) * (2.0 * inv_r0_2_);
}
#endif

double LimbSpreadModel::ExpectedElectrons(const Eigen::Vector2d& p_px) const {
  const Eigen::Vector2d d = p_px - circle_.center_px;
  const double r = d.norm();
  const Eigen::Vector2d unit =
      r > 0.0 ? Eigen::Vector2d(d / r) : Eigen::Vector2d(1.0, 0.0);
  double s = 0.0;
  Evaluate(r, unit, &s, nullptr);
  return s;
}

std::optional<double> LimbSpreadModel::CrossingRadius(double theta_rad,
                                                      double guess_px) const {
  return CrossingRadius(theta_rad, guess_px, nullptr);
}

std::optional<double> LimbSpreadModel::CrossingRadius(
    double theta_rad, double guess_px, double* dlog_signal_dr) const {
  const Eigen::Vector2d unit(std::sin(theta_rad), -std::cos(theta_rad));
  const double radius = circle_.radius_px;
  const double log_t = std::log(threshold_e_);
  // g(r) = ln S - ln T (decreasing outwards) and g'(r).
  auto g = [&](double r, double* dg) {
    double s = 0.0, ds = 0.0;
    ++evaluations_;
    Evaluate(r, unit, &s, &ds);
    s = std::max(s, 1e-300);
    *dg = ds / s;
    return std::log(s) - log_t;
  };
  const double r_min = radius - 5.0 * sigma_eff_px_;
  const double r_max = 4.0 * radius;
  // Safeguarded Newton from the guess: [lo, hi] brackets the crossing once
  // both signs were seen; a Newton step outside it is replaced by a step
  // towards the missing side, or by bisection.
  double r = guess_px > r_min && guess_px < r_max
                 ? guess_px
                 : radius + 5.0 * sigma_eff_px_;
  double lo = r_min, hi = r_max, slope = 0.0;
  bool have_lo = false, have_hi = false, done = false;
  for (int it = 0; it < 60 && !done; ++it) {
    const double gr = g(r, &slope);
    if (gr > 0.0) {
      lo = r;
      have_lo = true;
    } else {
      hi = r;
      have_hi = true;
    }
    if (have_lo && have_hi && hi - lo < 1e-3) {
      r = 0.5 * (lo + hi);
      break;
    }
    const double newton = slope < 0.0 ? r - gr / slope : NAN;
    double next;
    if (std::isfinite(newton) && newton > lo && newton < hi) {
      done = std::abs(newton - r) < 1e-3;
      next = newton;
    } else if (!have_lo) {
      if (r <= r_min) return std::nullopt;  // dark at the limb already
      next = std::max(r_min, r - std::max(1.0, r - radius));
    } else if (!have_hi) {
      if (r >= r_max) return std::nullopt;  // above threshold at 4 R
      next = std::min(r_max, r + std::max(1.0, r - radius));
    } else {
      next = 0.5 * (lo + hi);
    }
    r = next;
  }
  if (!(have_lo || done)) return std::nullopt;
  if (dlog_signal_dr != nullptr) *dlog_signal_dr = slope;
  return r;
}

double ExpectedRunEndOffset(double sigma_row_px) {
  if (!(sigma_row_px > 1e-3)) return 0.0;
  // Pixels k at x_k = phi + k (crossing at 0); above with
  // p_k = Phi(-x_k / sigma). The edge is x_e + 1/2 for the largest e whose
  // pixels e-2, e-1, e are above, e+1 below, and no run of >= 3 follows:
  //   P(e) = p_e p_(e-1) p_(e-2) (1 - p_(e+1)) B_(e+2)(0),
  //   B_i(t) = p_i B_(i+1)(t+1) [t+1 < 3] + (1 - p_i) B_(i+1)(0),
  // B the probability of no run of 3 in [i, end) after a run of t.
  const double sigma = sigma_row_px;
  const int half = static_cast<int>(std::ceil(9.0 * sigma)) + 6;
  const int n = 2 * half + 1;
  constexpr int kPhases = 32;
  std::vector<double> p(n + 2), b0(n + 3), b1(n + 3), b2(n + 3);
  double mean = 0.0;
  for (int ph = 0; ph < kPhases; ++ph) {
    const double phi = (ph + 0.5) / kPhases;
    for (int i = 0; i < n + 2; ++i) {
      const double x = phi + (i - half);
      p[i] = 0.5 * std::erfc(x / (sigma * std::sqrt(2.0)));
    }
    b0[n + 2] = b1[n + 2] = b2[n + 2] = 1.0;
    for (int i = n + 1; i >= 0; --i) {
      b0[i] = p[i] * b1[i + 1] + (1.0 - p[i]) * b0[i + 1];
      b1[i] = p[i] * b2[i + 1] + (1.0 - p[i]) * b0[i + 1];
      b2[i] = (1.0 - p[i]) * b0[i + 1];
    }
    double total = 0.0, moment = 0.0;
    for (int e = 2; e <= n; ++e) {
      const double pe = p[e] * p[e - 1] * p[e - 2] * (1.0 - p[e + 1]) *
                        (e + 2 <= n + 2 ? b0[e + 2] : 1.0);
      total += pe;
      moment += pe * (phi + (e - half) + 0.5);
    }
    mean += (total > 0.0 ? moment / total : 0.0) / kPhases;
  }
  return mean;
}

namespace {

double WrapPi(double a) { return std::remainder(a, 2.0 * kPi); }

double PositionAngle(const Eigen::Vector2d& p, const Eigen::Vector2d& c) {
  return std::atan2(p.x() - c.x(), -(p.y() - c.y()));
}

// ExpectedRunEndOffset tabulated in log(sigma), 24 nodes per decade over
// [1e-3, 1e2] px (linear interpolation of offset / sigma, relative error
// < 1e-3); beyond 1e2 px the offset is proportional to sigma.
double RunEndOffsetInterpolated(double sigma) {
  constexpr double kLogMin = -3.0, kLogMax = 2.0;
  constexpr int kPerDecade = 24;
  constexpr int kNodes = static_cast<int>((kLogMax - kLogMin) * kPerDecade) + 1;
  static const std::vector<double> ratio = [] {
    std::vector<double> r(kNodes);
    for (int i = 0; i < kNodes; ++i) {
      const double s = std::pow(10.0, kLogMin + double(i) / kPerDecade);
      r[i] = ExpectedRunEndOffset(s) / s;
    }
    return r;
  }();
  if (!(sigma > 1e-3)) return 0.0;
  const double t = (std::log10(sigma) - kLogMin) * kPerDecade;
  if (t >= kNodes - 1) return ratio.back() * sigma;
  const int i = static_cast<int>(t);
  const double w = t - i;
  return ((1.0 - w) * ratio[i] + w * ratio[i + 1]) * sigma;
}

struct ShiftProfile {
  std::vector<double> angle;  // relative to theta_mid [rad], ascending
  std::vector<double> shift;  // Delta + noise bias [px]
  std::vector<double> noise;  // noise bias part [px]
};

// Natural cubic spline through (x_i, y_i), x ascending (n >= 2; linear for
// n = 2); constant beyond the ends.
class NaturalSpline {
 public:
  NaturalSpline(const std::vector<double>& x, const std::vector<double>& y)
      : x_(x), y_(y), m_(x.size(), 0.0) {
    const std::size_t n = x.size();
    if (n < 3) return;
    // Second derivatives m: tridiagonal system (Thomas algorithm).
    std::vector<double> c(n, 0.0), d(n, 0.0);
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double h0 = x[i] - x[i - 1], h1 = x[i + 1] - x[i];
      const double a = h0 / 6.0, b = (h0 + h1) / 3.0, cc = h1 / 6.0;
      const double rhs = (y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0;
      const double denom = b - a * c[i - 1];
      c[i] = cc / denom;
      d[i] = (rhs - a * d[i - 1]) / denom;
    }
    for (std::size_t i = n - 2; i >= 1; --i) {
      m_[i] = d[i] - c[i] * m_[i + 1];
      if (i == 1) break;
    }
  }
  double operator()(double at) const {
    if (at <= x_.front()) return y_.front();
    if (at >= x_.back()) return y_.back();
    const std::size_t k =
        std::upper_bound(x_.begin(), x_.end(), at) - x_.begin();
    const double h = x_[k] - x_[k - 1];
    const double a = (x_[k] - at) / h, b = (at - x_[k - 1]) / h;
    return a * y_[k - 1] + b * y_[k] +
           ((a * a * a - a) * m_[k - 1] + (b * b * b - b) * m_[k]) * h * h /
               6.0;
  }

 private:
  std::vector<double> x_, y_, m_;
};

}  // namespace

OverexposureCorrection CorrectOverexposedLimb(
    const std::vector<Eigen::Vector2d>& edge_points_px,
    const PixelCircle& circle,
    const OverexposureCalibration& calibration,
    const CameraModel& camera,
    const OverexposureScene& scene,
    CircleFitMethod method) {
  OverexposureCorrection out;
  if (edge_points_px.size() < 5) {
    out.reason = "too few edge points to correct";
    return out;
  }
  for (const Eigen::Vector2d& p : edge_points_px) {
    if (!p.allFinite()) {
      out.reason = "non-finite edge point";
      return out;
    }
  }
  if (!(circle.radius_px > 0.0) || !circle.center_px.allFinite()) {
    out.reason = "bad segment circle";
    return out;
  }
  const int n_points = static_cast<int>(edge_points_px.size());
  const int n_angles = calibration.n_angles;

  // The arc of the points about the segment circle's centre; the angles
  // are kept fixed relative to the hypothesis centre.
  double theta_mid = 0.0, arc_lo = 0.0, arc_hi = 0.0;
  {
    Eigen::Vector2d mean_dir = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& p : edge_points_px) {
      const double t = PositionAngle(p, circle.center_px);
      mean_dir += Eigen::Vector2d(std::sin(t), std::cos(t));
    }
    theta_mid = std::atan2(mean_dir.x(), mean_dir.y());
    for (const Eigen::Vector2d& p : edge_points_px) {
      const double d = WrapPi(PositionAngle(p, circle.center_px) - theta_mid);
      arc_lo = std::min(arc_lo, d);
      arc_hi = std::max(arc_hi, d);
    }
  }

  // Per angle: the previous crossing radius, or with predict_crossing_guess
  // the previous shift r* - R (have_shift: one was found).
  std::vector<double> crossing_guess(n_angles, 0.0);
  std::vector<bool> have_shift(n_angles, false);
  std::vector<double> point_shift(n_points, 0.0), point_noise(n_points, 0.0);
  std::vector<Eigen::Vector2d> moved(n_points);
  // One evaluation of the fixed-point map: hypothesis -> refit circle.
  auto evaluate = [&](const PixelCircle& hypothesis,
                      PixelCircle* refit,
                      std::string* failure) {
    // The model integrates the whole disk (cost and memory grow with the
    // radius squared): a circle larger than the detector is no Moon the
    // STR can image whole, and at long exposures a runaway fit gets there.
    const double max_radius_px = 2.0 * std::hypot(camera.width_px, camera.height_px);
    if (!(hypothesis.radius_px <= max_radius_px)) {
      std::ostringstream os;
      os << "limb circle of " << hypothesis.radius_px
         << " px radius, beyond twice the detector diagonal";
      *failure = os.str();
      return false;
    }
    const LimbSpreadModel model(calibration, camera, scene, hypothesis);
    ShiftProfile profile;
    // Start guesses: the shift r* - R found at this angle for the previous
    // hypothesis (it changes little from one to the next), else that of
    // the previous angle (a smooth function of the angle); the former
    // guess, kept as an option, was the previous crossing radius itself.
    bool have_neighbour = false;
    double neighbour_shift = 0.0;
    for (int k = 0; k < n_angles; ++k) {
      const double d = arc_lo + (arc_hi - arc_lo) * k / (n_angles - 1);
      const double theta = theta_mid + d;
      double dlog = 0.0;
      double guess = crossing_guess[k];
      if (calibration.predict_crossing_guess) {
        guess = have_shift[k] ? hypothesis.radius_px + crossing_guess[k]
                : have_neighbour ? hypothesis.radius_px + neighbour_shift
                                 : 0.0;
      }
      const std::optional<double> r = model.CrossingRadius(theta, guess, &dlog);
      if (!r) {
        crossing_guess[k] = 0.0;
        have_shift[k] = false;
        continue;
      }
      if (calibration.predict_crossing_guess) {
        crossing_guess[k] = *r - hypothesis.radius_px;
        have_shift[k] = true;
        have_neighbour = true;
        neighbour_shift = crossing_guess[k];
      } else {
        crossing_guess[k] = *r;
      }
      double noise = 0.0;
      if (calibration.model_noise_bias && dlog < 0.0) {
        // Radial noise of the crossing, then along the row.
        const double sigma_r = model.ThresholdNoiseElectrons() /
                               (-dlog * model.ThresholdElectrons());
        const double ux = std::max(std::abs(std::sin(theta)), 0.05);
        noise = RunEndOffsetInterpolated(sigma_r / ux) * ux;
      }
      profile.angle.push_back(d);
      profile.shift.push_back(*r - hypothesis.radius_px + noise);
      profile.noise.push_back(noise);
    }
    if (profile.angle.size() < 2) {
      *failure = "the model predicts no threshold crossing on the limb arc";
      return false;
    }
    const NaturalSpline shift_at(profile.angle, profile.shift);
    const NaturalSpline noise_at(profile.angle, profile.noise);
    for (int i = 0; i < n_points; ++i) {
      const Eigen::Vector2d offset = edge_points_px[i] - hypothesis.center_px;
      const double r = offset.norm();
      const double d = WrapPi(std::atan2(offset.x(), -offset.y()) - theta_mid);
      point_shift[i] = shift_at(d);
      point_noise[i] = noise_at(d);
      moved[i] = hypothesis.center_px + offset * ((r - point_shift[i]) / r);
    }
    const CircleFit fit = FitCircle(moved, method);
    if (fit.status != LimbStatus::kOk) {
      *failure = std::string("refit of the corrected points failed: ") +
                 std::string(LimbStatusName(fit.status));
      return false;
    }
    *refit = fit.circle;
    out.signal_evaluations += model.evaluations();
    return true;
  };

  // Broyden's method on G(h) = F(h) - h, h = (c_u, c_v, R), F the refit;
  // B_0 = -I makes the first step the plain fixed-point step.
  PixelCircle hypothesis = circle;
  auto to_vec = [](const PixelCircle& c) {
    return Eigen::Vector3d(c.center_px.x(), c.center_px.y(), c.radius_px);
  };
  Eigen::Vector3d h = to_vec(hypothesis);
  Eigen::Matrix3d jacobian = -Eigen::Matrix3d::Identity();
  Eigen::Vector3d prev_h = h, prev_g = Eigen::Vector3d::Zero();
  bool have_prev = false;
  for (int iteration = 0; iteration < calibration.max_iterations; ++iteration) {
    PixelCircle refit;
    std::string failure;
    out.iterations = iteration + 1;
    hypothesis.center_px = h.head<2>();
    hypothesis.radius_px = h.z();
    if (!(hypothesis.radius_px > 0.0)) {
      out.reason = "the corrected radius is not positive";
      return out;
    }
    if (!evaluate(hypothesis, &refit, &failure)) {
      out.reason = failure;
      return out;
    }
    out.corrected_points_px = moved;
    out.circle = refit;
    const Eigen::Vector3d g = to_vec(refit) - h;
    if (g.cwiseAbs().maxCoeff() < calibration.tolerance_px) {
      out.converged = true;
      break;
    }
    if (have_prev) {
      const Eigen::Vector3d dh = h - prev_h;
      const Eigen::Vector3d dg = g - prev_g;
      if (dh.squaredNorm() > 1e-18) {
        jacobian += (dg - jacobian * dh) * dh.transpose() / dh.squaredNorm();
      }
    }
    Eigen::Vector3d step = -jacobian.fullPivLu().solve(g);
    // A step far beyond the fixed-point step is not trusted.
    if (!step.allFinite() || step.norm() > 3.0 * g.norm()) {
      step = g;
      jacobian = -Eigen::Matrix3d::Identity();
    }
    prev_h = h;
    prev_g = g;
    have_prev = true;
    h += step;
  }
  out.ok = true;
  out.mean_shift_px = 0.0;
  out.min_shift_px = point_shift[0];
  out.max_shift_px = point_shift[0];
  for (int i = 0; i < n_points; ++i) {
    out.mean_shift_px += point_shift[i] / n_points;
    out.mean_noise_bias_px += point_noise[i] / n_points;
    out.min_shift_px = std::min(out.min_shift_px, point_shift[i]);
    out.max_shift_px = std::max(out.max_shift_px, point_shift[i]);
  }
  if (!out.converged) out.reason = "not converged";
  return out;
}

}  // namespace limbnav
