#include "limbnav/pipeline/limb_chain.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <sstream>

#include "limbnav/astro/time.h"
#include "limbnav/ip/segments_cycle.h"
#include "limbnav/ip/windows_cycle.h"
#include "limbnav/moon/moon_orientation.h"
#include "limbnav/opnav/circle_baseline.h"
#include "limbnav/opnav/limb_rays.h"
#include "limbnav/util/error.h"

namespace limbnav {

namespace {

constexpr double kPi = 3.14159265358979323846;

using Clock = std::chrono::steady_clock;

double MicrosecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::micro>(Clock::now() - start)
      .count();
}

double PositionAngle(const Eigen::Vector2d& p, const Eigen::Vector2d& c) {
  return std::atan2(p.x() - c.x(), -(p.y() - c.y()));
}

double WrapPi(double a) { return std::remainder(a, 2.0 * kPi); }

// Covariance of (c_u, c_v, r) of a circle fitted to points of unit noise
// across the circle: (J^T J)^-1, J_i = d(|p_i - c| - r)/d(c_u, c_v, r).
Eigen::Matrix3d CircleCovarianceUnitNoise(
    const std::vector<Eigen::Vector2d>& points_px, const PixelCircle& circle) {
  Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector2d& p : points_px) {
    const Eigen::Vector2d d = p - circle.center_px;
    const double r = d.norm();
    if (!(r > 0.0)) continue;
    const Eigen::Vector3d j(-d.x() / r, -d.y() / r, -1.0);
    jtj += j * j.transpose();
  }
  return jtj.inverse();
}

// The runs whose mean value sum / length is at least `fraction` of the
// brightest run's (all of them when no run carries a sum).
SegmentSet BrightRuns(const SegmentSet& in, double fraction) {
  double brightest = 0.0;
  for (const Segment& s : in.segments) {
    if (s.length > 0) brightest = std::max(brightest, s.sum / s.length);
  }
  if (!(brightest > 0.0)) return in;
  SegmentSet out = in;
  out.segments.clear();
  for (const Segment& s : in.segments) {
    if (s.length > 0 && s.sum / s.length >= fraction * brightest) {
      out.segments.push_back(s);
    }
  }
  return out;
}

// Pixels of the runs inside the circle of radius_px about center_px.
double RunPixelsInside(const SegmentSet& runs,
                       const Eigen::Vector2d& center_px,
                       double radius_px,
                       double* total) {
  double inside = 0.0;
  *total = 0.0;
  for (const Segment& s : runs.segments) {
    *total += s.length;
    const double dv = s.row - center_px.y();
    if (std::abs(dv) >= radius_px) continue;
    const double w = std::sqrt(radius_px * radius_px - dv * dv);
    const double lo = std::max(center_px.x() - w, s.col_start - 0.5);
    const double hi = std::min(center_px.x() + w, s.col_end() + 0.5);
    inside += std::max(0.0, hi - lo);
  }
  return inside;
}

// Why a finished estimate is not a measurement of the Moon (empty: it is).
std::string LimbQualityProblem(const LimbFrameResult& r,
                               const SegmentSet& core,
                               const LimbQualityOptions& q) {
  std::ostringstream os;
  const double arc_deg = r.arc_half_rad * 180.0 / kPi;
  if (q.min_arc_half_deg > 0.0 && arc_deg < q.min_arc_half_deg) {
    os << "the points span a half-arc of " << arc_deg << " deg (< "
       << q.min_arc_half_deg << ")";
    return os.str();
  }
  if (q.max_sigma_px > 0.0 && !(r.sigma_px_est <= q.max_sigma_px)) {
    os << "the points scatter by " << r.sigma_px_est << " px about the limb (> "
       << q.max_sigma_px << ")";
    return os.str();
  }
  if (q.min_core_inside > 0.0 && !core.segments.empty() && r.has_circle) {
    const double margin =
        2.0 * std::abs(r.correction_mean_shift_px) + q.core_margin_px;
    double total = 0.0;
    const double inside = RunPixelsInside(
        core, r.circle.center_px, r.circle.radius_px + margin, &total);
    if (total > 0.0 && inside < q.min_core_inside * total) {
      os << "only " << 100.0 * inside / total
         << " % of the bright core's runs lie inside the fitted limb (+"
         << margin << " px): the limb is not the bright core's";
      return os.str();
    }
  }
  return "";
}

}  // namespace

