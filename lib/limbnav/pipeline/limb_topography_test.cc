#include "limbnav/pipeline/limb_topography.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include "limbnav/opnav/christian_robinson.h"
#include "limbnav/pipeline/limb_chain.h"
#include "limbnav/pipeline/terrain_points.h"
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

// The search as it was before the coarse samples took their cos and sin
// by rotation (std::cos and std::sin at every sample, the test angle by
// atan of the best tangent), before it jumped past failing block bounds
// and before the refinement's cos and sin came from a series: the same
// candidate samples, the same refinement, each sample tested on its own.
double SilhouetteExcessBySampleTrig(const LimbTerrainFrame& terrain,
                                    const Eigen::Vector3d& m,
                                    const Eigen::Vector3d& t,
                                    double radius_km,
                                    const LimbTopographyOptions& options) {
  const LunarDem& dem = *terrain.dem;
  const double rho = m.norm();
  const Eigen::Vector3d e = m / rho;
  const double beta0 = std::asin(radius_km / rho);
  const Eigen::Vector3d t_fixed = terrain.moon_fixed_from_cam * t;
  const Eigen::Vector3d e_fixed = terrain.moon_fixed_from_cam * e;
  auto direction = [&](double psi) {
    return Eigen::Vector3d(std::cos(psi) * t_fixed - std::sin(psi) * e_fixed);
  };
  auto tan_angle = [&](double psi) {
    const double r = dem.RadiusKmAt(direction(psi));
    return (m.dot(t) + r * std::cos(psi)) / (m.dot(e) - r * std::sin(psi));
  };
  const double r_max = dem.MaxRadiusKm(), r_min = dem.MinRadiusKm();
  double best_tan = tan_angle(beta0), best_psi = beta0;
  double best_beta = std::atan(best_tan);
  double line_km = rho * std::sin(best_beta);
  const int n_max = static_cast<int>(std::ceil(1.0 / options.step_rad));
  for (int sign : {-1, 1}) {
    double bound_km = r_max, bound_until = beta0;
    bool have_bound = false;
    for (int k = 1; k <= n_max; ++k) {
      const double psi = beta0 + sign * k * options.step_rad;
      const double delta = std::abs(psi - best_beta);
      if (r_max * std::cos(delta) < line_km) break;
      if (!have_bound || sign * (psi - bound_until) > 0.0) {
        double safe_km = 0.0;
        bound_km = dem.LocalMaxRadiusKm(r_min * direction(psi), 0, &safe_km);
        bound_until = psi + sign * safe_km / r_min;
        have_bound = true;
      }
      if (bound_km * std::cos(delta) < line_km) continue;
      const double b = tan_angle(psi);
      if (b > best_tan) {
        best_tan = b;
        best_psi = psi;
        best_beta = std::atan(best_tan);
        line_km = rho * std::sin(best_beta);
      }
    }
  }
  constexpr double kInvPhi = 0.6180339887498949;
  double lo = best_psi - options.step_rad, hi = best_psi + options.step_rad;
  double x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
  double f1 = tan_angle(x1), f2 = tan_angle(x2);
  while (hi - lo > options.fine_step_rad) {
    if (f1 > f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - kInvPhi * (hi - lo);
      f1 = tan_angle(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + kInvPhi * (hi - lo);
      f2 = tan_angle(x2);
    }
  }
  return std::atan(std::max({best_tan, f1, f2})) - beta0;
}

// 2000 random views and limb directions at 40,000-80,000 km: the search
// with its samples' trigonometry by rotation gives what the search with
// std::cos / std::sin at every sample gives, to 1e-12 rad (0.08 mm at
// 80,000 km; the rotation's rounding is about 1e-14 rad).
TEST(LimbTopography, RotatedSamplesMatchTheSampleTrigSearch) {
  const std::shared_ptr<const LunarDem> dem = NavigationShapeModel();
  LimbTerrainFrame terrain;
  terrain.dem = dem.get();
  const LimbTopographyOptions options;
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst_rad = 0.0, largest_excess_rad = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    terrain.moon_fixed_from_cam = SomeRotation(
        2.0 * kPi * unit(rng), kPi * unit(rng), 2.0 * kPi * unit(rng));
    const Eigen::Vector3d m(2000.0 * (unit(rng) - 0.5),
                            2000.0 * (unit(rng) - 0.5),
                            40000.0 + 40000.0 * unit(rng));
    const Eigen::Vector3d e = m.normalized();
    const Eigen::Vector3d x = e.unitOrthogonal();
    const Eigen::Vector3d y = e.cross(x);
    const double th = 2.0 * kPi * unit(rng);
    const Eigen::Vector3d t = std::cos(th) * x + std::sin(th) * y;
    const double fast = SilhouetteExcessRad(terrain, m, t, kRadiusKm, options);
    const double direct =
        SilhouetteExcessBySampleTrig(terrain, m, t, kRadiusKm, options);
    worst_rad = std::max(worst_rad, std::abs(fast - direct));
    largest_excess_rad = std::max(largest_excess_rad, std::abs(direct));
  }
  EXPECT_LT(worst_rad, 1e-12);
  EXPECT_GT(largest_excess_rad, 1e-5);  // the terrain does stand out
}

