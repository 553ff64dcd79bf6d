#include "limbnav/batch/synthetic.h"

#include <glog/logging.h>

#include <cmath>
#include <random>

#include "limbnav/astro/dynamics.h"
#include "limbnav/astro/frames.h"
#include "limbnav/astro/integrators.h"
#include "limbnav/astro/star_catalog.h"
#include "limbnav/batch/star_measurement.h"
#include "limbnav/util/random.h"

namespace limbnav {
namespace {

Eigen::Matrix3d RandomRotationSmall(double sigma_rad, Rng* rng) {
  const Eigen::Vector3d theta = sigma_rad * StandardNormal3(rng);
  const double angle = theta.norm();
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, theta / angle).toRotationMatrix();
}

// A unit vector perpendicular to z.
Eigen::Vector3d Perpendicular(const Eigen::Vector3d& z) {
  const Eigen::Vector3d helper = std::abs(z.x()) < 0.9
                                     ? Eigen::Vector3d::UnitX()
                                     : Eigen::Vector3d::UnitY();
  return z.cross(helper).normalized();
}

// |d pixel / d angle| of the true camera at the unit ray s in the
// direction t (unit, perpendicular to s).
double PixelsPerRadian(const CameraModel& camera,
                       const Eigen::Vector3d& s,
                       const Eigen::Vector3d& t) {
  const double x = s.x() / s.z(), y = s.y() / s.z();
  const Eigen::Vector2d dxy((t.x() - x * t.z()) / s.z(),
                            (t.y() - y * t.z()) / s.z());
  const Eigen::Vector2d dd =
      camera.DistortJacobian(Eigen::Vector2d(x, y)) * dxy;
  return Eigen::Vector2d(camera.fx_px * dd.x() + camera.skew_px * dd.y(),
                         camera.fy_px * dd.y())
      .norm();
}

}  // namespace

CameraModel SyntheticDistortedCamera() {
  CameraModel camera = CameraModel::FromFov(1024, 1024, 20.0 * M_PI / 180.0);
  camera.k1 = -0.12;
  camera.k2 = 0.05;
  camera.k3 = -0.02;
  return camera;
}

