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
// one sincos and one map lookup.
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
  // tan(beta) of the terrain point at psi (beta < 90 deg, so the tangent
  // orders the angles), given cos(psi) and sin(psi).
  double TanAngle(double c, double s) const {
    const double r_km = dem_.RadiusKmAt(c * t_fixed_ - s * e_fixed_);
    // q = m + r u, u = c t - s e: q.t = m.t + r c, q.e = m.e - r s.
    return (m_dot_t_ + r_km * c) / (m_dot_e_ - r_km * s);
  }
  double TanAngle(double psi) const {
    return TanAngle(std::cos(psi), std::sin(psi));
  }

 private:
  const LunarDem& dem_;
  double m_dot_t_, m_dot_e_;
  Eigen::Vector3d t_fixed_, e_fixed_;
};

}  // namespace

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
  // LocalMaxRadiusKm, level 0) fails it are skipped.
  const SilhouettePlane plane(terrain, moon_in_cam_km, e, t_cam);
  const LunarDem& dem = *terrain.dem;
  const double r_max = dem.MaxRadiusKm();
  const double r_min = dem.MinRadiusKm();
  // The coarse samples psi_k = beta0 +- k step take their cos and sin by
  // rotation, (c, s) <- (c cos h - s sin h, s cos h + c sin h), h = +-step
  // (the sum formulas; the rounding error grows by about 1e-16 a step, so
  // by under 1e-14 over the at most 1/step samples of a side), and the
  // test angle delta = psi - beta_best its cosine as
  // cos psi cos beta_best + sin psi sin beta_best, where
  // cos(atan b) = 1 / sqrt(1 + b^2) and sin(atan b) = b cos(atan b):
  // no trigonometric call per sample.
  const double cos_beta0 = std::cos(beta0), sin_beta0 = std::sin(beta0);
  const double cos_step = std::cos(options.step_rad);
  const double sin_step = std::sin(options.step_rad);
  double best_tan = plane.TanAngle(cos_beta0, sin_beta0);
  double best_psi = beta0;
  double cos_best = 1.0 / std::sqrt(1.0 + best_tan * best_tan);
  double sin_best = best_tan * cos_best;
  double line_km = rho * sin_best;
  const int n_max = static_cast<int>(std::ceil(1.0 / options.step_rad));
  for (int sign : {-1, 1}) {
    double bound_km = r_max;
    double bound_until = beta0;  // the bound holds up to here
    bool have_bound = false;
    double c = cos_beta0, s = sin_beta0;
    const double sin_h = sign * sin_step;
    for (int k = 1; k <= n_max; ++k) {
      const double psi = beta0 + sign * k * options.step_rad;
      const double c_next = c * cos_step - s * sin_h;
      s = s * cos_step + c * sin_h;
      c = c_next;
      const double cos_delta = c * cos_best + s * sin_best;
      if (r_max * cos_delta < line_km) break;
      if (!have_bound || sign * (psi - bound_until) > 0.0) {
        double safe_km = 0.0;
        bound_km = dem.LocalMaxRadiusKm(
            r_min * plane.DirectionFixed(c, s), 0, &safe_km);
        bound_until = psi + sign * safe_km / r_min;
        have_bound = true;
      }
      if (bound_km * cos_delta < line_km) continue;
      const double b = plane.TanAngle(c, s);
      if (b > best_tan) {
        best_tan = b;
        best_psi = psi;
        cos_best = 1.0 / std::sqrt(1.0 + best_tan * best_tan);
        sin_best = best_tan * cos_best;
        line_km = rho * sin_best;
      }
    }
  }
  // Golden-section refinement on [best_psi - step, best_psi + step].
  constexpr double kInvPhi = 0.6180339887498949;
  double lo = best_psi - options.step_rad, hi = best_psi + options.step_rad;
  double x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
  double f1 = plane.TanAngle(x1);
  double f2 = plane.TanAngle(x2);
  while (hi - lo > options.fine_step_rad) {
    if (f1 > f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - kInvPhi * (hi - lo);
      f1 = plane.TanAngle(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + kInvPhi * (hi - lo);
      f2 = plane.TanAngle(x2);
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
