#include "limbnav/render/moon_renderer.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>

#include "limbnav/camera/limb.h"
#include "limbnav/util/error.h"
#include "limbnav/util/parallel.h"

namespace limbnav {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kBoxMarginPx = 2.0;
// Limb points sampled to bound the Moon's image.
constexpr int kBoundPoints = 256;
// Root refinement tolerance on h [km] (the hit point only feeds the normal
// and the shadow ray; hit or miss is decided by the sign of h).
constexpr double kRootToleranceKm = 0.05;
// Shadow rays start this far above the surface [km].
constexpr double kShadowLiftKm = 2e-3;

}  // namespace

const char* MoonShapeModelName(MoonShapeModel shape) {
  switch (shape) {
    case MoonShapeModel::kSphere:
      return "sphere";
    case MoonShapeModel::kLolaDem:
      return "lola_dem";
  }
  return "unknown";
}

MoonShapeModel ParseMoonShapeModel(const char* name) {
  if (std::strcmp(name, "sphere") == 0) return MoonShapeModel::kSphere;
  if (std::strcmp(name, "lola_dem") == 0) return MoonShapeModel::kLolaDem;
  ThrowError(std::string("render.shape: unknown Moon shape '") + name +
             "' (sphere, lola_dem)");
}

const char* MoonRenderStatusName(MoonRenderStatus status) {
  switch (status) {
    case MoonRenderStatus::kOk:
      return "ok";
    case MoonRenderStatus::kBehindCamera:
      return "behind_camera";
    case MoonRenderStatus::kOutsideFov:
      return "outside_fov";
    case MoonRenderStatus::kCameraInsideMoon:
      return "camera_inside_moon";
  }
  return "unknown";
}

MoonScene MoonScene::FromJ2000(const Eigen::Matrix3d& cam_from_j2000,
                               const Eigen::Matrix3d& body_from_j2000,
                               const Eigen::Vector3d& moon_from_cam_j2000_km,
                               const Eigen::Vector3d& sun_from_moon_j2000_km) {
  MoonScene scene;
  scene.moon_in_cam_km = cam_from_j2000 * moon_from_cam_j2000_km;
  scene.cam_from_body = cam_from_j2000 * body_from_j2000.transpose();
  scene.sun_moon_distance_km = sun_from_moon_j2000_km.norm();
  scene.moon_to_sun_in_cam =
      cam_from_j2000 * sun_from_moon_j2000_km.normalized();
  return scene;
}

void MoonScene::Check() const {
  LIMBNAV_REQUIRE(moon_in_cam_km.allFinite(),
                  "scene.moon_in_cam_km is not finite");
  LIMBNAV_REQUIRE(cam_from_body.allFinite() &&
                      (cam_from_body * cam_from_body.transpose() -
                       Eigen::Matrix3d::Identity())
                              .norm() < 1e-9 &&
                      cam_from_body.determinant() > 0.0,
                  "scene.cam_from_body is not a rotation matrix");
  LIMBNAV_REQUIRE(moon_to_sun_in_cam.allFinite() &&
                      std::abs(moon_to_sun_in_cam.norm() - 1.0) < 1e-9,
                  "scene.moon_to_sun_in_cam must be a unit vector");
  LIMBNAV_REQUIRE(
      std::isfinite(sun_moon_distance_km) && sun_moon_distance_km > 1e6,
      "scene.sun_moon_distance_km must be > 1e6 km (got "
          << sun_moon_distance_km << ")");
}

void MoonRenderOptions::Check() const {
  photometry.Check();
  LIMBNAV_REQUIRE(std::isfinite(sphere_radius_km) && sphere_radius_km > 0.0,
                  "render.sphere_radius_km must be positive (got "
                      << sphere_radius_km << ")");
  LIMBNAV_REQUIRE(
      boundary_samples_per_axis >= 1 && boundary_samples_per_axis <= 64,
      "render.boundary_samples_per_axis must be in [1, 64] (got "
          << boundary_samples_per_axis << ")");
  LIMBNAV_REQUIRE(
      shading_samples_per_axis >= 1 && shading_samples_per_axis <= 64,
      "render.shading_samples_per_axis must be in [1, 64] (got "
          << shading_samples_per_axis << ")");
  LIMBNAV_REQUIRE(std::isfinite(shading_tolerance) && shading_tolerance > 0.0,
                  "render.shading_tolerance must be positive (got "
                      << shading_tolerance << ")");
  LIMBNAV_REQUIRE(march_step_posts > 0.0 && march_step_posts <= 2.0,
                  "render.march_step_posts must be in (0, 2] (got "
                      << march_step_posts << ")");
  LIMBNAV_REQUIRE(threads >= 0,
                  "render.threads must be >= 0 (0 = all hardware threads)");
  if (roughness.enabled) {
    roughness.Check();
    LIMBNAV_REQUIRE(shape == MoonShapeModel::kLolaDem,
                    "render.roughness needs shape lola_dem");
  }
}

