// Ray-cast image of the sunlit Moon in expected photo-electrons per pixel
// (noise-free, no PSF: the sensor model adds those).
//
// For each sample position (u, v) on the detector the ray of the TRUE camera
// (CameraModel::PixelToRay, distortion included, so the image is distorted)
// is intersected with the Moon's shape, either a sphere or the LOLA LDEM_4
// radius map (LunarDem). At the first intersection the surface normal n, the
// direction to the Sun s and to the camera v give mu0 = n.s, mu = n.v and the
// phase angle alpha = acos(s.v); the radiance is
//   L = I/F(mu0, mu, alpha) * E_sun(1 au) (1 au / d_sun)^2 / pi
// (photometry.h) and the pixel value is the pixel-averaged L times
// Radiometry::ElectronsPerRadiance (radiometry.h, pinhole pixel solid angle).
//
// Sampling. Rays are cast at every pixel corner of the Moon's bounding box
// (the projected bounding sphere plus 2 px). A pixel whose four corners all
// miss and whose corner rays pass clear of the shell [R_min, R_max] is empty;
// one whose corners all hit, clear of the shell, with corner radiances within
// shading_tolerance of the frame's reference radiance is integrated with the
// 5-point rule (2/3 centre + 1/3 mean of the corners, exact for quadratic
// radiance); other lit pixels clear of the shell (terminator, shadow edges,
// rough terrain) are averaged over M x M stratified samples. Pixels whose
// corner rays reach the shell (the limb band) first get a 2 x 2 look when
// their corners agree (kept, 8/9 of its mean + 1/9 of the corners', if it
// agrees too); otherwise an N/2 x N/2 grid whose cells are split into the
// 2 x 2 samples of the N x N grid wherever the hit/miss flag changes between
// neighbouring cells (or between a corner cell and its pixel corner): N x N
// resolution along the silhouette. Sub-pixel rays interpolate the corner
// rays bilinearly in ideal normalised coordinates (error < 1e-6 px for the
// distortions of a star-tracker lens).
//
// DEM intersection. The ray is clipped to the bounding sphere R_max (and
// ends at the inscribed sphere R_min, where it must have met the surface).
// At probe points the DEM's block maxima (LunarDem::ProbeAt) bound the
// surface within a safe distance: the ray jumps ahead until it has either
// travelled that distance or descended to the bound's radius. Elsewhere it
// advances march_step_posts DEM post spacings of horizontal travel, or
// further where its clearance h = |p| - R_dem(p) allows given the block's
// slope bound. A change of sign of h, or a parabola through three samples
// whose minimum dips below zero (a thin peak between samples), is refined by
// false position to 50 m (the hit point only feeds the normal; hit or miss is
// the sign of h). Normals come from the DEM gradient (central differences
// over +-1 post, LunarDem::SurfaceAt). With cast_shadows, a secondary ray
// towards the Sun (parallel rays; the 0.5 deg solar disk and penumbrae are
// ignored) marks cast shadows; it is not marched where the Sun stands
// higher than any slope it could meet (LunarDem::RayCertainlyEscapes).
//
// Sub-post roughness (options.roughness, render/roughness.h). The surface
// radius becomes R_dem(u) + r(u) with |r| <= A = SubPostRoughness::BoundKm:
// the bounding and inscribed spheres become R_max + A and R_min - A, the
// block maxima grow by A, and wherever the DEM clearance h_dem exceeds A
// the ray may step as far as the bound surface R_dem + A allows (the
// clearance h_dem - A with the DEM's slope bound). Within A of the DEM it
// evaluates r and advances min_wavelength / 4 of horizontal travel, so the
// parabola test sees every bump of the band; hits are refined to 5 m. The
// normal tilts by the tangential gradient of r. Shadow rays use the same
// march, but the DEM-only escape test still skips them where the Sun
// stands higher than every DEM slope (roughness shadows there are missed).
#ifndef LIMBNAV_RENDER_MOON_RENDERER_H_
#define LIMBNAV_RENDER_MOON_RENDERER_H_

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "limbnav/camera/camera_model.h"
#include "limbnav/moon/dem.h"
#include "limbnav/moon/photometry.h"
#include "limbnav/render/radiometry.h"
#include "limbnav/render/roughness.h"