void LimbChainOptions::Check() const {
  limb.Check();
  limb_profile.Check();
  topography.Check();
  str_segments.Check();
  str_windows.Check();
  estimator.Check();
  LIMBNAV_REQUIRE(std::isfinite(moon_radius_km) && moon_radius_km > 0.0,
                  "limb chain: moon_radius_km must be > 0");
  LIMBNAV_REQUIRE(
      std::isfinite(limb_radius_bias_px) &&
          std::abs(limb_radius_bias_px) < LimbCalibration::kMaxCorrectionPx,
      "limb chain: limb_radius_bias_px must be finite and within "
          << LimbCalibration::kMaxCorrectionPx << " px, got "
          << limb_radius_bias_px);
  LIMBNAV_REQUIRE(
      std::isfinite(limb_sun_offset_px) &&
          std::abs(limb_sun_offset_px) < LimbCalibration::kMaxCorrectionPx,
      "limb chain: limb_sun_offset_px must be finite and within "
          << LimbCalibration::kMaxCorrectionPx << " px, got "
          << limb_sun_offset_px);
  LIMBNAV_REQUIRE(std::isfinite(quality.core_run_fraction) &&
                      quality.core_run_fraction > 0.0 &&
                      quality.core_run_fraction < 1.0,
                  "limb chain: quality.core_run_fraction must be in (0, 1)");
  LIMBNAV_REQUIRE(std::isfinite(bright_run_fraction) &&
                      bright_run_fraction >= 0.0 && bright_run_fraction < 1.0,
                  "limb chain: bright_run_fraction must be in [0, 1)");
  LIMBNAV_REQUIRE(
      std::isfinite(error_correlation_px) && error_correlation_px >= 0.0,
      "limb chain: error_correlation_px must be >= 0");
  LIMBNAV_REQUIRE(std::isfinite(realpha_deg) && realpha_deg >= 0.0,
                  "limb chain: realpha_deg must be >= 0");
  LIMBNAV_REQUIRE(str_windows.size == limb.windows.window_size_px,
                  "limb chain: the STR window size ("
                      << str_windows.size
                      << " px) must equal the windows cycle's ("
                      << limb.windows.window_size_px << " px)");
  if (correct_overexposure) overexposure.Check();
}

LimbChainOptions MakeLimbChainOptions(const std::string& config,
                                      const std::string& pipeline) {
  LIMBNAV_REQUIRE(
      config == "paper" || config == "default",
      "config must be 'paper' or 'default', got '" << config << "'");
  LIMBNAV_REQUIRE(pipeline == "nominal" || pipeline == "overexposed",
                  "pipeline must be 'nominal' (segments then windows) or "
                  "'overexposed' (segments only), got '"
                      << pipeline << "'");
  LimbChainOptions options;
  options.use_windows = pipeline == "nominal";
  options.estimator.min_points = 8;
  if (config == "paper") {
    options.limb = LimbExtractionOptions::PaperOptions();
    options.light_at_coarse_los = false;
    options.estimator.solver = HorizonSolver::kTotalLeastSquares;
    options.correct_overexposure = false;
  } else {
    options.limb = LimbExtractionOptions::DefaultOptions();
    options.estimator.solver = HorizonSolver::kBiasCompensatedLeastSquares;
    options.correct_overexposure = pipeline == "overexposed";
    options.terrain = NavigationShapeModel();
    options.correct_limb_profile = pipeline == "nominal";
    options.error_correlation_px = options.limb.windows.window_size_px;
    options.bright_run_fraction = pipeline == "overexposed" ? 0.3 : 0.0;
    // Both pipelines: at least 80 % of the bright core's pixels inside
    // the fitted limb. On nominal images it catches a limb fitted to
    // another body merged with the Moon's runs (the Earth behind the lit
    // limb: tests/fault_injection_chain_test.cc, docs/reliability.md).
    options.quality.min_core_inside = 0.8;
    if (pipeline == "overexposed") {
      options.quality.min_arc_half_deg = 20.0;
      options.quality.max_sigma_px = 3.0;
    }
  }
  options.str_windows.size = options.limb.windows.window_size_px;
  options.str_windows.max_windows = options.limb.windows.max_windows;
  return options;
}