// Per-frame quantities shared by all rays.
struct MoonRenderer::Frame {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();  // Moon centre in cam [km]
  double c2 = 0.0;                              // |c|^2
  Eigen::Matrix3d body_from_cam = Eigen::Matrix3d::Identity();
  Eigen::Vector3d o_body = Eigen::Vector3d::Zero();  // camera in body [km]
  Eigen::Vector3d sun_cam = Eigen::Vector3d::Zero();
  Eigen::Vector3d sun_body = Eigen::Vector3d::Zero();
  double r_bound_km = 0.0;
  double r_inner_km = 0.0;
  double irradiance_w_m2 = 0.0;
};

MoonRenderer::MoonRenderer(const CameraModel& camera,
                           const Radiometry& radiometry,
                           const MoonRenderOptions& options,
                           std::shared_ptr<const LunarDem> dem)
    : camera_(camera),
      radiometry_(radiometry),
      options_(options),
      dem_(std::move(dem)),
      photometry_(options.photometry) {
  camera_.Check();
  radiometry_.Check();
  options_.Check();
  LIMBNAV_REQUIRE(options_.shape != MoonShapeModel::kLolaDem || dem_,
                  "render.shape = lola_dem needs a loaded LunarDem");
  if (options_.roughness.enabled) {
    roughness_ = std::make_unique<const SubPostRoughness>(options_.roughness);
  }
  electrons_per_radiance_ =
      radiometry_.ElectronsPerRadiance(camera_.fx_px, camera_.fy_px);
  const int w = camera_.width_px + 1;
  const int h = camera_.height_px + 1;
  corner_xy_.resize(static_cast<size_t>(w) * h);
  ParallelFor(h, options_.threads, [&](int j) {
    for (int i = 0; i < w; ++i) {
      const Eigen::Vector2d uv(i - 0.5, j - 0.5);
      const auto xy = camera_.Undistort(camera_.PixelToNormalized(uv));
      corner_xy_[static_cast<size_t>(j) * w + i] =
          xy ? *xy : Eigen::Vector2d(kNaN, kNaN);
    }
  });
}

double MoonRenderer::BoundingRadiusKm() const {
  if (options_.shape != MoonShapeModel::kLolaDem) {
    return options_.sphere_radius_km;
  }
  return roughness_ ? dem_->MaxRadiusKm() + roughness_->BoundKm()
                    : dem_->MaxRadiusKm();
}

double MoonRenderer::SurfaceRadiusKm(const Eigen::Vector3d& p) const {
  if (options_.shape != MoonShapeModel::kLolaDem) {
    return options_.sphere_radius_km;
  }
  const double r = dem_->RadiusKmAt(p);
  return roughness_ ? r + roughness_->HeightKm(p.normalized()) : r;
}

bool MoonRenderer::IntersectBody(const Eigen::Vector3d& o,
                                 const Eigen::Vector3d& d,
                                 double* t_hit) const {
  LIMBNAV_REQUIRE(options_.shape == MoonShapeModel::kLolaDem,
                  "IntersectBody needs shape lola_dem");
  const double rb = BoundingRadiusKm();
  const double ri = roughness_ ? dem_->MinRadiusKm() - roughness_->BoundKm()
                               : dem_->MinRadiusKm();
  const double b = -o.dot(d);
  const double q2 = std::max(o.squaredNorm() - b * b, 0.0);
  if (b <= 0.0 || q2 >= rb * rb) return false;
  const double t0 = b - std::sqrt(rb * rb - q2);
  const bool inside = q2 < ri * ri;
  const double t_end =
      inside ? b - std::sqrt(ri * ri - q2) : b + std::sqrt(rb * rb - q2);
  int lookups = 0;
  return MarchDem(o, d, t0, t_end, inside, t_hit, &lookups, nullptr);
}