TEST(LimbTopography, SmallAngleSinCosMatchesLibm) {
  // |d| <= 0.1: the series' truncation is under 2e-23, so what is left is
  // rounding: at most two units in the last place of values near 1
  // (1.1e-16 each).
  double worst = 0.0;
  for (int k = -2000; k <= 2000; ++k) {
    const double d = 0.1 * k / 2000.0 + 1e-7 * std::sin(k);
    double sin_d, cos_d;
    internal::SinCosSmallAngle(d, &sin_d, &cos_d);
    worst = std::max(worst, std::abs(sin_d - std::sin(d)));
    worst = std::max(worst, std::abs(cos_d - std::cos(d)));
  }
  EXPECT_LT(worst, 2.3e-16);
}

TEST(LimbTopography, LatLonFromANearbyFixMatchesLibm) {
  // Fixes with libm's latitude and longitude, moved by up to 0.03 rad in a
  // random direction: where the step is taken, the result is libm's for q
  // to 4e-15 rad (the series' truncation is under 2e-20; what is left is
  // a few units in the last place of longitudes carried up to 3 pi and of
  // the 2 pi wrap of the comparison); steps whose
  // increment exceeds tan 0.02 are refused, and taken ones stay below it.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  auto wrap = [](double a) { return std::remainder(a, 2.0 * kPi); };
  int taken = 0, refused = 0;
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {
    Eigen::Vector3d p(normal(rng), normal(rng), normal(rng));
    if (k % 7 == 0) p.z() *= 30.0;  // near a pole
    p.normalize();
    Eigen::Vector3d side(normal(rng), normal(rng), normal(rng));
    side = (side - side.dot(p) * p).normalized();
    const double angle = 0.03 * std::abs(normal(rng)) / 2.0;
    const Eigen::Vector3d q = std::cos(angle) * p + std::sin(angle) * side;
    internal::LatLonFix near;
    near.p = p;
    near.axis_distance = std::hypot(p.x(), p.y());
    near.lat_rad = std::atan2(p.z(), near.axis_distance);
    near.lon_rad = std::atan2(p.y(), p.x()) + 2.0 * kPi * (k % 3 - 1);
    internal::LatLonFix out;
    if (!internal::LatLonFixFrom(near, q, &out)) {
      ++refused;
      // Refused only for a large increment in latitude or longitude.
      const double dlon =
          std::abs(wrap(std::atan2(q.y(), q.x()) - std::atan2(p.y(), p.x())));
      const double dlat =
          std::abs(std::atan2(q.z(), std::hypot(q.x(), q.y())) - near.lat_rad);
      EXPECT_GT(std::max(dlon, dlat), std::atan(0.02) - 1e-12) << k;
      continue;
    }
    ++taken;
    EXPECT_EQ(out.p, q);
    EXPECT_NEAR(out.axis_distance, std::hypot(q.x(), q.y()), 2.3e-16);
    worst = std::max(
        worst,
        std::abs(out.lat_rad - std::atan2(q.z(), std::hypot(q.x(), q.y()))));
    worst =
        std::max(worst, std::abs(wrap(out.lon_rad - std::atan2(q.y(), q.x()))));
    // The longitude is carried from the fix's, not wrapped.
    EXPECT_LT(std::abs(out.lon_rad - near.lon_rad), std::atan(0.02) + 1e-12);
  }
  EXPECT_LT(worst, 4e-15);
  EXPECT_GT(taken, 10000);
  EXPECT_GT(refused, 500);
  // On the polar axis there is no longitude.
  internal::LatLonFix pole;
  pole.p = Eigen::Vector3d(0.0, 0.0, 1.0);
  pole.lat_rad = kPi / 2;
  internal::LatLonFix out;
  EXPECT_FALSE(internal::LatLonFixFrom(
      pole, Eigen::Vector3d(0.001, 0.0, 1.0).normalized(), &out));
}