std::shared_ptr<const LunarDem> NavigationShapeModel(
    const std::filesystem::path& moon_dir) {
  // One map per directory and process; a failed load throws and is tried
  // again by the next call.
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const LunarDem>> models;
  const std::string dir =
      moon_dir.empty() ? LunarDem::DefaultMoonDir() : moon_dir.string();
  std::lock_guard<std::mutex> lock(mutex);
  auto it = models.find(dir);
  if (it == models.end()) {
    it =
        models
            .emplace(dir,
                     std::make_shared<const LunarDem>(LunarDem::LoadLdem4(dir)))
            .first;
  }
  return it->second;
}

LimbChainOptions LimbChainOptionsFromCalibration(const std::string& config,
                                                 const std::string& pipeline,
                                                 const SensorCalibration& c) {
  LimbChainOptions chain = MakeLimbChainOptions(config, pipeline);
  chain.str_segments.threshold_dn = c.str.threshold_dn;
  chain.str_segments.max_segments = c.str.max_segments;
  chain.str_segments.min_length = c.str.min_length;
  chain.limb.windows.window_size_px = c.str.window_size_px;
  chain.str_windows.size = c.str.window_size_px;
  if (chain.error_correlation_px > 0.0) {
    chain.error_correlation_px = c.str.window_size_px;
  }
  chain.limb.windows.saturation_dn = c.detector.SaturationDn();
  chain.limb.windows.zernike.edge_blur_sigma_px = c.optics.psf_sigma_px;
  chain.limb_profile.photometry.model =
      ParseReflectanceModel(c.moon.photometry.c_str());
  chain.limb_profile.photometry.normal_albedo = c.moon.normal_albedo;
  chain.limb_profile.photometry.phase_function = c.moon.phase_function;
  chain.moon_radius_km = c.moon.radius_km;
  chain.limb_radius_bias_px = c.limb.radius_bias_px;
  chain.limb_sun_offset_px = c.limb.sun_offset_px;
  OverexposureCalibration& oe = chain.overexposure;
  oe.psf_sigma_px = c.optics.psf_sigma_px;
  oe.halo_fraction = c.optics.halo_fraction;
  oe.halo_core_px = c.optics.halo_core_px;
  oe.halo_exponent = c.optics.halo_exponent;
  // The halo fraction is defined as the energy within the detector (the
  // calibration's convention); no smoothing beyond the measured profile.
  oe.halo_support_px = std::max(c.camera.width_px, c.camera.height_px);
  oe.halo_smoothing_px = 0.0;
  oe.ghost_fraction = c.optics.ghost_fraction;
  oe.ghost_blur_sigma_px = c.optics.ghost_blur_sigma_px;
  oe.ghost_magnification = c.optics.ghost_magnification;
  oe.stray_fraction = c.optics.stray_fraction;
  oe.stray_gradient = c.optics.stray_gradient;
  oe.gain_e_per_dn = c.detector.gain_e_per_dn;
  oe.bias_dn = c.detector.bias_dn;
  oe.dark_current_e_s = c.detector.dark_current_e_s;
  oe.read_noise_e = c.detector.read_noise_e;
  oe.prnu_rms = c.detector.prnu_rms;
  oe.threshold_dn = c.str.threshold_dn;
  oe.solar_irradiance_1au_w_m2 = c.radiometry.solar_irradiance_1au_w_m2;
  oe.aperture_diameter_m = c.radiometry.aperture_diameter_m;
  oe.optical_transmission = c.radiometry.optical_transmission;
  oe.quantum_efficiency = c.radiometry.quantum_efficiency;
  oe.effective_wavelength_m = c.radiometry.effective_wavelength_nm * 1e-9;
  oe.normal_albedo = c.moon.normal_albedo;
  oe.phase_function = c.moon.phase_function;
  if (chain.terrain != nullptr) {
    chain.terrain = c.moon.shape == "lola_dem"
                        ? NavigationShapeModel(c.ShapeDir())
                        : nullptr;
  }
  return chain;
}

LimbFrameGeometry LimbFrameGeometryOf(const FrameKnowledge& frame) {
  LimbFrameGeometry g;
  g.moon_fixed_from_cam = MoonFixedFromCam(frame);
  g.sun_in_cam = frame.sun_in_cam;
  return g;
}

Eigen::Matrix3d MoonFixedFromCam(const FrameKnowledge& frame) {
  return MoonFixedFromCam(UtcIsoToTdbSeconds(frame.epoch_utc),
                          frame.cam_from_body,
                          frame.body_from_j2000);
}