double MoonRenderer::Height(const Eigen::Vector3d& p,
                            RoughnessCache* cache) const {
  if (roughness_) {
    // SurfaceRadiusKm(p), with the cache.
    return p.norm() -
           (dem_->RadiusKmAt(p) + roughness_->HeightKm(p.normalized(), cache));
  }
  return p.norm() - dem_->RadiusKmAt(p);
}

std::unique_ptr<RoughnessCache> MoonRenderer::NewCache() const {
  if (!roughness_ || !options_.roughness_cache) return nullptr;
  return std::make_unique<RoughnessCache>(*roughness_);
}

bool MoonRenderer::MarchDem(const Eigen::Vector3d& o,
                            const Eigen::Vector3d& d,
                            double t_begin,
                            double t_end,
                            bool end_is_inside,
                            double* t_hit,
                            int* lookups,
                            RoughnessCache* cache) const {
  const double step_h_km = options_.march_step_posts * dem_->PostSpacingKm();
  const double t_closest = -o.dot(d);
  const double closest2 =
      std::max(o.squaredNorm() - t_closest * t_closest, 0.0);
  auto h_at = [&](double t) {
    ++*lookups;
    return Height(o + t * d, cache);
  };
  // Sub-post roughness: its bound, the horizontal step within it, and the
  // root tolerance (header comment).
  const double rough_km = roughness_ ? roughness_->BoundKm() : 0.0;
  const double rough_step_h_km =
      roughness_ ? 0.25 * roughness_->options().min_wavelength_km : 0.0;
  const double root_tolerance_km = roughness_ ? 0.005 : kRootToleranceKm;
  // False position (Illinois) on a bracket with h(ta) > 0 >= h(tb); returns
  // a point within kRootToleranceKm of the surface (in h or along the ray).
  auto refine = [&](double ta, double ha, double tb, double hb) {
    int side = 0;
    for (int iteration = 0; iteration < 60; ++iteration) {
      if (tb - ta < root_tolerance_km) break;
      const double tm = tb - hb * (tb - ta) / (hb - ha);
      if (!(tm > ta && tm < tb)) break;
      const double hm = h_at(tm);
      if (std::abs(hm) < root_tolerance_km) return tm;
      if (hm > 0.0) {
        ta = tm;
        ha = hm;
        if (side == -1) hb *= 0.5;
        side = -1;
      } else {
        tb = tm;
        hb = hm;
        if (side == 1) ha *= 0.5;
        side = 1;
      }
    }
    return tb;
  };

  double t = t_begin;
  double t1 = kNaN, h1 = kNaN, t2 = kNaN, h2 = kNaN;  // last two samples
  int previous = 0;
  double next_check = t_begin;
  // Slope bound of the region around the last probe, valid until
  // slope_until (ray parameter).
  double slope = std::numeric_limits<double>::infinity();
  double slope_until = t_begin;
  const double arc_per_km = dem_->ReferenceRadiusKm() / dem_->MinRadiusKm();
  while (true) {
    const Eigen::Vector3d p = o + t * d;
    const double r = p.norm();
    double surface_km;
    if (t >= next_check && t < t_end) {
      // Probe: the radius here and the local bounds of the surface.
      double local_max[LunarDem::kBlockLevels];
      double safe_km[LunarDem::kBlockLevels];
      double slopes[LunarDem::kBlockLevels];
      surface_km = dem_->ProbeAt(p, local_max, safe_km, slopes);
      ++*lookups;
      if (roughness_) {
        for (double& m : local_max) m += rough_km;
      }
      slope = slopes[0];
      slope_until = t + safe_km[0];
      // The ray cannot meet the surface before it either travels safe_km or
      // descends to the local maximum radius (the first t at which
      // |o + t d| = local_max, from the closest-approach geometry).
      double t_safe = t;
      for (int level = 0; level < LunarDem::kBlockLevels; ++level) {
        if (!(safe_km[level] > 0.0) || !(r > local_max[level])) continue;
        const double m2 = local_max[level] * local_max[level];
        double t_reach = std::numeric_limits<double>::infinity();
        if (closest2 < m2) {
          // |o + t d| <= local_max on [t_closest - half, t_closest + half];
          // beyond it the ray is leaving and never comes back down.
          const double half = std::sqrt(m2 - closest2);
          if (t < t_closest - half) {
            t_reach = t_closest - half;
          } else if (t <= t_closest + half) {
            t_reach = t;  // already there (to rounding)
          }
        }
        t_safe = std::max(t_safe, std::min(t + safe_km[level], t_reach));
      }
      if (t_safe > t + 1e-9) {
        t = std::min(t_safe, t_end);
        previous = 0;
        next_check = t;
        if (t >= t_end && !end_is_inside) return false;
        continue;
      }
      next_check = t + std::max(0.5 * safe_km[0], 2.0 * step_h_km);
    } else {
      surface_km = dem_->RadiusKmAt(p);
      ++*lookups;
    }
    double h = r - surface_km;
    // With roughness: within its bound of the DEM the true clearance, above
    // it the clearance to the bound surface R_dem + A (positive).
    bool in_band = false;
    if (roughness_) {
      in_band = h <= rough_km;
      if (in_band) {
        h -= roughness_->HeightKm(p / r, cache);
      } else {
        h -= rough_km;
      }
    }
    if (t >= t_end && end_is_inside) h = std::min(h, 0.0);
    if (h <= 0.0) {
      *t_hit = previous == 0 ? t : refine(t1, h1, t, h);
      return true;
    }
    // A thin peak between samples: the parabola through the last three
    // samples has its minimum between them, below the surface.
    if (previous >= 2 && h1 < h2 && h1 < h) {
      const double a = t2, b = t1, c = t;
      const double fa = h2, fb = h1, fc = h;
      const double num =
          (b - a) * (b - a) * (fb - fc) - (b - c) * (b - c) * (fb - fa);
      const double den = (b - a) * (fb - fc) - (b - c) * (fb - fa);
      if (den != 0.0) {
        const double tv = b - 0.5 * num / den;
        if (tv > a && tv < c) {
          // Parabola value at the vertex (Lagrange form).
          const double pv = fa * (tv - b) * (tv - c) / ((a - b) * (a - c)) +
                            fb * (tv - a) * (tv - c) / ((b - a) * (b - c)) +
                            fc * (tv - a) * (tv - b) / ((c - a) * (c - b));
          if (pv < 0.0) {
            const double hv = h_at(tv);
            if (hv <= 0.0) {
              *t_hit = tv < b ? refine(a, fa, tv, hv) : refine(b, fb, tv, hv);
              return true;
            }
          }
        }
      }
    }
    if (t >= t_end) return false;
    t2 = t1;
    h2 = h1;
    t1 = t;
    h1 = h;
    ++previous;
    // Fine step: step_h_km of horizontal travel (1/horizontal <= 10).
    const double radial = d.dot(p) / r;
    const double horizontal2 = std::max(1.0 - radial * radial, 0.01);
    const double fine = step_h_km / std::sqrt(horizontal2);
    // Where the clearance h is large, a longer step is still safe: over a
    // length L the ray descends at most L max(0, -radial) (convexity) while
    // the surface under it rises at most L slope arc_per_km.
    const double descent = std::max(0.0, -radial) + slope * arc_per_km;
    double step = fine;
    if (roughness_) {
      const double fine_rough = rough_step_h_km / std::sqrt(horizontal2);
      if (in_band) {
        step = fine_rough;
      } else if (h > fine * descent) {
        step = std::max(fine, std::min(h / descent, slope_until - t));
      } else {
        // Could enter the band within a fine step: go no further than the
        // bound surface allows, and at least a roughness step.
        step = std::clamp(h / descent, fine_rough, fine);
      }
    } else if (h > fine * descent) {
      step = std::max(fine, std::min(h / descent, slope_until - t));
    }
    t = std::min(t + step, t_end);
  }
}

