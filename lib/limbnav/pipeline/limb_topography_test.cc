#include "limbnav/pipeline/limb_topography.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>

#include "limbnav/opnav/christian_robinson.h"
#include "limbnav/pipeline/limb_chain.h"
#include "limbnav/util/error.h"

namespace limbnav {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadiusKm = 1737.4;

// Does the ray s (unit, from the camera at the origin) meet the terrain of
// the Moon centred at m? Marched in 0.05 km steps through the shell
// between the map's lowest and highest radii: an algorithm independent of
// the silhouette search (which works on the surface, not along rays).
bool RayHitsTerrain(const LimbTerrainFrame& terrain,
                    const Eigen::Vector3d& m,
                    const Eigen::Vector3d& s) {
  const double top = terrain.dem->MaxRadiusKm();
  const double along = s.dot(m);
  const double miss2 = m.squaredNorm() - along * along;
  if (miss2 > top * top) return false;
  const double half = std::sqrt(top * top - miss2);
  for (double k = along - half; k <= along + half; k += 0.05) {
    const Eigen::Vector3d p = k * s - m;  // Moon-centred
    if (terrain.dem->RadiusKmAt(terrain.moon_fixed_from_cam * p) >= p.norm()) {
      return true;
    }
  }
  return false;
}

// Largest angle from e, in the plane (e, t), of a ray that meets the
// terrain (bisection between a hit and a miss).
double SilhouetteByRayMarching(const LimbTerrainFrame& terrain,
                               const Eigen::Vector3d& m,
                               const Eigen::Vector3d& t) {
  const double rho = m.norm();
  const Eigen::Vector3d e = m / rho;
  double lo = std::asin(terrain.dem->MinRadiusKm() / rho) - 1e-6;  // hit
  double hi = std::asin(terrain.dem->MaxRadiusKm() / rho) + 1e-6;  // miss
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    const Eigen::Vector3d s = std::cos(mid) * e + std::sin(mid) * t;
    (RayHitsTerrain(terrain, m, s) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Eigen::Matrix3d SomeRotation(double a, double b, double c) {
  return (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(b, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(c, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

TEST(LimbTopography, SilhouetteMatchesRayMarching) {
  const std::shared_ptr<const LunarDem> dem = NavigationShapeModel();
  LimbTerrainFrame terrain;
  terrain.dem = dem.get();
  const LimbTopographyOptions options;
  double worst_km = 0.0, largest_excess_km = 0.0;
  for (int view = 0; view < 3; ++view) {
    terrain.moon_fixed_from_cam =
        SomeRotation(0.7 + 2.1 * view, 0.4 + 0.9 * view, 1.3 * view);
    const Eigen::Vector3d m(300.0 * view, -200.0, 45000.0 + 12000.0 * view);
    const double rho = m.norm();
    const Eigen::Vector3d e = m / rho;
    const Eigen::Vector3d x = e.unitOrthogonal();
    const Eigen::Vector3d y = e.cross(x);
    for (int k = 0; k < 8; ++k) {
      const double th = 2.0 * kPi * k / 8 + 0.1 * view;
      const Eigen::Vector3d t = std::cos(th) * x + std::sin(th) * y;
      const double excess =
          SilhouetteExcessRad(terrain, m, t, kRadiusKm, options);
      const double marched =
          SilhouetteByRayMarching(terrain, m, t) - std::asin(kRadiusKm / rho);
      // Angles to km at the limb.
      worst_km = std::max(worst_km, std::abs(excess - marched) * rho);
      largest_excess_km = std::max(largest_excess_km, std::abs(excess) * rho);
    }
  }
  // 0.15 km is under 0.01 px at these ranges; the terrain itself moves
  // the silhouette by km.
  EXPECT_LT(worst_km, 0.15);
  EXPECT_GT(largest_excess_km, 1.0);
}

TEST(LimbTopography, CorrectedRaysGiveBackThePosition) {
  const std::shared_ptr<const LunarDem> dem = NavigationShapeModel();
  LimbTerrainFrame terrain;
  terrain.dem = dem.get();
  terrain.moon_fixed_from_cam = SomeRotation(0.3, 1.1, -0.6);
  const Eigen::Vector3d m(1500.0, -900.0, 52000.0);
  const double rho = m.norm();
  const Eigen::Vector3d e = m / rho;
  const Eigen::Vector3d x = e.unitOrthogonal();
  const Eigen::Vector3d y = e.cross(x);
  // Rays on the terrain silhouette along a 140 deg lit arc.
  std::vector<Eigen::Vector3d> rays;
  for (int k = 0; k < 60; ++k) {
    const double th = -70.0 * kPi / 180.0 + (140.0 * kPi / 180.0) * k / 59;
    const Eigen::Vector3d t = std::cos(th) * x + std::sin(th) * y;
    const double beta = SilhouetteByRayMarching(terrain, m, t);
    rays.push_back(std::cos(beta) * e + std::sin(beta) * t);
  }
  const HorizonBody body = HorizonBody::Sphere(kRadiusKm);
  const ChristianRobinsonOptions cr;
  const HorizonEstimate raw = EstimateChristianRobinson(rays, body, cr);
  ASSERT_TRUE(raw.ok());
  LimbTopographyStats stats;
  const std::vector<Eigen::Vector3d> moved = RemoveLimbTopography(
      rays, raw.moon_in_cam_km, kRadiusKm, terrain, {}, 2903.7, &stats);
  ASSERT_TRUE(stats.applied);
  const HorizonEstimate corrected = EstimateChristianRobinson(moved, body, cr);
  ASSERT_TRUE(corrected.ok());
  const double raw_error = (raw.moon_in_cam_km - m).norm();
  const double error = (corrected.moon_in_cam_km - m).norm();
  // Noise-free silhouette rays: the sphere fit is off by the terrain (10 km
  // here), the corrected one by the silhouette search's resolution only
  // (a 0.03 km mean height error is rho / R = 30 times larger in range).
  EXPECT_GT(raw_error, 5.0);
  EXPECT_LT(error, 0.15 * raw_error);
  EXPECT_LT(error, 1.5);
}

TEST(LimbTopography, UnusableFirstEstimateLeavesTheRays) {
  const std::shared_ptr<const LunarDem> dem = NavigationShapeModel();
  LimbTerrainFrame terrain;
  terrain.dem = dem.get();
  const std::vector<Eigen::Vector3d> rays = {Eigen::Vector3d(0.01, 0, 1)};
  LimbTopographyStats stats;
  const auto out = RemoveLimbTopography(rays,
                                        Eigen::Vector3d(0, 0, 1000.0),
                                        kRadiusKm,
                                        terrain,
                                        {},
                                        1.0,
                                        &stats);
  EXPECT_FALSE(stats.applied);
  EXPECT_EQ(out[0], rays[0]);
  RemoveLimbTopography(rays,
                                        Eigen::Vector3d::Constant(NAN),
                                        kRadiusKm,
                                        terrain,
                                        {},
                                        1.0,
                                        &stats);
  EXPECT_FALSE(stats.applied);
  LimbTopographyOptions bad;
  bad.fine_step_rad = 2.0 * bad.step_rad;
  EXPECT_THROW(bad.Check(), Error);
}

}  // namespace
}  // namespace limbnav
