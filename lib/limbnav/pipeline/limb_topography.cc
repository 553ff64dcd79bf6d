#include "limbnav/pipeline/limb_topography.h"

#include <glog/logging.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "limbnav/util/error.h"

namespace limbnav {

namespace {

// The plane of one limb direction: beta(q(psi)) of the header comment,
// with the plane's axes also in the Moon-fixed frame so that a sample costs
// one conversion to the map's grid and one interpolation.
class SilhouettePlane {
 public:
  SilhouettePlane(const LimbTerrainFrame& terrain,
                  const Eigen::Vector3d& m,
                  const Eigen::Vector3d& e,
                  const Eigen::Vector3d& t)
      : dem_(*terrain.dem),
        m_dot_t_(m.dot(t)),
        m_dot_e_(m.dot(e)),
        t_fixed_(terrain.moon_fixed_from_cam * t),
        e_fixed_(terrain.moon_fixed_from_cam * e) {}

  // Moon-fixed unit vector u(psi), given cos(psi) and sin(psi).
  Eigen::Vector3d DirectionFixed(double c, double s) const {
    return c * t_fixed_ - s * e_fixed_;
  }
  // The map's grid point of u(psi) and its fix, from the fix of a nearby
  // direction when that is close enough (near may be null).
  LunarDem::GridPoint Locate(double c,
                             double s,
                             const internal::LatLonFix* near,
                             internal::LatLonFix* fix) const {
    const Eigen::Vector3d u = DirectionFixed(c, s);
    if (near == nullptr || !internal::LatLonFixFrom(*near, u, fix)) {
      *fix = internal::LatLonFixOf(u);
    }
    return dem_.LocateLatLon(fix->lat_rad, fix->lon_rad);
  }
  // tan(beta) of the terrain point at psi (beta < 90 deg, so the tangent
  // orders the angles), given cos(psi), sin(psi) and Locate(c, s).
  double TanAngle(double c, double s, const LunarDem::GridPoint& where) const {
    const double r_km = dem_.RadiusKmAt(where);
    // q = m + r u, u = c t - s e: q.t = m.t + r c, q.e = m.e - r s.
    return (m_dot_t_ + r_km * c) / (m_dot_e_ - r_km * s);
  }

