#include "limbnav/pipeline/limb_topography.h"

#include <Eigen/Geometry>
#include <glog/logging.h>
#include <algorithm>
#include <cmath>

#include "limbnav/util/error.h"

namespace limbnav {

namespace {

// beta(q(psi)) of the header comment.
double TerrainAngle(const LimbTerrainFrame& terrain,
                    const Eigen::Vector3d& m,
                    const Eigen::Vector3d& e,
                    const Eigen::Vector3d& t,
                    double psi) {
  const Eigen::Vector3d u = std::cos(psi) * t - std::sin(psi) * e;
  const double r_km = terrain.dem->RadiusKmAt(terrain.moon_fixed_from_cam * u);
  const Eigen::Vector3d q = m + r_km * u;
  return std::atan2(q.dot(t), q.dot(e));
}

}  // namespace

void LimbTopographyOptions::Check() const {
  LIMBNAV_REQUIRE(std::isfinite(step_rad) && step_rad > 0.0 && step_rad < 0.1,
                  "limb topography: step_rad must be in (0, 0.1), got "
                      << step_rad);
  LIMBNAV_REQUIRE(std::isfinite(fine_step_rad) && fine_step_rad > 0.0 &&
                      fine_step_rad <= step_rad,
                  "limb topography: fine_step_rad must be in (0, step_rad], "
                  "got " << fine_step_rad);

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
  const double half =
      std::acos(terrain.dem->MinRadiusKm() / terrain.dem->MaxRadiusKm()) +
      0.01;
  const int n = static_cast<int>(std::ceil(half / options.step_rad));
  double best = -1.0;
  double best_psi = beta0;
  for (int i = -n; i <= n; ++i) {
    const double psi = beta0 + i * options.step_rad;
    const double b = TerrainAngle(terrain, moon_in_cam_km, e, t_cam, psi);
    if (b > best) {
      best = b;
      best_psi = psi;
    }
  }
  const int m =
      static_cast<int>(std::ceil(options.step_rad / options.fine_step_rad));
  for (int i = -m; i <= m; ++i) {
    if (i == 0) continue;
    const double psi = best_psi + i * options.fine_step_rad;
    best = std::max(best, TerrainAngle(terrain, moon_in_cam_km, e, t_cam, psi));
  }
  return best - beta0;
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
    const double excess =
        SilhouetteExcessRad(terrain, moon_in_cam_km, t, radius_km, options);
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
