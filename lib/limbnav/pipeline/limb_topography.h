// Limb topography: the lunar silhouette is not the limb of the reference
// sphere. Seen from a camera, the lit limb in each direction is the terrain
// point whose line of sight passes farthest from the Moon's centre, i.e. the
// highest terrain near the grazing line, not the sphere's tangent point. At
// 45,000-72,000 km one pixel spans 15-25 km, and LOLA's limb profile moves
// by several km along the arc, so a sphere fit sees +-0.3 px of structure
// that does not average out (docs/process.md). With a shape model of the
// Moon (the LOLA map, datasets/moon) the chain predicts that silhouette and
// moves each measured limb ray onto the reference sphere's limb before
// Christian-Robinson (the construction below is our own).
//
// Geometry, all in the camera frame. m = moon_in_cam (a first estimate),
// rho = |m|, e = m / rho. A limb ray s and e span a plane through the camera
// and the Moon's centre; t is the unit vector of that plane orthogonal to e,
// on the side of s. Terrain points of that plane are
//   q(psi) = m + r(u) u,  u(psi) = cos(psi) t - sin(psi) e,
// r(u) the DEM radius in the Moon-fixed direction moon_fixed_from_cam u.
// Seen from the camera, q is at the angle beta(q) = atan2(q.t, q.e) from e;
// the silhouette angle is beta_t = max over psi of beta(q(psi)), searched
// around the sphere's tangent point psi = beta_0 = asin(R / rho). A point of
// radius r at psi stands out of the line at angle beta iff
// r cos(psi - beta) > rho sin(beta) (its signed distance from the line, in
// the plane), so the search goes outwards from psi = beta_0 on both sides
// until R_max, the map's highest radius, fails that test for the best line
// so far, skipping samples whose map block bound (LunarDem::
// LocalMaxRadiusKm) fails it, and jumping, when the samples recede from the
// best line, past the whole reach of a block bound (4 x 4 or 16 x 16 posts)
// that fails it; the coarse search (step_rad) is followed by a
// golden-section refinement of the best sample to fine_step_rad. Each
// sample finds its latitude and longitude from the previous sample's (or,
// in the refinement, the best sample's) by the small angle between them
// (internal::LatLonFixFrom), a full conversion only where that angle is
// large (after a jump, near the poles). The
// correction rotates s in its plane by beta_0 - beta_t:
//   s' = cos(gamma + beta_0 - beta_t) e + sin(gamma + beta_0 - beta_t) t,
//   gamma = angle(s, e),
// so a ray on the terrain silhouette becomes a ray tangent to the sphere of
// radius R (the one Christian-Robinson assumes). An error d rho in the
// first estimate changes beta_0 - beta_t by a relative d rho / rho only
// (about 1e-3 here), so one correction and one re-estimation suffice.
//
// The correction uses a shape model, the Moon's IAU orientation and the
// attitude knowledge, never the truth. In the simulation the model is the
// very map the renderer used, so the result is an upper bound on what a
// real map (LOLA's own errors are metres) would give; terrain finer than
// the map's 7.6 km posts is absent from both. Cast shadows are ignored: a
// test that skipped silhouette candidates in the terrain's shadow (a march
// towards the Sun) changed no estimate of the 40-frame sample of
// docs/process.md (the lit limb is seen at incidences under about 80 deg).
#ifndef LIMBNAV_PIPELINE_LIMB_TOPOGRAPHY_H_
#define LIMBNAV_PIPELINE_LIMB_TOPOGRAPHY_H_

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <vector>

#include "limbnav/moon/dem.h"

namespace limbnav {

struct LimbTopographyOptions {
  // Coarse step of the search [rad]; the map's posts are 0.0044 rad apart.
  double step_rad = 0.003;
  // Width to which the golden-section refinement of the best coarse
  // sample (+-step_rad) is carried [rad].
  double fine_step_rad = 0.0002;

  // Throws limbnav::Error naming the field.
  void Check() const;
};

// The silhouette excess beta_t - beta_0 sampled along one frame's limb, by
// the position angle of t in the camera's x-y plane, phi = atan2(t_y, t_x).
// A Monte Carlo run re-estimates the same limb points with a camera and an
// attitude perturbed by arcseconds to an arcminute; the limb then moves by
// under a kilometre along the Moon's surface, a tenth of the map's 7.6 km
// posts, so the excess found once with the unperturbed geometry can be
// interpolated instead of searched again (docs/mc.md measures the effect).
class LimbExcessProfile {
 public:
  void Add(const Eigen::Vector3d& t_cam, double excess_rad);
  // Sorts the samples by phi; call once after the last Add.
  void Finish();
  // The excess at t_cam, linear in phi between the two nearest samples
  // (across +-pi); NaN when there are fewer than two samples or the nearer
  // one is more than max_gap_rad away.
  double ExcessRadAt(const Eigen::Vector3d& t_cam, double max_gap_rad) const;
  int size() const { return static_cast<int>(samples_.size()); }