// The jumps past failing block bounds, the refinement's series and the
// latitudes and longitudes from a nearby sample's change which work is
// done, not which samples can win: on 4500 random rays, with
// the default steps and coarser ones (more jumps across fewer samples, and
// refinement offsets up to 0.02 rad), the search gives what the search
// with std::cos / std::sin at every sample and no jumps gives, to 1e-12 rad.
TEST(LimbTopography, JumpingSearchMatchesTheSampleTrigSearch) {
  const std::shared_ptr<const LunarDem> dem = NavigationShapeModel();
  LimbTerrainFrame terrain;
  terrain.dem = dem.get();
  std::mt19937_64 rng(20261223);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const double step_rad : {0.003, 0.001, 0.02}) {
    LimbTopographyOptions options;
    options.step_rad = step_rad;
    options.fine_step_rad = std::min(options.fine_step_rad, step_rad);
    double worst_rad = 0.0, largest_excess_rad = 0.0;
    for (int trial = 0; trial < 1500; ++trial) {
      terrain.moon_fixed_from_cam = SomeRotation(
          2.0 * kPi * unit(rng), kPi * unit(rng), 2.0 * kPi * unit(rng));
      const Eigen::Vector3d m(2000.0 * (unit(rng) - 0.5),
                              2000.0 * (unit(rng) - 0.5),
                              30000.0 + 60000.0 * unit(rng));
      const Eigen::Vector3d e = m.normalized();
      const Eigen::Vector3d x = e.unitOrthogonal();
      const Eigen::Vector3d y = e.cross(x);
      const double th = 2.0 * kPi * unit(rng);
      const Eigen::Vector3d t = std::cos(th) * x + std::sin(th) * y;
      // The sphere's radius from the map's lowest to above its highest,
      // so that the tangent point starts low, high or above all terrain.
      const double radius_km =
          dem->MinRadiusKm() +
          (dem->MaxRadiusKm() + 2.0 - dem->MinRadiusKm()) * unit(rng);
      const double fast =
          SilhouetteExcessRad(terrain, m, t, radius_km, options);
      const double direct =
          SilhouetteExcessBySampleTrig(terrain, m, t, radius_km, options);
      worst_rad = std::max(worst_rad, std::abs(fast - direct));
      largest_excess_rad = std::max(largest_excess_rad, std::abs(direct));
    }
    EXPECT_LT(worst_rad, 1e-12) << "step " << step_rad;
    EXPECT_GT(largest_excess_rad, 1e-5) << "step " << step_rad;
  }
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