namespace limbnav {

enum class MoonShapeModel { kSphere, kLolaDem };

// "sphere", "lola_dem"; Parse throws limbnav::Error listing the names.
const char* MoonShapeModelName(MoonShapeModel shape);
MoonShapeModel ParseMoonShapeModel(const char* name);

// The IAU mean radius of the Moon (Archinal et al. 2011), also the
// reference radius of the LOLA maps [km].
inline constexpr double kMoonMeanRadiusKm = 1737.4;

// Geometry of one frame.
struct MoonScene {
  Eigen::Vector3d moon_in_cam_km = Eigen::Vector3d(0, 0, 50000);  // [km]
  // Rotation mapping Moon body-fixed vectors into the camera frame.
  Eigen::Matrix3d cam_from_body = Eigen::Matrix3d::Identity();
  // Unit vector from the Moon's centre towards the Sun, camera frame.
  Eigen::Vector3d moon_to_sun_in_cam = Eigen::Vector3d(0, 0, -1);
  double sun_moon_distance_km = 149597870.7;  // [km]

  // From J2000 quantities: camera attitude, Moon orientation
  // (MoonBodyFromJ2000), Moon centre minus camera position, and Sun minus
  // Moon centre, all J2000 [km].
  static MoonScene FromJ2000(const Eigen::Matrix3d& cam_from_j2000,
                             const Eigen::Matrix3d& body_from_j2000,
                             const Eigen::Vector3d& moon_from_cam_j2000_km,
                             const Eigen::Vector3d& sun_from_moon_j2000_km);
  // Throws limbnav::Error if a field is not finite, the rotation is not
  // orthonormal, or the Sun direction/distance is not usable.
  void Check() const;
};

struct MoonRenderOptions {
  MoonShapeModel shape = MoonShapeModel::kSphere;
  // Radius of the spherical shape [km].
  double sphere_radius_km = kMoonMeanRadiusKm;
  // Reflectance model and albedo.
  PhotometryOptions photometry;
  // N of the N x N stratified samples on limb pixels [-] (for even N the
  // N/2 x N/2 cells are split into 4 only where the silhouette passes).
  int boundary_samples_per_axis = 8;
  // M of the M x M samples on lit pixels whose corner radiances spread by
  // more than shading_tolerance (terminator, shadow edges, rough terrain).
  int shading_samples_per_axis = 3;
  // Corner radiance spread, relative to the frame's reference radiance
  // (I/F at mu0 = mu = 1), above which a lit pixel is supersampled [-].
  double shading_tolerance = 0.25;
  // DEM only: trace shadow rays towards the Sun.
  bool cast_shadows = true;
  // DEM only: march step as horizontal travel in DEM post spacings [-].
  double march_step_posts = 0.5;
  // Worker threads (rows are independent; the image does not depend on it).
  int threads = 1;
  // DEM only: sub-post roughness added to the LDEM radius (render/
  // roughness.h), the world's alone. Off: bit-identical to no roughness.
  RoughnessOptions roughness;
  // Keep one RoughnessCache of lattice gradients per image row (images are
  // bit-identical either way; off gives the uncached cost, for benchmarks).
  bool roughness_cache = true;
  void Check() const;
};

enum class MoonRenderStatus {
  kOk,                // some of the Moon is in the image
  kBehindCamera,      // the whole Moon is behind the image plane
  kOutsideFov,        // in front of the camera but no pixel sees it
  kCameraInsideMoon,  // the camera is inside the Moon's bounding sphere
};
const char* MoonRenderStatusName(MoonRenderStatus status);

struct MoonRenderSummary {
  MoonRenderStatus status = MoonRenderStatus::kOk;
  // Pixel box cast (inclusive; empty when nothing was cast).
  int box_u0 = 0, box_v0 = 0, box_u1 = -1, box_v1 = -1;
  int64_t corner_rays = 0;       // rays cast at pixel corners
  int64_t pixels_cast = 0;       // pixels given a non-trivial value
  int64_t boundary_pixels = 0;   // pixels supersampled N x N
  int64_t samples = 0;           // all primary rays cast
  int64_t hits = 0;              // primary rays that met the Moon
  int64_t dem_lookups = 0;       // DEM evaluations (a machine-independent
                                 // measure of the work)
  double max_electrons = 0.0;    // brightest pixel [e-]
  double total_electrons = 0.0;  // sum over the image [e-]
  double phase_deg = 0.0;        // Sun-Moon-camera angle at the centre [deg]
  double elapsed_ms = 0.0;       // wall time of Render (diagnostic only)
  double cpu_ms = 0.0;           // process CPU time of Render (diagnostic)
};

class MoonRenderer {
 public:
  // dem is required for MoonShapeModel::kLolaDem. Precomputes the ray of
  // every pixel corner (one Newton undistortion each). Throws limbnav::Error
  // for invalid camera, radiometry or options.
  MoonRenderer(const CameraModel& camera,
               const Radiometry& radiometry,
               const MoonRenderOptions& options,
               std::shared_ptr<const LunarDem> dem = nullptr);