Eigen::Matrix3d MoonFixedFromCam(double tdb_s,
                                 const Eigen::Quaterniond& cam_from_body,
                                 const Eigen::Quaterniond& body_from_j2000) {
  const Eigen::Matrix3d cam_from_j2000 =
      (cam_from_body * body_from_j2000).toRotationMatrix();
  return MoonBodyFromJ2000(tdb_s) * cam_from_j2000.transpose();
}

std::vector<Eigen::Matrix3d> LimbRayCovariances(
    const CameraModel& camera,
    const std::vector<Eigen::Vector2d>& points_px,
    const Eigen::Vector2d& center_px,
    double sigma_across_px,
    double sigma_along_px) {
  std::vector<Eigen::Matrix3d> out;
  out.reserve(points_px.size());
  for (const Eigen::Vector2d& p : points_px) {
    const std::optional<RayPixelJacobian> j = PixelToRayJacobian(camera, p);
    const Eigen::Vector2d d = p - center_px;
    if (!j || !(d.norm() > 0.0)) {
      out.push_back(Eigen::Matrix3d::Constant(NAN));
      continue;
    }
    const Eigen::Vector2d n = d.normalized();
    const Eigen::Vector2d t(-n.y(), n.x());
    const Eigen::Matrix2d pixel_cov =
        sigma_across_px * sigma_across_px * n * n.transpose() +
        sigma_along_px * sigma_along_px * t * t.transpose();
    out.push_back(*j * pixel_cov * j->transpose());
  }
  return out;
}