SyntheticArc MakeSyntheticArc(const SyntheticArcOptions& options,
                              const CameraModel& camera,
                              const Eigen::Quaterniond& cam_from_body) {
  CHECK_GE(options.frames, 2);
  Rng rng(options.seed);
  SyntheticArc arc;
  arc.camera = camera;
  arc.cam_from_body = cam_from_body.normalized();
  arc.radius_bias_px = options.radius_bias_px;

  // Initial state relative to the Moon.
  const double t0 = options.start_tdb_s;
  const Eigen::Vector3d moon0 = ComputeDynamicsEnvironment(t0).moon_km;
  const Eigen::Vector3d moon_velocity =
      (ComputeDynamicsEnvironment(t0 + 1.0).moon_km -
       ComputeDynamicsEnvironment(t0 - 1.0).moon_km) /
      2.0;
  const Eigen::Vector3d u = StandardNormal3(&rng).normalized();
  const Eigen::Vector3d w = Perpendicular(u);
  Vector6d x0;
  x0.head<3>() = moon0 + options.range_km * u;
  x0.tail<3>() = moon_velocity + options.relative_speed_kms * w;

  std::vector<double> times;
  for (int k = 0; k < options.frames; ++k) {
    times.push_back(k * options.step_s);
  }
  const EphemerisDynamics dynamics{DynamicsOptions{}};
  Dop853Options dop;
  dop.rel_tol = 1e-13;
  dop.abs_tol = 1e-12;
  const std::vector<Eigen::VectorXd> truth =
      Dop853PropagateToTimes(dynamics.MakeStateRhs(t0), 0.0, x0, times, dop);

  const Eigen::Matrix3d cam_from_body_m = arc.cam_from_body.toRotationMatrix();
  const Eigen::Matrix3d eclip_from_j2000 = EclipJ2000FromJ2000();
  const double rho_max = options.max_off_axis_deg * M_PI / 180.0;
  for (int k = 0; k < options.frames; ++k) {
    const double tdb = t0 + times[k];
    BatchState state = BatchState::Zero();
    state.head<6>() = truth[k];
    arc.states.push_back(state);
    const Eigen::Vector3d moon = ComputeDynamicsEnvironment(tdb).moon_km;
    const Eigen::Vector3d to_moon = (moon - state.head<3>()).normalized();

    // Boresight: the Moon direction tilted by a random angle up to
    // rho_max; random roll.
    const double off_axis = rho_max * std::sqrt(Uniform01(&rng));
    const double azimuth = 2.0 * M_PI * Uniform01(&rng);
    const Eigen::Vector3d p1 = Perpendicular(to_moon);
    const Eigen::Vector3d p2 = to_moon.cross(p1);
    const Eigen::Vector3d tilt_axis =
        std::cos(azimuth) * p1 + std::sin(azimuth) * p2;
    const Eigen::Vector3d boresight =
        Eigen::AngleAxisd(off_axis, tilt_axis) * to_moon;
    const double roll = 2.0 * M_PI * Uniform01(&rng);
    const Eigen::Vector3d x_axis =
        Eigen::AngleAxisd(roll, boresight) * Perpendicular(boresight);
    Eigen::Matrix3d cam_from_eclip;
    cam_from_eclip.row(0) = x_axis.transpose();
    cam_from_eclip.row(1) = boresight.cross(x_axis).transpose();
    cam_from_eclip.row(2) = boresight.transpose();
    arc.cam_from_eclip.push_back(cam_from_eclip);

    const Eigen::Matrix3d body_from_eclip_true =
        cam_from_body_m.transpose() * cam_from_eclip;
    const Eigen::Matrix3d body_from_eclip_known =
        RandomRotationSmall(options.attitude_white_arcsec / 206264.80624709636,
                            &rng) *
        body_from_eclip_true;
    BatchFrame frame;
    frame.frame = k;
    frame.tdb_s = tdb;
    frame.body_from_j2000 =
        Eigen::Quaterniond(body_from_eclip_known * eclip_from_j2000)
            .normalized();

    // Limb rays on an arc around the centre direction (camera frame).
    const Eigen::Vector3d c = cam_from_eclip * (moon - state.head<3>());
    const Eigen::Vector3d c_unit = c.normalized();
    const double rho = std::asin(options.moon_radius_km / c.norm());
    const Eigen::Vector3d e1 = Perpendicular(c_unit);
    const Eigen::Vector3d e2 = c_unit.cross(e1);
    const double arc_mid = 2.0 * M_PI * Uniform01(&rng);
    const double arc_rad = options.arc_deg * M_PI / 180.0;
    for (int i = 0; i < options.points_per_frame; ++i) {
      const double phi =
          arc_mid + arc_rad * ((i + 0.5) / options.points_per_frame - 0.5);
      const Eigen::Vector3d radial = std::cos(phi) * e1 + std::sin(phi) * e2;
      // Ray at angular distance delta from c along the great circle
      // through c and `radial`; delta = rho + (bias + noise) / scale with
      // the scale at that ray (fixed point, converged to rounding).
      const double offset_px =
          options.radius_bias_px + options.noise_px * StandardNormal(&rng);
      double delta = rho;
      Eigen::Vector3d s;
      for (int iteration = 0; iteration < 6; ++iteration) {
        s = std::cos(delta) * c_unit + std::sin(delta) * radial;
        const Eigen::Vector3d t =
            -std::sin(delta) * c_unit + std::cos(delta) * radial;
        delta = rho + offset_px / PixelsPerRadian(camera, s, t);
      }
      s = std::cos(delta) * c_unit + std::sin(delta) * radial;
      const auto uv = camera.Project(s);
      if (!uv || !camera.InDetector(*uv, 1.0)) continue;
      frame.points_uv_px.push_back(*uv);
      frame.sigma_px.push_back(options.noise_px > 0.0 ? options.noise_px : 0.1);
    }
    arc.frames.push_back(frame);
  }
  return arc;
}

std::vector<BatchStarFrame> SyntheticStarFrames(
    const StarCatalog& catalog,
    const CameraModel& camera,
    const Eigen::Quaterniond& cam_from_body,
    int frames,
    int frame_step,
    double noise_px,
    std::uint64_t seed,
    double max_vmag) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<BatchStarFrame> out;
  for (int k = 0; k < frames; ++k) {
    BatchStarFrame f;
    f.frame = frame_step * k;
    // Draws in an explicit order (the last component first: the order GCC
    // gave the constructor arguments these draws once were).
    const double az = normal(rng), ay = normal(rng), ax = normal(rng);
    const Eigen::Vector3d axis(ax, ay, az);
    f.body_from_j2000 = Eigen::Quaterniond(Eigen::AngleAxisd(
        M_PI * std::abs(std::fmod(normal(rng), 1.0)), axis.normalized()));
    const Eigen::Matrix3d cam_from_j2000 =
        (cam_from_body * f.body_from_j2000).toRotationMatrix();
    for (const auto& [index, uv] :
         PredictStars(catalog, cam_from_j2000, camera, -3.0)) {
      if (catalog.stars[index].vmag > max_vmag) continue;
      const double nv = normal(rng), nu = normal(rng);
      f.uv_px.push_back(uv + noise_px * Eigen::Vector2d(nu, nv));
      f.dir_j2000.push_back(catalog.stars[index].dir_j2000);
    }
    out.push_back(f);
  }
  return out;
}

}  // namespace limbnav