  // Renders into *electrons (resized to height x width, CV_64FC1; all zero
  // unless the status is kOk).
  MoonRenderSummary Render(const MoonScene& scene, cv::Mat* electrons) const;

  // Radius of the shape's bounding sphere [km] (with the roughness bound).
  double BoundingRadiusKm() const;
  // Radius of the world's surface [km] in the body-fixed direction of p
  // (DEM plus roughness; the sphere's radius for kSphere).
  double SurfaceRadiusKm(const Eigen::Vector3d& p_in_body) const;
  // First intersection of the body-fixed ray o + t d (d unit, o outside the
  // bounding sphere) with the surface, by the renderer's own march: returns
  // false for a miss. For tests of the march against a brute-force search.
  bool IntersectBody(const Eigen::Vector3d& o,
                     const Eigen::Vector3d& d,
                     double* t_hit) const;
  const CameraModel& camera() const { return camera_; }
  const MoonRenderOptions& options() const { return options_; }

 private:
  struct Frame;
  struct Sample {
    double radiance = 0.0;  // [W m^-2 sr^-1]
    double r_ca_km = 0.0;   // closest approach of the ray to the centre
    bool hit = false;
    int lookups = 0;  // DEM evaluations spent
  };
  // cache: the caller's roughness cache (nullptr without roughness or
  // without a cache; results do not depend on it).
  Sample CastRay(const Frame& frame,
                 const Eigen::Vector2d& xy,
                 RoughnessCache* cache) const;
  bool MarchDem(const Eigen::Vector3d& o,
                const Eigen::Vector3d& d,
                double t_begin,
                double t_end,
                bool end_is_inside,
                double* t_hit,
                int* lookups,
                RoughnessCache* cache) const;
  double Height(const Eigen::Vector3d& p, RoughnessCache* cache) const;
  // A roughness cache for one thread's sequence of rays (empty without
  // roughness).
  std::unique_ptr<RoughnessCache> NewCache() const;

  CameraModel camera_;
  Radiometry radiometry_;
  MoonRenderOptions options_;
  std::shared_ptr<const LunarDem> dem_;
  std::unique_ptr<const SubPostRoughness> roughness_;  // null when off
  Photometry photometry_;
  double electrons_per_radiance_ = 0.0;
  // Ideal normalised coordinates of the pixel corners: corner (i, j) at
  // pixel (i - 0.5, j - 0.5), stored at j * (width + 1) + i; NaN where
  // undistortion fails.
  std::vector<Eigen::Vector2d> corner_xy_;
};

}  // namespace limbnav

#endif  // LIMBNAV_RENDER_MOON_RENDERER_H_