// Points in distorted pixels on the terrain silhouette (found by ray
// marching, independent of the search) of a camera with the default lens's
// distortion: moved onto the sphere's limb, each lies where the sphere's
// tangent ray in its plane through the Moon's centre projects, to the
// search's resolution (0.15 km, about 0.01 px at 52,000 km).
TEST(TerrainPoints, PointsMoveOntoTheSphereLimbInDistortedPixels) {
  const std::shared_ptr<const LunarDem> dem = NavigationShapeModel();
  LimbTerrainFrame terrain;
  terrain.dem = dem.get();
  terrain.moon_fixed_from_cam = SomeRotation(1.9, 0.6, 2.4);
  CameraModel camera;
  camera.fx_px = 2903.7;
  camera.fy_px = 2903.7;
  camera.k1 = -0.12;
  camera.k2 = 0.05;
  camera.k3 = -0.02;
  // The Moon off the boresight, where the distortion is a few pixels.
  const Eigen::Vector3d m(-6200.0, 4100.0, 52000.0);
  const double rho = m.norm();
  const Eigen::Vector3d e = m / rho;
  const Eigen::Vector3d x = e.unitOrthogonal();
  const Eigen::Vector3d y = e.cross(x);
  const double beta0 = std::asin(kRadiusKm / rho);
  std::vector<Eigen::Vector2d> points, expected;
  for (int k = 0; k < 40; ++k) {
    const double th = -60.0 * kPi / 180.0 + (120.0 * kPi / 180.0) * k / 39;
    const Eigen::Vector3d t = std::cos(th) * x + std::sin(th) * y;
    const double beta = SilhouetteByRayMarching(terrain, m, t);
    points.push_back(*camera.Project(std::cos(beta) * e + std::sin(beta) * t));
    expected.push_back(
        *camera.Project(std::cos(beta0) * e + std::sin(beta0) * t));
  }
  const TerrainPointsResult moved =
      MovePointsOntoSphereLimb(camera, points, m, kRadiusKm, terrain);
  ASSERT_TRUE(moved.applied);
  ASSERT_EQ(moved.points_px.size(), points.size());
  double worst_px = 0.0, largest_terrain_px = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    worst_px = std::max(worst_px, (moved.points_px[i] - expected[i]).norm());
    largest_terrain_px =
        std::max(largest_terrain_px, (points[i] - expected[i]).norm());
  }
  EXPECT_LT(worst_px, 0.02);
  // The terrain moved the silhouette by far more than that.
  EXPECT_GT(largest_terrain_px, 0.2);
  EXPECT_NEAR(moved.max_shift_px, largest_terrain_px, 0.02);
  // An unusable first estimate leaves the points as they are.
  const TerrainPointsResult unmoved = MovePointsOntoSphereLimb(
      camera, points, Eigen::Vector3d(0.0, 0.0, 1000.0), kRadiusKm, terrain);
  EXPECT_FALSE(unmoved.applied);
  EXPECT_EQ(unmoved.points_px, points);
}

TEST(LimbTopography, UnusableFirstEstimateLeavesTheRays) {
  const std::shared_ptr<const LunarDem> dem = NavigationShapeModel();
  LimbTerrainFrame terrain;
  terrain.dem = dem.get();
  const std::vector<Eigen::Vector3d> rays = {Eigen::Vector3d(0.01, 0, 1)};
  LimbTopographyStats stats;
  const auto out = RemoveLimbTopography(
      rays, Eigen::Vector3d(0, 0, 1000.0), kRadiusKm, terrain, {}, 1.0, &stats);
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

TEST(LimbExcessProfile, InterpolatesLinearlyAcrossPlusMinusPi) {
  // Samples of excess = 1e-4 * sin(phi) every 0.02 rad on an arc that
  // crosses phi = +-pi; the linear interpolation error of a sine with
  // spacing h is at most amplitude * h^2 / 8.
  LimbExcessProfile profile;
  auto t_at = [](double phi) {
    return Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0);
  };
  for (double phi = 2.6; phi < 3.7; phi += 0.02) {
    profile.Add(t_at(phi), 1e-4 * std::sin(phi));
  }
  profile.Finish();
  const double bound = 1e-4 * 0.02 * 0.02 / 8.0 + 1e-15;
  for (double phi = 2.61; phi < 3.68; phi += 0.013) {
    const double got = profile.ExcessRadAt(t_at(phi), 0.05);
    ASSERT_TRUE(std::isfinite(got)) << phi;
    EXPECT_NEAR(got, 1e-4 * std::sin(phi), bound) << phi;
  }
  // Just past the ends: the nearer sample; far from every sample: none.
  EXPECT_NEAR(
      profile.ExcessRadAt(t_at(2.58), 0.05), 1e-4 * std::sin(2.6), 1e-15);
  EXPECT_TRUE(std::isnan(profile.ExcessRadAt(t_at(0.0), 0.05)));
  LimbExcessProfile one;
  one.Add(t_at(1.0), 1e-4);
  one.Finish();
  EXPECT_TRUE(std::isnan(one.ExcessRadAt(t_at(1.0), 0.05)));
}

