#include "limbnav/sim/attitude.h"

#include <cmath>

#include "limbnav/camera/limb.h"
#include "limbnav/util/error.h"
#include "limbnav/util/random.h"

namespace limbnav {

namespace {
constexpr uint64_t kAttitudeSalt = 0xA771;  // stream name for attitude draws
constexpr uint64_t kTrackingSalt = 0x7AC4;  // and for the tracking jitter
constexpr int kMaxDraws = 1000;
}  // namespace

FrameAttitude FramePointing(const Scenario& scenario,
                            const TruthSample& truth,
                            int frame_index) {
  switch (scenario.attitude.pointing) {
    case PointingMode::kRandom:
      return RandomMoonPointing(scenario, truth, frame_index);
    case PointingMode::kMoonTracking:
      return MoonTrackingPointing(scenario, truth, frame_index);
  }
  ThrowError("frame " + std::to_string(frame_index) + ": unknown pointing");
}

FrameAttitude RandomMoonPointing(const Scenario& scenario,
                                 const TruthSample& truth,
                                 int frame_index) {
  const CameraModel& camera = scenario.camera;
  const Eigen::Vector3d sc_to_moon =
      truth.r_moon_j2000_km - truth.r_sc_j2000_km;
  const double distance_km = sc_to_moon.norm();
  LIMBNAV_REQUIRE(distance_km > scenario.moon_radius_km,
                  "frame " << frame_index << ": spacecraft inside the Moon");
  const Eigen::Vector3d moon_dir_j2000 = sc_to_moon / distance_km;
  // Apparent radius on the ideal pinhole, plus slack for distortion.
  const double radius_px =
      camera.fx_px * std::tan(std::asin(scenario.moon_radius_km / distance_km));
  const double keep_px = radius_px + scenario.attitude.fov_margin_px + 8.0;
  const double span_u = camera.width_px - 1 - 2.0 * keep_px;
  const double span_v = camera.height_px - 1 - 2.0 * keep_px;
  LIMBNAV_REQUIRE(span_u > 0.0 && span_v > 0.0,
                  "frame " << frame_index << ": the Moon (" << radius_px
                           << " px radius) does not fit in the detector");
  Rng rng(DeriveSeed(scenario.attitude.seed, frame_index, kAttitudeSalt));
  for (int draw = 1; draw <= kMaxDraws; ++draw) {
    // The two draws in an explicit order: as constructor arguments their
    // order was the compiler's (GCC drew v first, clang u), so the
    // datasets depended on the compiler. This is GCC's order, which made
    // every dataset so far.
    const double v_draw = Uniform01(&rng);
    const double u_draw = Uniform01(&rng);
    const Eigen::Vector2d uv(keep_px + u_draw * span_u,
                             keep_px + v_draw * span_v);
    const double roll_rad = 2.0 * M_PI * Uniform01(&rng);
    const auto ray_in_cam = camera.PixelToRay(uv);
    if (!ray_in_cam) continue;
    // Rotate about the Moon's line of sight, then bring it onto the ray.
    const Eigen::Quaterniond cam_from_j2000 =
        Eigen::Quaterniond::FromTwoVectors(moon_dir_j2000, *ray_in_cam) *
        Eigen::Quaterniond(Eigen::AngleAxisd(roll_rad, moon_dir_j2000));
    const Eigen::Vector3d moon_in_cam = cam_from_j2000 * sc_to_moon;
    if (!LimbInsideDetector(camera,
                            moon_in_cam,
                            scenario.moon_radius_km,
                            scenario.attitude.fov_margin_px)) {
      continue;
    }
    FrameAttitude attitude;
    attitude.cam_from_j2000 = cam_from_j2000.normalized();
    attitude.body_from_j2000 =
        (scenario.cam_from_body.conjugate() * attitude.cam_from_j2000)
            .normalized();
    attitude.draws = draw;
    return attitude;
  }
  ThrowError("frame " + std::to_string(frame_index) +
             ": no pointing keeps the Moon inside the FOV");
}

FrameAttitude MoonTrackingPointing(const Scenario& scenario,
                                   const TruthSample& truth,
                                   int frame_index) {
  const AttitudeSpec& spec = scenario.attitude;
  spec.Check();
  const CameraModel& camera = scenario.camera;
  const Eigen::Vector3d sc_to_moon =
      truth.r_moon_j2000_km - truth.r_sc_j2000_km;
  const double distance_km = sc_to_moon.norm();
  LIMBNAV_REQUIRE(distance_km > scenario.moon_radius_km,
                  "frame " << frame_index << ": spacecraft inside the Moon");
  const Eigen::Vector3d los_j2000 = sc_to_moon / distance_km;
  // Image "up" at zero roll: J2000 north projected on the plane normal to
  // the line of sight.
  const Eigen::Vector3d north_j2000 = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d north_perp_j2000 =
      north_j2000 - north_j2000.dot(los_j2000) * los_j2000;
  LIMBNAV_REQUIRE(north_perp_j2000.norm() > 1e-3,
                  "frame " << frame_index
                           << ": the line of sight to the Moon is along J2000 "
                              "north; moon_tracking's roll is undefined");
  const Eigen::Vector3d up_j2000 = north_perp_j2000.normalized();
  const double roll_rad =
      (spec.roll_start_deg + spec.roll_rate_deg_per_h * truth.t_s / 3600.0) *
      M_PI / 180.0;
  // Boresight on the Moon's centre, north at roll_rad from up (-Y) towards
  // +X: the rotation maps up -> (sin, -cos, 0), los x up -> (cos, sin, 0)
  // and los -> (0, 0, 1).
  Eigen::Matrix3d axes_j2000;
  axes_j2000 << up_j2000, los_j2000.cross(up_j2000), los_j2000;
  Eigen::Matrix3d axes_cam;
  axes_cam << std::sin(roll_rad), std::cos(roll_rad), 0.0,  //
      -std::cos(roll_rad), std::sin(roll_rad), 0.0,         //
      0.0, 0.0, 1.0;
  const Eigen::Quaterniond centred_from_j2000(axes_cam *
                                              axes_j2000.transpose());
  // Pointing jitter: the Moon's centre at a pixel uniform in the disk of
  // radius tracking_jitter_px about the principal point (radius J sqrt(U):
  // the inverse of the radial CDF (r / J)^2 of a uniform disk).
  Rng rng(DeriveSeed(spec.seed, frame_index, kTrackingSalt));
  const double offset_px = spec.tracking_jitter_px * std::sqrt(Uniform01(&rng));
  const double offset_angle_rad = 2.0 * M_PI * Uniform01(&rng);
  const Eigen::Vector2d uv(
      camera.cx_px + offset_px * std::cos(offset_angle_rad),
      camera.cy_px + offset_px * std::sin(offset_angle_rad));
  const auto ray_in_cam = camera.PixelToRay(uv);
  LIMBNAV_REQUIRE(ray_in_cam.has_value(),
                  "frame " << frame_index << ": no ray through pixel ("
                           << uv.x() << ", " << uv.y() << ")");
  // The smallest rotation taking the boresight onto that pixel's ray.
  const Eigen::Quaterniond cam_from_centred =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), *ray_in_cam);
  const Eigen::Quaterniond cam_from_j2000 =
      (cam_from_centred * centred_from_j2000).normalized();
  LIMBNAV_REQUIRE(
      LimbInsideDetector(camera,
                         cam_from_j2000 * sc_to_moon,
                         scenario.moon_radius_km,
                         spec.fov_margin_px),
      "frame " << frame_index
               << ": with moon_tracking the Moon's limb leaves the detector "
                  "(attitude.tracking_jitter_px "
               << spec.tracking_jitter_px << ", fov_margin_px "
               << spec.fov_margin_px << ")");
  FrameAttitude attitude;
  attitude.cam_from_j2000 = cam_from_j2000;
  attitude.body_from_j2000 =
      (scenario.cam_from_body.conjugate() * cam_from_j2000).normalized();
  attitude.draws = 1;
  return attitude;
}

}  // namespace limbnav