MoonRenderer::Sample MoonRenderer::CastRay(const Frame& f,
                                           const Eigen::Vector2d& xy,
                                           RoughnessCache* cache) const {
  Sample sample;
  if (!std::isfinite(xy.x()) || !std::isfinite(xy.y())) {
    sample.r_ca_km = std::numeric_limits<double>::infinity();
    return sample;
  }
  const Eigen::Vector3d d = Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
  const double b = d.dot(f.c);  // distance along the ray to closest approach
  const double q2 = b > 0.0 ? std::max(f.c2 - b * b, 0.0) : f.c2;
  sample.r_ca_km = std::sqrt(q2);
  const double rb2 = f.r_bound_km * f.r_bound_km;
  if (b <= 0.0 || q2 >= rb2) return sample;

  Eigen::Vector3d n, s, v;
  if (options_.shape == MoonShapeModel::kSphere) {
    const double t = b - std::sqrt(rb2 - q2);
    n = (t * d - f.c) / f.r_bound_km;
    s = f.sun_cam;
    v = -d;
  } else {
    const Eigen::Vector3d db = f.body_from_cam * d;
    const double t0 = b - std::sqrt(rb2 - q2);
    const double ri2 = f.r_inner_km * f.r_inner_km;
    const bool inside = q2 < ri2;
    const double t_end =
        inside ? b - std::sqrt(ri2 - q2) : b + std::sqrt(rb2 - q2);
    double t_hit;
    if (!MarchDem(
            f.o_body, db, t0, t_end, inside, &t_hit, &sample.lookups, cache)) {
      return sample;
    }
    const Eigen::Vector3d p = f.o_body + t_hit * db;
    double surface_km;
    LunarDem::GridPoint where;
    dem_->SurfaceAt(p, &surface_km, &n, &where);
    ++sample.lookups;
    if (roughness_) {
      // n ~ u - grad_s R: the DEM's normal scaled to a unit radial part,
      // less the tangential gradient of the roughness.
      const Eigen::Vector3d u = p.normalized();
      Eigen::Vector3d gradient;
      roughness_->HeightKm(u, &gradient, cache);
      gradient -= gradient.dot(u) * u;
      n = (n / n.dot(u) - gradient).normalized();
    }
    s = f.sun_body;
    v = -db;
    sample.hit = true;
    double mu0 = n.dot(s);
    if (mu0 > 0.0 && options_.cast_shadows) {
      // Shadow ray from just above the surface towards the Sun.
      const Eigen::Vector3d q = p + kShadowLiftKm * p.normalized();
      const double bs = -q.dot(s);
      const double qs2 = std::max(q.squaredNorm() - bs * bs, 0.0);
      const double t_out = bs + std::sqrt(std::max(rb2 - qs2, 0.0));
      const bool s_inside = bs > 0.0 && qs2 < ri2;
      const double s_end = s_inside ? bs - std::sqrt(ri2 - qs2) : t_out;
      const double t_start =
          std::min(0.25 * dem_->PostSpacingKm(), 0.5 * s_end);
      double t_shadow;
      if (s_end > t_start && !dem_->RayCertainlyEscapes(q, s, &where) &&
          MarchDem(q,
                   s,
                   t_start,
                   s_end,
                   s_inside,
                   &t_shadow,
                   &sample.lookups,
                   cache)) {
        mu0 = 0.0;
      }
    }
    if (!(mu0 > 0.0)) return sample;
    // A visible point seen with a smoothed normal facing slightly away is
    // still seen: clamp mu.
    const double mu = std::max(n.dot(v), 1e-3);
    const double i_over_f = photometry_.RadianceFactor(
        mu0, mu, std::acos(std::clamp(s.dot(v), -1.0, 1.0)));
    sample.radiance = RadianceFromRadianceFactor(i_over_f, f.irradiance_w_m2);
    return sample;
  }
  sample.hit = true;
  const double mu0 = n.dot(s);
  const double mu = std::max(n.dot(v), 1e-3);
  const double i_over_f = photometry_.RadianceFactor(
      mu0, mu, std::acos(std::clamp(s.dot(v), -1.0, 1.0)));
  sample.radiance = RadianceFromRadianceFactor(i_over_f, f.irradiance_w_m2);
  return sample;
}