TEST(LimbExcessProfile, ReusedProfileMatchesTheSearch) {
  // The excess recorded on one geometry, reused on a geometry rotated by
  // 100 arcsec (Table 1's misalignment) with a first estimate moved by
  // 20 km, against a fresh search on that geometry.
  const std::shared_ptr<const LunarDem> dem = NavigationShapeModel();
  const Eigen::Vector3d m(900.0, 400.0, 58000.0);
  const Eigen::Vector3d e = m.normalized();
  const Eigen::Vector3d x = e.unitOrthogonal();
  const Eigen::Vector3d y = e.cross(x);
  std::vector<Eigen::Vector3d> rays;
  const double beta0 = std::asin(kRadiusKm / m.norm());
  for (int k = 0; k < 90; ++k) {
    const double th = -1.2 + 2.4 * k / 89;
    const Eigen::Vector3d t = std::cos(th) * x + std::sin(th) * y;
    rays.push_back(std::cos(beta0) * e + std::sin(beta0) * t);
  }
  LimbTerrainFrame terrain;
  terrain.dem = dem.get();
  terrain.moon_fixed_from_cam = SomeRotation(0.8, 0.5, 2.0);
  LimbExcessProfile recorded;
  terrain.record = &recorded;
  RemoveLimbTopography(rays, m, kRadiusKm, terrain, {}, 1.0, nullptr);
  recorded.Finish();
  ASSERT_EQ(recorded.size(), 90);

  const double rot_rad = 100.0 / 206264.806;
  LimbTerrainFrame moved = terrain;
  moved.record = nullptr;
  moved.moon_fixed_from_cam =
      terrain.moon_fixed_from_cam *
      Eigen::AngleAxisd(rot_rad, Eigen::Vector3d(1, 2, 3).normalized())
          .toRotationMatrix();
  const Eigen::Vector3d m2 = m + Eigen::Vector3d(0.0, 0.0, 20.0);
  const auto searched =
      RemoveLimbTopography(rays, m2, kRadiusKm, moved, {}, 1.0, nullptr);
  moved.profile = &recorded;
  const auto reused =
      RemoveLimbTopography(rays, m2, kRadiusKm, moved, {}, 1.0, nullptr);
  double worst_km = 0.0, largest_km = 0.0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const double shift = std::acos(std::min(1.0, searched[i].dot(rays[i])));
    const double diff = std::acos(std::min(1.0, searched[i].dot(reused[i])));
    worst_km = std::max(worst_km, diff * m.norm());
    largest_km = std::max(largest_km, shift * m.norm());
  }
  // The correction itself is km (8.4 km at most here); the reuse changes
  // it by 0.10 km at most, within the search's 0.15 km agreement with ray
  // marching (SilhouetteMatchesRayMarching).
  EXPECT_GT(largest_km, 1.0);
  EXPECT_LT(worst_km, 0.15);
}

}  // namespace
}  // namespace limbnav