void EstimateFromLimbPoints(const std::vector<Eigen::Vector2d>& points_px,
                            const CameraModel& camera,
                            const LimbChainOptions& options,
                            LimbFrameResult* result,
                            const LimbFrameGeometry& geometry) {
  const Clock::time_point start = Clock::now();
  LimbFrameResult& r = *result;
  r.has_position = false;
  r.has_baseline = false;
  r.has_circle = false;
  r.topography_corrected = false;
  r.topography_excess_px = NAN;
  r.topography_profile.reset();
  r.points_px = points_px;
  auto fail = [&](const std::string& status, const std::string& reason) {
    r.status = status;
    r.reason = reason;
    r.timing.estimate_us += MicrosecondsSince(start);
  };
  for (std::size_t i = 0; i < points_px.size(); ++i) {
    if (!points_px[i].allFinite()) {
      std::ostringstream os;
      os << "limb point " << i << " is not finite";
      fail("bad_input", os.str());
      return;
    }
  }
  const CircleFitMethod method = options.use_windows
                                     ? options.limb.windows.fit.method
                                     : options.limb.segments.fit.method;

  // The calibrated limb errors, in distorted pixels where they were
  // measured: each point moves by the radius bias along the radius of the
  // points' circle, and by the Sun offset against the Sun's image
  // direction.
  std::vector<Eigen::Vector2d> unbiased;
  if (options.limb_radius_bias_px != 0.0 || options.limb_sun_offset_px != 0.0) {
    Eigen::Vector2d sun_shift_px = Eigen::Vector2d::Zero();
    if (options.limb_sun_offset_px != 0.0) {
      const Eigen::Vector2d sun_dir = geometry.sun_in_cam.head<2>();
      if (!sun_dir.allFinite()) {
        fail("bad_input",
             "the calibration's limb.sun_offset_px needs the Sun direction "
             "(sun_in_cam) of the frame");
        return;
      }
      // A Sun along the boresight has no image direction: no offset.
      if (sun_dir.norm() > 1e-9) {
        sun_shift_px = -options.limb_sun_offset_px * sun_dir.normalized();
      }
    }
    const CircleFit circle = FitCircle(points_px, method);
    if (circle.status != LimbStatus::kOk) {
      fail(std::string(LimbStatusName(circle.status)),
           "circle fit for the calibrated limb bias failed");
      return;
    }
    unbiased.reserve(points_px.size());
    for (const Eigen::Vector2d& p : points_px) {
      const Eigen::Vector2d d = p - circle.circle.center_px;
      const double n = d.norm();
      Eigen::Vector2d q = p + sun_shift_px;
      if (n > 0.0) q -= d * (options.limb_radius_bias_px / n);
      unbiased.push_back(q);
    }
  }
  const std::vector<Eigen::Vector2d>& measured =
      unbiased.empty() ? points_px : unbiased;

  // Rays of the measured points.
  std::vector<Eigen::Vector3d> rays;
  std::vector<Eigen::Vector2d> used;
  rays.reserve(points_px.size());
  used.reserve(points_px.size());
  for (const Eigen::Vector2d& p : measured) {
    const std::optional<Eigen::Vector3d> ray = camera.PixelToRay(p);
    if (!ray) continue;
    rays.push_back(*ray);
    used.push_back(p);
  }
  const HorizonBody body = HorizonBody::Sphere(options.moon_radius_km);
  ChristianRobinsonOptions first = options.estimator;
  const bool compensate =
      first.solver == HorizonSolver::kBiasCompensatedLeastSquares;
  if (compensate) first.solver = HorizonSolver::kTotalLeastSquares;

  // Circle of the points in distorted pixels (the reported circle, the
  // across-limb directions and the arc) and the unit-noise ray covariances
  // (noise across the limb only: a shift along the limb keeps a point on
  // it).
  CircleFit fit;
  std::vector<Eigen::Matrix3d> unit_cov;
  auto fit_points = [&]() {
    fit = FitCircle(used, method);
    if (fit.status != LimbStatus::kOk) return false;
    unit_cov = LimbRayCovariances(camera, used, fit.circle.center_px, 1.0, 0.0);
    return true;
  };
  if (!fit_points()) {
    fail(std::string(LimbStatusName(fit.status)),
         "circle fit of the limb points failed");
    return;
  }
  HorizonEstimate estimate =
      EstimateChristianRobinson(rays, body, first, unit_cov);
  if (!estimate.ok()) {
    fail(HorizonStatusName(estimate.status), "Christian-Robinson failed");
    return;
  }

  // Topography: move the rays onto the sphere's limb and estimate again.
  if (options.terrain != nullptr && geometry.moon_fixed_from_cam.allFinite()) {
    LimbTerrainFrame terrain;
    terrain.dem = options.terrain.get();
    terrain.moon_fixed_from_cam = geometry.moon_fixed_from_cam;
    terrain.profile = geometry.topography_profile.get();
    auto recorded = std::make_shared<LimbExcessProfile>();
    terrain.record = recorded.get();
    LimbTopographyStats stats;
    std::vector<Eigen::Vector3d> moved =
        RemoveLimbTopography(rays,
                             estimate.moon_in_cam_km,
                             options.moon_radius_km,
                             terrain,
                             options.topography,
                             camera.fx_px,
                             &stats);
    if (stats.applied) {
      std::vector<Eigen::Vector3d> moved_rays;
      std::vector<Eigen::Vector2d> moved_px;
      moved_rays.reserve(moved.size());
      moved_px.reserve(moved.size());
      for (const Eigen::Vector3d& s : moved) {
        const std::optional<Eigen::Vector2d> q = camera.Project(s);
        if (!q) continue;
        moved_rays.push_back(s);
        moved_px.push_back(*q);
      }
      rays = std::move(moved_rays);
      used = std::move(moved_px);
      if (!fit_points()) {
        fail(std::string(LimbStatusName(fit.status)),
             "circle fit of the topography-corrected points failed");
        return;
      }
      estimate = EstimateChristianRobinson(rays, body, first, unit_cov);
      if (!estimate.ok()) {
        fail(HorizonStatusName(estimate.status),
             "Christian-Robinson failed on the topography-corrected points");
        return;
      }
      r.topography_corrected = true;
      r.topography_excess_px = stats.mean_excess_px;
      if (recorded->size() > 0) {
        recorded->Finish();
        r.topography_profile = std::move(recorded);
      }
    }
  }

  r.has_circle = true;
  r.circle = fit.circle;
  r.fit_rms_px = fit.rms_px;
  {
    Eigen::Vector2d mean_dir = Eigen::Vector2d::Zero();
    std::vector<double> theta;
    theta.reserve(used.size());
    for (const Eigen::Vector2d& p : used) {
      theta.push_back(PositionAngle(p, fit.circle.center_px));
      mean_dir +=
          Eigen::Vector2d(std::sin(theta.back()), std::cos(theta.back()));
    }
    const double mid = std::atan2(mean_dir.x(), mean_dir.y());
    double lo = 0.0, hi = 0.0;
    for (double t : theta) {
      lo = std::min(lo, WrapPi(t - mid));
      hi = std::max(hi, WrapPi(t - mid));
    }
    r.arc_half_rad = 0.5 * (hi - lo);
    r.arc_mid_rad = std::fmod(mid + 0.5 * (hi + lo) + 2.0 * kPi, 2.0 * kPi);
  }
  r.n_points = static_cast<int>(rays.size());
  r.n_independent = r.n_points;
  if (options.error_correlation_px > 0.0 && !used.empty()) {
    // Arc length of each point from the arc's start, then greedy clusters.
    std::vector<double> s;
    s.reserve(used.size());
    for (const Eigen::Vector2d& p : used) {
      s.push_back(
          fit.circle.radius_px *
          WrapPi(PositionAngle(p, fit.circle.center_px) - r.arc_mid_rad));
    }
    std::sort(s.begin(), s.end());
    int clusters = 1;
    double start_s = s.front();
    for (double v : s) {
      if (v - start_s > options.error_correlation_px) {
        ++clusters;
        start_s = v;
      }
    }
    r.n_independent = clusters;
  }
  const double correlation_scale =
      r.n_independent > 0
          ? std::max(1.0, double(r.n_points) / double(r.n_independent))
          : 1.0;

  const int n = estimate.n_points;
  r.residual_rms_px = estimate.normalized_residual_rms;
  r.sigma_px_est =
      n > 3 ? estimate.normalized_residual_rms * std::sqrt(double(n) / (n - 3))
            : NAN;
  r.moon_in_cam_km = estimate.moon_in_cam_km;
  r.cov_km2 = correlation_scale * estimate.cov_moon_in_cam_km2;
  r.status = "ok";
  r.reason.clear();
  if (compensate) {
    const double sigma = r.sigma_px_est;
    if (std::isfinite(sigma) && sigma > 0.0) {
      const std::vector<Eigen::Matrix3d> cov =
          LimbRayCovariances(camera, used, fit.circle.center_px, sigma, 0.0);
      const HorizonEstimate bc =
          EstimateChristianRobinson(rays, body, options.estimator, cov);
      if (bc.ok()) {
        r.moon_in_cam_km = bc.moon_in_cam_km;
        r.cov_km2 =
            correlation_scale * bc.cov_moon_in_cam_km2 / (sigma * sigma);
      } else {
        r.reason = std::string("bias compensation failed (") +
                   HorizonStatusName(bc.status) + "): total least squares";
      }
    }
  }
  r.has_position = true;

  // Baseline: circle of the undistorted points.
  std::vector<Eigen::Vector2d> ideal;
  ideal.reserve(used.size());
  for (const Eigen::Vector2d& p : used) {
    const std::optional<Eigen::Vector2d> q = camera.UndistortPixel(p);
    if (q) ideal.push_back(*q);
  }
  const CircleFit ideal_fit = FitCircle(ideal, method);
  if (ideal_fit.status == LimbStatus::kOk) {
    const CircleBaselineEstimate baseline = EstimateFromLimbCircle(
        camera,
        ideal_fit.circle.center_px,
        ideal_fit.circle.radius_px,
        CircleCovarianceUnitNoise(ideal, ideal_fit.circle),
        options.moon_radius_km);
    if (baseline.ok()) {
      r.has_baseline = true;
      r.baseline_moon_in_cam_km = baseline.moon_in_cam_km;
      r.baseline_range_km = baseline.range_km;
    }
  }
  r.timing.estimate_us += MicrosecondsSince(start);
}