MoonRenderSummary MoonRenderer::Render(const MoonScene& scene,
                                       cv::Mat* electrons) const {
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  scene.Check();
  const int width = camera_.width_px;
  const int height = camera_.height_px;
  electrons->create(height, width, CV_64FC1);
  electrons->setTo(0.0);
  MoonRenderSummary summary;
  auto finish = [&](MoonRenderStatus status) {
    summary.status = status;
    summary.elapsed_ms = std::chrono::duration<double, std::milli>(
                             std::chrono::steady_clock::now() - start)
                             .count();
    summary.cpu_ms =
        1e3 * static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    return summary;
  };

  Frame f;
  f.c = scene.moon_in_cam_km;
  f.c2 = f.c.squaredNorm();
  f.body_from_cam = scene.cam_from_body.transpose();
  f.o_body = -(f.body_from_cam * f.c);
  f.sun_cam = scene.moon_to_sun_in_cam;
  f.sun_body = f.body_from_cam * f.sun_cam;
  f.r_bound_km = BoundingRadiusKm();
  f.r_inner_km = options_.shape == MoonShapeModel::kLolaDem
                     ? dem_->MinRadiusKm()
                     : options_.sphere_radius_km;
  if (roughness_) f.r_inner_km -= roughness_->BoundKm();
  f.irradiance_w_m2 = SolarIrradianceAt(radiometry_.solar_irradiance_1au_w_m2,
                                        scene.sun_moon_distance_km);
  const double range_km = f.c.norm();
  summary.phase_deg =
      std::acos(std::clamp(-f.sun_cam.dot(f.c) / range_km, -1.0, 1.0)) * 180.0 /
      M_PI;
  if (range_km <= f.r_bound_km) {
    return finish(MoonRenderStatus::kCameraInsideMoon);
  }
  const double theta = std::asin(f.r_bound_km / range_km);
  const double gamma = std::acos(std::clamp(f.c.z() / range_km, -1.0, 1.0));
  if (gamma >= 0.5 * M_PI + theta) {
    return finish(MoonRenderStatus::kBehindCamera);
  }

  // Pixel box: the projected bounding sphere, or the whole detector when the
  // cone reaches beyond the region where the distortion model is monotonic.
  int u0 = 0, v0 = 0, u1 = width - 1, v1 = height - 1;
  {
    double r_valid2 = 0.0;
    for (const Eigen::Vector2d& uv :
         {Eigen::Vector2d(-0.5, -0.5),
          Eigen::Vector2d(width - 0.5, -0.5),
          Eigen::Vector2d(-0.5, height - 0.5),
          Eigen::Vector2d(width - 0.5, height - 0.5)}) {
      const auto xy = camera_.Undistort(camera_.PixelToNormalized(uv));
      if (xy) r_valid2 = std::max(r_valid2, xy->squaredNorm());
    }
    r_valid2 *= 1.1 * 1.1;
    bool bounded = gamma + theta < 0.5 * M_PI - 0.05;
    double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
    if (bounded) {
      for (const Eigen::Vector3d& ray :
           SphereLimbRays(f.c, f.r_bound_km, kBoundPoints)) {
        const Eigen::Vector2d xy(ray.x() / ray.z(), ray.y() / ray.z());
        if (xy.squaredNorm() > r_valid2) {
          bounded = false;
          break;
        }
        const Eigen::Vector2d uv =
            camera_.NormalizedToPixel(camera_.Distort(xy));
        umin = std::min(umin, uv.x());
        umax = std::max(umax, uv.x());
        vmin = std::min(vmin, uv.y());
        vmax = std::max(vmax, uv.y());
      }
    }
    if (bounded) {
      u0 = std::max(0, static_cast<int>(std::floor(umin - kBoxMarginPx)));
      v0 = std::max(0, static_cast<int>(std::floor(vmin - kBoxMarginPx)));
      u1 =
          std::min(width - 1, static_cast<int>(std::ceil(umax + kBoxMarginPx)));
      v1 = std::min(height - 1,
                    static_cast<int>(std::ceil(vmax + kBoxMarginPx)));
      if (u0 > u1 || v0 > v1) return finish(MoonRenderStatus::kOutsideFov);
    }
  }
  summary.box_u0 = u0;
  summary.box_v0 = v0;
  summary.box_u1 = u1;
  summary.box_v1 = v1;

  // Corner rays.
  const int nu = u1 - u0 + 1;
  const int nv = v1 - v0 + 1;
  const int cw = nu + 1;
  const int stride = width + 1;
  std::vector<Sample> corners(static_cast<size_t>(cw) * (nv + 1));
  std::vector<int64_t> corner_hits(nv + 1, 0);
  std::vector<int64_t> corner_lookups(nv + 1, 0);
  ParallelFor(nv + 1, options_.threads, [&](int j) {
    const std::unique_ptr<RoughnessCache> cache = NewCache();
    for (int i = 0; i < cw; ++i) {
      Sample& c = corners[static_cast<size_t>(j) * cw + i];
      c = CastRay(f,
                  corner_xy_[static_cast<size_t>(v0 + j) * stride + (u0 + i)],
                  cache.get());
      corner_hits[j] += c.hit;
      corner_lookups[j] += c.lookups;
    }
  });
  summary.corner_rays = static_cast<int64_t>(cw) * (nv + 1);
  for (int64_t hits : corner_hits) summary.hits += hits;
  for (int64_t lookups : corner_lookups) summary.dem_lookups += lookups;

  // Reference radiance of the frame (normal incidence and emission).
  const double reference_radiance = RadianceFromRadianceFactor(
      photometry_.RadianceFactor(1.0, 1.0, summary.phase_deg * M_PI / 180.0),
      f.irradiance_w_m2);
  const double spread_limit =
      options_.shading_tolerance * std::max(reference_radiance, 1e-300);
  const double footprint_km = range_km / std::min(camera_.fx_px, camera_.fy_px);
  const double band_lo = f.r_inner_km - 0.01 * footprint_km;
  const double band_hi = f.r_bound_km + 0.01 * footprint_km;
  const int n = options_.boundary_samples_per_axis;
  const int n_shade = options_.shading_samples_per_axis;

  struct RowStats {
    int64_t pixels = 0, boundary = 0, samples = 0, hits = 0, lookups = 0;
  };
  std::vector<RowStats> stats(nv);
  ParallelFor(nv, options_.threads, [&](int j) {
    RowStats& row = stats[j];
    const std::unique_ptr<RoughnessCache> cache = NewCache();
    double* out = electrons->ptr<double>(v0 + j);
    const size_t k00 = static_cast<size_t>(v0 + j) * stride + u0;
    for (int i = 0; i < nu; ++i) {
      const Sample* c00 = &corners[static_cast<size_t>(j) * cw + i];
      const Sample* c10 = c00 + 1;
      const Sample* c01 = c00 + cw;
      const Sample* c11 = c01 + 1;
      const Sample* cs[4] = {c00, c10, c01, c11};
      int hits = 0;
      double r_lo = 1e300, r_hi = -1e300, l_lo = 1e300, l_hi = -1e300,
             l_sum = 0.0;
      for (const Sample* c : cs) {
        hits += c->hit;
        r_lo = std::min(r_lo, c->r_ca_km);
        r_hi = std::max(r_hi, c->r_ca_km);
        l_lo = std::min(l_lo, c->radiance);
        l_hi = std::max(l_hi, c->radiance);
        l_sum += c->radiance;
      }
      const bool in_band = r_lo <= band_hi && r_hi >= band_lo;
      if (!in_band && hits == 0) continue;
      const Eigen::Vector2d& x00 = corner_xy_[k00 + i];
      const Eigen::Vector2d& x10 = corner_xy_[k00 + i + 1];
      const Eigen::Vector2d& x01 = corner_xy_[k00 + i + stride];
      const Eigen::Vector2d& x11 = corner_xy_[k00 + i + stride + 1];
      auto ray_at = [&](double a, double b) {
        return ((1 - a) * (1 - b)) * x00 + (a * (1 - b)) * x10 +
               ((1 - a) * b) * x01 + (a * b) * x11;
      };
      // Mean radiance over an m x m stratified grid.
      auto grid_mean = [&](int m) {
        double sum = 0.0;
        int grid_hits = 0;
        for (int b = 0; b < m; ++b) {
          for (int a = 0; a < m; ++a) {
            const Sample s =
                CastRay(f, ray_at((a + 0.5) / m, (b + 0.5) / m), cache.get());
            row.lookups += s.lookups;
            sum += s.radiance;
            grid_hits += s.hit;
          }
        }
        row.samples += static_cast<int64_t>(m) * m;
        row.hits += grid_hits;
        return sum / (m * m);
      };
      double radiance;
      if (!in_band && hits == 4 && l_hi - l_lo <= spread_limit) {
        // Smooth interior: 5-point rule.
        const Sample centre = CastRay(f, ray_at(0.5, 0.5), cache.get());
        row.lookups += centre.lookups;
        ++row.samples;
        row.hits += centre.hit;
        radiance = (2.0 / 3.0) * centre.radiance + (1.0 / 12.0) * l_sum;
      } else if (!in_band && hits == 4) {
        // Terminator, shadow edge or rough terrain.
        ++row.boundary;
        radiance = grid_mean(n_shade);
      } else if (n % 2 != 0) {
        ++row.boundary;
        radiance = grid_mean(n);
      } else {
        // Near the limb: an (n/2 x n/2) grid whose cells are split into
        // 2 x 2 samples of the n x n grid wherever a cell's sample disagrees
        // about hitting the Moon with a neighbouring cell's sample or, for a
        // cell in a corner of the pixel, with that pixel corner.
        ++row.boundary;
        const int m = n / 2;
        if ((hits == 0 || hits == 4) && m >= 4) {
          // Corners agree (a pixel of the shell band off the silhouette):
          // a 2 x 2 look first; if it agrees too, 8/9 of its mean plus 1/9
          // of the corners' (exact for quadratic radiance).
          double sum2 = 0.0;
          int hits2 = 0;
          for (int b = 0; b < 2; ++b) {
            for (int a = 0; a < 2; ++a) {
              const Sample s = CastRay(
                  f, ray_at(0.25 + 0.5 * a, 0.25 + 0.5 * b), cache.get());
              row.lookups += s.lookups;
              row.hits += s.hit;
              sum2 += s.radiance;
              hits2 += s.hit;
            }
          }
          row.samples += 4;
          if (hits2 == hits) {
            ++row.pixels;
            out[u0 + i] = ((8.0 / 9.0) * 0.25 * sum2 + (1.0 / 36.0) * l_sum) *
                          electrons_per_radiance_;
            continue;
          }
        }
        Sample coarse[32 * 32];
        for (int b = 0; b < m; ++b) {
          for (int a = 0; a < m; ++a) {
            coarse[b * m + a] =
                CastRay(f, ray_at((a + 0.5) / m, (b + 0.5) / m), cache.get());
            row.hits += coarse[b * m + a].hit;
            row.lookups += coarse[b * m + a].lookups;
          }
        }
        row.samples += static_cast<int64_t>(m) * m;
        double sum = 0.0;
        for (int b = 0; b < m; ++b) {
          for (int a = 0; a < m; ++a) {
            const bool hit = coarse[b * m + a].hit;
            bool split = false;
            if (a > 0) split |= coarse[b * m + a - 1].hit != hit;
            if (a + 1 < m) split |= coarse[b * m + a + 1].hit != hit;
            if (b > 0) split |= coarse[(b - 1) * m + a].hit != hit;
            if (b + 1 < m) split |= coarse[(b + 1) * m + a].hit != hit;
            if (a == 0 && b == 0) split |= c00->hit != hit;
            if (a == m - 1 && b == 0) split |= c10->hit != hit;
            if (a == 0 && b == m - 1) split |= c01->hit != hit;
            if (a == m - 1 && b == m - 1) split |= c11->hit != hit;
            if (!split) {
              sum += 4.0 * coarse[b * m + a].radiance;
              continue;
            }
            for (int fb = 0; fb < 2; ++fb) {
              for (int fa = 0; fa < 2; ++fa) {
                const Sample s = CastRay(
                    f,
                    ray_at((2 * a + fa + 0.5) / n, (2 * b + fb + 0.5) / n),
                    cache.get());
                row.lookups += s.lookups;
                sum += s.radiance;
                row.hits += s.hit;
              }
            }
            row.samples += 4;
          }
        }
        radiance = sum / (n * n);
      }
      ++row.pixels;
      out[u0 + i] = radiance * electrons_per_radiance_;
    }
  });
  for (const RowStats& row : stats) {
    summary.pixels_cast += row.pixels;
    summary.boundary_pixels += row.boundary;
    summary.samples += row.samples;
    summary.hits += row.hits;
    summary.dem_lookups += row.lookups;
  }
  summary.samples += summary.corner_rays;
  if (summary.hits == 0) {
    electrons->setTo(0.0);
    return finish(MoonRenderStatus::kOutsideFov);
  }
  double max_value = 0.0;
  cv::minMaxLoc(*electrons, nullptr, &max_value);
  summary.max_electrons = max_value;
  summary.total_electrons = cv::sum(*electrons)[0];
  return finish(MoonRenderStatus::kOk);
}

}  // namespace limbnav