 private:
  std::vector<std::pair<double, double>> samples_;  // (phi, excess) [rad]
};

// The shape model and the Moon's orientation for one frame.
struct LimbTerrainFrame {
  const LunarDem* dem = nullptr;
  // Moon-fixed (the map's frame, render/moon_orientation.h) from camera.
  Eigen::Matrix3d moon_fixed_from_cam = Eigen::Matrix3d::Identity();
  // When set, each ray's excess is interpolated from it (max gap
  // profile_max_gap_rad) and searched only where it has no sample near.
  const LimbExcessProfile* profile = nullptr;
  // 0.02 rad is about 2 px of arc at the shortest range; a run moves a
  // point by under 0.006 rad of position angle (0.5 px of centre error).
  double profile_max_gap_rad = 0.02;
  // When set, every searched excess is added to it (not finished).
  LimbExcessProfile* record = nullptr;
};

// beta_t - beta_0 for the direction t_cam (unit, orthogonal to
// moon_in_cam): the terrain silhouette angle minus the sphere's, [rad];
// positive when the terrain stands out of the sphere of radius_km.
double SilhouetteExcessRad(const LimbTerrainFrame& terrain,
                           const Eigen::Vector3d& moon_in_cam_km,
                           const Eigen::Vector3d& t_cam,
                           double radius_km,
                           const LimbTopographyOptions& options);

namespace internal {
// sin(d) and cos(d) for |d| <= 0.1 (the search's offsets from a sample,
// at most step_rad < 0.1) to the rounding of the result, by their Taylor
// series.
void SinCosSmallAngle(double d, double* sin_d, double* cos_d);

// A direction (Moon-fixed) with its latitude and longitude [rad] as
// LunarDem::LatLonRad gives them, and its distance from the polar axis.
struct LatLonFix {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  double axis_distance = 0.0;  // hypot(p.x, p.y)
  double lat_rad = 0.0;
  double lon_rad = 0.0;  // carried, not wrapped to [-pi, pi]
};
// The fix of p by LunarDem::LatLonRad.
inline LatLonFix LatLonFixOf(const Eigen::Vector3d& p) {
  LatLonFix f;
  f.p = p;
  f.axis_distance = std::sqrt(p.x() * p.x() + p.y() * p.y());
  LunarDem::LatLonRad(p, &f.lat_rad, &f.lon_rad);
  return f;
}

// The fix of q from the fix of a nearby direction: the longitude moves by
// the angle between the two directions' projections on the equator,
// atan2(p x q . z, p_xy . q_xy), the latitude by the angle between their
// (axis distance, z) pairs, each atan2 as atan(z) by its series for
// |z| <= 0.02 (first omitted term under 2e-20 rad), so the result carries
// the near fix's error only (LatLonRad's, under 1e-11 rad). False (out
// untouched) when an increment is larger or a direction is on the axis.
// (Inline: the search calls it for each sample.)
inline bool LatLonFixFrom(const LatLonFix& near,
                          const Eigen::Vector3d& q,
                          LatLonFix* out) {
  constexpr double kMaxTan = 0.02;
  // atan z = z (1 - z^2/3 + z^4/5 - z^6/7 + z^8/9) + O(z^11).
  auto small_atan = [](double z) {
    const double z2 = z * z;
    return z * (1.0 + z2 * (-1.0 / 3 +
                            z2 * (1.0 / 5 + z2 * (-1.0 / 7 + z2 * (1.0 / 9)))));
  };
  const Eigen::Vector3d& p = near.p;
  const double lon_sin = p.x() * q.y() - p.y() * q.x();
  const double lon_cos = p.x() * q.x() + p.y() * q.y();
  if (!(lon_cos > 0.0) || !(std::abs(lon_sin) <= kMaxTan * lon_cos)) {
    return false;
  }
  const double axis_q = std::sqrt(q.x() * q.x() + q.y() * q.y());
  const double lat_sin = near.axis_distance * q.z() - p.z() * axis_q;
  const double lat_cos = near.axis_distance * axis_q + p.z() * q.z();
  if (!(lat_cos > 0.0) || !(std::abs(lat_sin) <= kMaxTan * lat_cos)) {
    return false;
  }
  out->p = q;
  out->axis_distance = axis_q;
  out->lon_rad = near.lon_rad + small_atan(lon_sin / lon_cos);
  out->lat_rad = near.lat_rad + small_atan(lat_sin / lat_cos);
  return true;
}
}  // namespace internal

struct LimbTopographyStats {
  // False when the first estimate is unusable (not finite, or within 1% of
  // the map's highest radius): the rays are then returned unchanged.
  bool applied = false;
  // Mean and rms of beta_t - beta_0 over the rays, in pixels at the focal
  // length given to RemoveLimbTopography (focal_px * angle).
  double mean_excess_px = 0.0;
  double rms_excess_px = 0.0;
};

// Rotates each unit ray (camera frame) by beta_0 - beta_t in its plane
// (header comment), with the first estimate moon_in_cam_km. Rays along e
// are left unchanged. focal_px only scales the statistics.
std::vector<Eigen::Vector3d> RemoveLimbTopography(
    const std::vector<Eigen::Vector3d>& rays_cam,
    const Eigen::Vector3d& moon_in_cam_km,
    double radius_km,
    const LimbTerrainFrame& terrain,
    const LimbTopographyOptions& options,
    double focal_px,
    LimbTopographyStats* stats);

}  // namespace limbnav

#endif  // LIMBNAV_PIPELINE_LIMB_TOPOGRAPHY_H_