LimbFrameResult ProcessLimbFrame(const LimbFrameInput& input,
                                 const CameraModel& camera,
                                 const LimbChainOptions& options) {
  const Clock::time_point start = Clock::now();
  LimbFrameResult r;
  r.frame = input.frame;
  auto finish = [&](const std::string& status, const std::string& reason) {
    r.status = status;
    r.reason = reason;
    r.timing.total_us = MicrosecondsSince(start);
    return r;
  };

  // 1. STR segments.
  SegmentSet extracted;
  const SegmentSet* segments = input.segments;
  if (input.image != nullptr) {
    if (input.image->empty() || input.image->type() != CV_16UC1) {
      return finish("bad_input", "image is empty or not 16-bit single-channel");
    }
    const Clock::time_point t0 = Clock::now();
    extracted = ExtractSegments(*input.image, options.str_segments);
    r.timing.str_us += MicrosecondsSince(t0);
    segments = &extracted;
  }
  if (segments == nullptr) {
    return finish("bad_input", "no image and no segments for the frame");
  }
  r.n_segments = static_cast<int>(segments->segments.size());
  // The bright core, for the quality check; and the runs the segments
  // cycle sees.
  SegmentSet core, bright;
  if (options.quality.min_core_inside > 0.0) {
    core = BrightRuns(*segments, options.quality.core_run_fraction);
  }
  if (!options.use_windows && options.bright_run_fraction > 0.0) {
    bright = BrightRuns(*segments, options.bright_run_fraction);
    segments = &bright;
  }

  // 2. Light direction along the boresight, segments cycle.
  const Clock::time_point t_seg = Clock::now();
  if (!input.sun_in_cam.allFinite() || !(input.sun_in_cam.norm() > 0.0)) {
    r.timing.segments_us = MicrosecondsSince(t_seg);
    return finish("bad_input", "sun_in_cam is not a finite non-zero vector");
  }
  const LightDirection light0 =
      ComputeLightDirection(input.sun_in_cam, options.limb.light);
  if (light0.status != LimbStatus::kOk) {
    r.timing.segments_us = MicrosecondsSince(t_seg);
    return finish(std::string(LimbStatusName(light0.status)),
                  "no light direction from sun_in_cam");
  }
  double alpha = light0.alpha_sun_rad;
  SegmentsCycleResult seg =
      RunSegmentsCycle(*segments, alpha, camera, options.limb.segments);
  auto take_counters = [&](const SegmentsCycleResult& s) {
    r.n_edge_points = s.n_edge_points;
    r.n_inliers = s.n_inliers;
    r.scan = s.scan;
    r.edge_points_px = s.edge_points_px;
  };
  take_counters(seg);
  r.alpha_sun_rad = alpha;
  if (seg.status != LimbStatus::kOk) {
    r.timing.segments_us = MicrosecondsSince(t_seg);
    std::ostringstream os;
    os << "segments cycle: " << seg.n_blob_segments << " blob segments of "
       << seg.n_segments << " and " << seg.n_edge_points << " edge points";
    return finish(std::string(LimbStatusName(seg.status)), os.str());
  }

  // 3. Light direction at the coarse line of sight.
  const Eigen::Vector2d coarse_center_px =
      seg.fit.in_undistorted_pixels
          ? camera.DistortPixel(seg.fit.circle.center_px)
          : seg.fit.circle.center_px;
  const LightDirection light1 =
      options.light_at_coarse_los
          ? ComputeLightDirectionAtPixel(
                input.sun_in_cam, camera, coarse_center_px, options.limb.light)
          : light0;
  if (options.light_at_coarse_los && light1.status == LimbStatus::kOk) {
    const double change = std::abs(WrapPi(light1.alpha_sun_rad - alpha));
    if (light1.scan != seg.scan || change > options.realpha_deg * kPi / 180.0) {
      SegmentsCycleResult again = RunSegmentsCycle(
          *segments, light1.alpha_sun_rad, camera, options.limb.segments);
      if (again.status == LimbStatus::kOk) {
        seg = std::move(again);
        take_counters(seg);
      }
    }
    alpha = light1.alpha_sun_rad;
  }
  r.alpha_sun_rad = alpha;
  {
    const CircleFit distorted =
        FitCircle(seg.limb_points_px, options.limb.segments.fit.method);
    if (distorted.status == LimbStatus::kOk) {
      r.has_segments_circle = true;
      r.segments_circle = distorted.circle;
    }
  }
  r.timing.segments_us = MicrosecondsSince(t_seg);

  std::vector<Eigen::Vector2d> points;
  if (options.use_windows) {
    // 4a. Windows.
    const Clock::time_point t_win = Clock::now();
    const CoarseLimb coarse{seg.fit.circle, seg.fit.in_undistorted_pixels};
    const WindowPlan plan =
        PlaceLimbWindows(coarse, alpha, camera, options.limb.windows);
    std::vector<Window> read;
    double window_str_us = 0.0;
    if (input.windows != nullptr) {
      read = *input.windows;
    } else if (input.image != nullptr) {
      if (plan.status != LimbStatus::kOk) {
        r.timing.windows_us = MicrosecondsSince(t_win);
        return finish(std::string(LimbStatusName(plan.status)),
                      "no window could be placed on the coarse limb");
      }
      std::vector<WindowRequest> requests;
      requests.reserve(plan.windows.size());
      for (const Window& w : plan.windows) requests.push_back({w.row0, w.col0});
      const Clock::time_point t_str = Clock::now();
      WindowReadout readout =
          ExtractWindows(*input.image, requests, options.str_windows);
      window_str_us = MicrosecondsSince(t_str);
      r.timing.str_us += window_str_us;
      read = std::move(readout.windows);
    } else {
      r.timing.windows_us = MicrosecondsSince(t_win);
      return finish("no_windows",
                    "recorded segments without windows: the nominal pipeline "
                    "needs a windows file");
    }
    r.windows = read;
    if (!options.keep_window_pixels) {
      for (Window& w : r.windows) w.pixels.clear();
    }
    const WindowsCycleResult win =
        RunWindowsCycle(read, coarse, camera, options.limb.windows);
    r.n_windows = win.n_windows;
    r.n_refined = win.n_refined;
    r.n_inliers = win.fit.n_inliers;
    r.timing.windows_us = MicrosecondsSince(t_win) - window_str_us;
    if (win.status != LimbStatus::kOk) {
      std::ostringstream os;
      os << "windows cycle: " << win.n_windows << " windows ("
         << win.n_windows_saturated << " saturated, " << win.n_windows_no_edge
         << " without edge), " << win.n_refined << " refined points";
      return finish(std::string(LimbStatusName(win.status)), os.str());
    }
    points = win.limb_points_px;
    r.raw_points_px = points;
    if (options.correct_limb_profile) {
      const Clock::time_point t_prof = Clock::now();
      const CircleFit circle = FitCircle(points, CircleFitMethod::kHyper);
      if (circle.status == LimbStatus::kOk) {
        const LimbProfileCorrection profile =
            CorrectLimbProfile(read,
                               circle.circle,
                               input.sun_in_cam,
                               camera,
                               options.limb.windows.zernike,
                               options.limb.windows.correct_edge_curvature,
                               options.limb_profile,
                               &points);
        r.profile_corrected = profile.n_corrected;
        r.profile_mean_delta_px = profile.mean_delta_px;
      }
      r.timing.correction_us += MicrosecondsSince(t_prof);
    }
  } else {
    points = seg.limb_points_px;
    r.raw_points_px = points;
  }

  // 4b. Over-exposure spread.
  if (!options.use_windows && options.correct_overexposure) {
    const Clock::time_point t_corr = Clock::now();
    if (!(input.exposure_s > 0.0) || !(input.sun_distance_km > 0.0)) {
      r.timing.correction_us = MicrosecondsSince(t_corr);
      return finish("overexposure_failed",
                    "exposure time or Sun distance unknown for the spread "
                    "model");
    }
    if (!r.has_segments_circle) {
      r.timing.correction_us = MicrosecondsSince(t_corr);
      return finish("overexposure_failed", "no segments circle");
    }
    const std::optional<Eigen::Vector3d> los =
        camera.PixelToRay(r.segments_circle.center_px);
    if (!los) {
      r.timing.correction_us = MicrosecondsSince(t_corr);
      return finish("overexposure_failed",
                    "the coarse centre cannot be undistorted");
    }
    OverexposureScene scene;
    scene.exposure_s = input.exposure_s;
    scene.sun_distance_km = input.sun_distance_km;
    scene.phase_rad = std::acos(
        std::clamp(-input.sun_in_cam.normalized().dot(*los), -1.0, 1.0));
    scene.alpha_sun_rad = alpha;
    const OverexposureCorrection correction =
        CorrectOverexposedLimb(points,
                               r.segments_circle,
                               options.overexposure,
                               camera,
                               scene,
                               options.limb.segments.fit.method);
    r.timing.correction_us = MicrosecondsSince(t_corr);
    r.correction_iterations = correction.iterations;
    if (!correction.ok) {
      return finish("overexposure_failed", correction.reason);
    }
    r.corrected = true;
    r.correction_mean_shift_px = correction.mean_shift_px;
    points = correction.corrected_points_px;
  }

  // 5-6. Position.
  LimbFrameGeometry geometry = input.geometry;
  if (!geometry.sun_in_cam.allFinite()) geometry.sun_in_cam = input.sun_in_cam;
  EstimateFromLimbPoints(points, camera, options, &r, geometry);
  if (r.ok() && options.quality.enabled()) {
    const std::string why = LimbQualityProblem(r, core, options.quality);
    if (!why.empty()) {
      r.has_position = false;
      return finish("inconsistent_limb", why);
    }
  }
  r.timing.total_us = MicrosecondsSince(start);
  return r;
}

}  // namespace limbnav