 private:
  const LunarDem& dem_;
  double m_dot_t_, m_dot_e_;
  Eigen::Vector3d t_fixed_, e_fixed_;
};

}  // namespace

namespace internal {

void SinCosSmallAngle(double d, double* sin_d, double* cos_d) {
  // Taylor series to d^11 and d^12, in Horner form (the reciprocals are
  // constants: multiplications); for |d| <= 0.1 the first omitted terms
  // are d^13/13! < 2e-23 and d^14/14! < 2e-25.
  const double d2 = d * d;
  *sin_d =
      d *
      (1.0 - d2 * (1.0 / 6) *
                 (1.0 - d2 * (1.0 / 20) *
                            (1.0 - d2 * (1.0 / 42) *
                                       (1.0 - d2 * (1.0 / 72) *
                                                  (1.0 - d2 * (1.0 / 110))))));
  *cos_d =
      1.0 -
      d2 * (1.0 / 2) *
          (1.0 -
           d2 * (1.0 / 12) *
               (1.0 - d2 * (1.0 / 30) *
                          (1.0 - d2 * (1.0 / 56) *
                                     (1.0 - d2 * (1.0 / 90) *
                                                (1.0 - d2 * (1.0 / 132))))));
}

}  // namespace internal

void LimbTopographyOptions::Check() const {
  LIMBNAV_REQUIRE(
      std::isfinite(step_rad) && step_rad > 0.0 && step_rad < 0.1,
      "limb topography: step_rad must be in (0, 0.1), got " << step_rad);
  LIMBNAV_REQUIRE(std::isfinite(fine_step_rad) && fine_step_rad > 0.0 &&
                      fine_step_rad <= step_rad,
                  "limb topography: fine_step_rad must be in (0, step_rad], "
                  "got "
                      << fine_step_rad);
}

double SilhouetteExcessRad(const LimbTerrainFrame& terrain,
                           const Eigen::Vector3d& moon_in_cam_km,
                           const Eigen::Vector3d& t_cam,
                           double radius_km,
                           const LimbTopographyOptions& options) {
  CHECK(terrain.dem != nullptr);
  const double rho = moon_in_cam_km.norm();
  CHECK(rho > terrain.dem->MaxRadiusKm()) << "camera inside the Moon's map";
  const Eigen::Vector3d e = moon_in_cam_km / rho;
  const double beta0 = std::asin(radius_km / rho);
  // Coarse search outwards from the tangent point, both ways. A terrain
  // point at psi of radius r stands out of the line at angle beta iff
  // r cos(psi - beta) > rho sin(beta) (its distance from the line, in the
  // plane), so a side ends where even R_max fails that test for the best
  // line so far, and samples whose map block bound (LunarDem::
  // LocalMaxRadiusKm) fails it are skipped.
  const SilhouettePlane plane(terrain, moon_in_cam_km, e, t_cam);
  const LunarDem& dem = *terrain.dem;
  const double r_max = dem.MaxRadiusKm();
  const double r_min = dem.MinRadiusKm();
  const double step = options.step_rad;
  // The coarse samples psi_k = beta0 +- k step take their cos and sin by
  // rotation, (c, s) <- (c cos h - s sin h, s cos h + c sin h), h = +-step
  // (the sum formulas; the rounding error grows by about 1e-16 a step, so
  // by under 1e-14 over the at most 1/step samples of a side), and the
  // test angle delta = psi - beta_best its cosine as
  // cos psi cos beta_best + sin psi sin beta_best, where
  // cos(atan b) = 1 / sqrt(1 + b^2) and sin(atan b) = b cos(atan b):
  // no trigonometric call per sample.
  const double cos_beta0 = std::cos(beta0), sin_beta0 = std::sin(beta0);
  const double cos_step = std::cos(step);
  const double sin_step = std::sin(step);
  internal::LatLonFix fix0;
  double best_tan = plane.TanAngle(
      cos_beta0, sin_beta0, plane.Locate(cos_beta0, sin_beta0, nullptr, &fix0));
  internal::LatLonFix best_fix = fix0;
  double cos_best_psi = cos_beta0, sin_best_psi = sin_beta0;
  double cos_best = 1.0 / std::sqrt(1.0 + best_tan * best_tan);
  double sin_best = best_tan * cos_best;
  double line_km = rho * sin_best;
  const int n_max = static_cast<int>(std::ceil(1.0 / step));
  for (int sign : {-1, 1}) {
    // The bounds of both block levels, fetched together at one sample, and
    // the psi up to which each holds.
    double bound0_km = r_max, until0 = beta0;
    double bound1_km = r_max, until1 = beta0;
    bool have_bound = false;
    bool jumped = false;
    double c = cos_beta0, s = sin_beta0;
    const double sin_h = sign * sin_step;
    // The last located sample's fix and the current one's, alternating.
    internal::LatLonFix fixes[2] = {fix0, fix0};
    int last = 0;
    for (int k = 1; k <= n_max; ++k) {
      const double psi = beta0 + sign * k * step;
      if (jumped) {
        c = std::cos(psi);
        s = std::sin(psi);
        jumped = false;
      } else {
        const double c_next = c * cos_step - s * sin_h;
        s = s * cos_step + c * sin_h;
        c = c_next;
      }
      const double cos_delta = c * cos_best + s * sin_best;
      if (r_max * cos_delta < line_km) break;
      LunarDem::GridPoint where;
      bool located = false;
      if (!have_bound || sign * (psi - until0) > 0.0) {
        where = plane.Locate(c, s, &fixes[last], &fixes[1 - last]);
        last = 1 - last;
        located = true;
        double safe0_km = 0.0, safe1_km = 0.0;
        bound0_km = dem.LocalMaxRadiusKm(where, 0, &safe0_km);
        bound1_km = dem.LocalMaxRadiusKm(where, 1, &safe1_km);
        until0 = psi + sign * safe0_km / r_min;
        until1 = psi + sign * safe1_km / r_min;
        have_bound = true;
      }
      if (bound0_km * cos_delta < line_km) {
        // Receding from the best line (sign (psi - beta_best) >= 0, from
        // sin(psi - beta_best) = s cos_best - c sin_best), |delta| only
        // grows, and line_km cannot fall, so every sample up to where a
        // failing bound holds fails too: jump past it (the larger reach
        // of the two levels that fail). Approaching, test each sample.
        if (sign * (s * cos_best - c * sin_best) >= 0.0) {
          double until = until0;
          if (bound1_km * cos_delta < line_km && sign * (until1 - until0) > 0) {
            until = until1;
          }
          int k_last = std::min(
              n_max,
              static_cast<int>(std::floor(sign * (until - beta0) / step)));
          // The last sample still inside [psi, until], as the sample's own
          // psi is computed (guards the rounding of the division).
          while (k_last > k &&
                 sign * (beta0 + sign * k_last * step - until) > 0.0) {
            --k_last;
          }
          if (k_last > k) {
            // cos and sin at the landing sample by the sum formulas when
            // the jump is short (the series' range), else directly.
            const double d = sign * (k_last - k) * step;
            if (std::abs(d) <= 0.1) {
              double sin_d, cos_d;
              internal::SinCosSmallAngle(d, &sin_d, &cos_d);
              const double c_next = c * cos_d - s * sin_d;
              s = s * cos_d + c * sin_d;
              c = c_next;
            } else {
              jumped = true;
            }
            k = k_last;
          }
        }
        continue;
      }
      if (!located) {
        where = plane.Locate(c, s, &fixes[last], &fixes[1 - last]);
        last = 1 - last;
      }
      const double b = plane.TanAngle(c, s, where);
      if (b > best_tan) {
        best_tan = b;
        cos_best_psi = c;
        sin_best_psi = s;
        best_fix = fixes[last];
        cos_best = 1.0 / std::sqrt(1.0 + best_tan * best_tan);
        sin_best = best_tan * cos_best;
        line_km = rho * sin_best;
      }
    }
  }
  // Golden-section refinement on [psi_best - step, psi_best + step] (the
  // best coarse sample), in offsets d from psi_best: cos and sin of
  // psi_best + d by the sum formulas from the best sample's and d's (a
  // short Taylor series, internal::SinCosSmallAngle).
  auto tan_at = [&](double d) {
    double sin_d, cos_d;
    internal::SinCosSmallAngle(d, &sin_d, &cos_d);
    const double c = cos_best_psi * cos_d - sin_best_psi * sin_d;
    const double s = sin_best_psi * cos_d + cos_best_psi * sin_d;
    internal::LatLonFix fix;
    return plane.TanAngle(c, s, plane.Locate(c, s, &best_fix, &fix));
  };
  constexpr double kInvPhi = 0.6180339887498949;
  double lo = -step, hi = step;
  double x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
  double f1 = tan_at(x1);
  double f2 = tan_at(x2);
  while (hi - lo > options.fine_step_rad) {
    if (f1 > f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - kInvPhi * (hi - lo);
      f1 = tan_at(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + kInvPhi * (hi - lo);
      f2 = tan_at(x2);
    }
  }
  const double best = std::atan(std::max({best_tan, f1, f2}));
  return best - beta0;
}

void LimbExcessProfile::Add(const Eigen::Vector3d& t_cam, double excess_rad) {
  samples_.emplace_back(std::atan2(t_cam.y(), t_cam.x()), excess_rad);
}

void LimbExcessProfile::Finish() {
  std::sort(samples_.begin(), samples_.end());
}

double LimbExcessProfile::ExcessRadAt(const Eigen::Vector3d& t_cam,
                                      double max_gap_rad) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const int n = size();
  if (n < 2) return nan;
  const double phi = std::atan2(t_cam.y(), t_cam.x());
  // First sample at or after phi; the bracket wraps around +-pi.
  const auto it = std::lower_bound(
      samples_.begin(), samples_.end(), std::make_pair(phi, -HUGE_VAL));
  const int hi = static_cast<int>(it - samples_.begin()) % n;
  const int lo = (hi + n - 1) % n;
  const double two_pi = 2.0 * M_PI;
  // Forward angular distances lo -> phi and phi -> hi, each in [0, 2 pi)
  // (with a single bracket around the circle when phi is outside the
  // sampled arc).
  auto forward = [two_pi](double from, double to) {
    const double d = std::fmod(to - from, two_pi);
    return d < 0.0 ? d + two_pi : d;
  };
  const double a = forward(samples_[lo].first, phi);
  const double b = forward(phi, samples_[hi].first);
  if (std::min(a, b) > max_gap_rad) return nan;
  if (a + b <= 0.0) return samples_[hi].second;
  if (a > max_gap_rad || b > max_gap_rad) {
    // Beyond the end of the sampled arc: the nearer sample.
    return a < b ? samples_[lo].second : samples_[hi].second;
  }
  return samples_[lo].second +
         (samples_[hi].second - samples_[lo].second) * (a / (a + b));
}

std::vector<Eigen::Vector3d> RemoveLimbTopography(
    const std::vector<Eigen::Vector3d>& rays_cam,
    const Eigen::Vector3d& moon_in_cam_km,
    double radius_km,
    const LimbTerrainFrame& terrain,
    const LimbTopographyOptions& options,
    double focal_px,
    LimbTopographyStats* stats) {
  if (stats != nullptr) *stats = LimbTopographyStats();
  CHECK(terrain.dem != nullptr);
  if (!(moon_in_cam_km.allFinite() &&
        moon_in_cam_km.norm() > 1.01 * terrain.dem->MaxRadiusKm())) {
    return rays_cam;  // not applied: the estimate puts the camera at the Moon
  }
  const Eigen::Vector3d e = moon_in_cam_km.normalized();
  std::vector<Eigen::Vector3d> out;
  out.reserve(rays_cam.size());
  double sum = 0.0, sum2 = 0.0;
  int count = 0;
  for (const Eigen::Vector3d& ray : rays_cam) {
    const Eigen::Vector3d s = ray.normalized();
    const Eigen::Vector3d across = s - s.dot(e) * e;
    const double sin_gamma = across.norm();
    if (!(sin_gamma > 1e-12)) {
      out.push_back(ray);
      continue;
    }
    const Eigen::Vector3d t = across / sin_gamma;
    const double gamma = std::atan2(sin_gamma, s.dot(e));
    double excess =
        terrain.profile != nullptr
            ? terrain.profile->ExcessRadAt(t, terrain.profile_max_gap_rad)
            : std::numeric_limits<double>::quiet_NaN();
    if (!std::isfinite(excess)) {
      excess =
          SilhouetteExcessRad(terrain, moon_in_cam_km, t, radius_km, options);
      if (terrain.record != nullptr) terrain.record->Add(t, excess);
    }
    const double g = gamma - excess;
    out.push_back(std::cos(g) * e + std::sin(g) * t);
    sum += excess;
    sum2 += excess * excess;
    ++count;
  }
  if (stats != nullptr) {
    stats->applied = true;
    if (count > 0) {
      stats->mean_excess_px = focal_px * sum / count;
      stats->rms_excess_px = focal_px * std::sqrt(sum2 / count);
    }
  }
  return out;
}

}  // namespace limbnav
