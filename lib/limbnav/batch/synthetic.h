// A synthetic arc for the batch's tests and benchmark (it makes truth, so
// it is a library of its own, batch_synthetic, that the batch library does
// not link; the link rule forbids it to every estimator).
//
// Truth: a spacecraft state relative to the Moon propagated with DOP853
// (astro/integrators.h) under the point masses of astro/dynamics.h (a
// different integrator from the batch's RK4); a camera pointed near the
// Moon with a random off-axis angle and roll per frame; the limb of the
// Moon as a sphere, sampled on an arc of each frame and projected with the
// true CameraModel (camera_model.h, not the templated projection); each
// point moved outwards by the radius bias along the image of the great
// circle through the Moon's centre (the bias as limb_residual.h defines
// it), then optional Gaussian noise across the limb.
// Knowledge: the attitude with an optional white error per frame.
#ifndef LIMBNAV_BATCH_SYNTHETIC_H_
#define LIMBNAV_BATCH_SYNTHETIC_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "limbnav/batch/batch.h"
#include "limbnav/camera/camera_model.h"

namespace limbnav {

struct SyntheticArcOptions {
  int frames = 60;                  // number of frames
  double step_s = 300.0;            // between frames [s]
  double start_tdb_s = 8.5e8;       // first epoch, TDB s past J2000 (2026)
  double range_km = 60000.0;        // initial distance from the Moon [km]
  double relative_speed_kms = 0.3;  // initial speed relative to the Moon
  int points_per_frame = 40;        // limb points per frame
  double arc_deg = 160.0;           // lit arc sampled per frame [deg]
  double max_off_axis_deg = 6.0;    // Moon centre up to this from the boresight
  double radius_bias_px = 0.0;      // true limb-radius bias [px, outwards]
  double noise_px = 0.0;            // Gaussian noise across the limb [px]
  double attitude_white_arcsec = 0.0;  // knowledge error per axis [arcsec]
  double moon_radius_km = 1737.4;
  std::uint64_t seed = 1;
};

struct SyntheticArc {
  std::vector<BatchFrame> frames;  // what the batch sees (knowledge)
  // Truth.
  std::vector<BatchState> states;  // r, v (a_r = 0), ECLIPJ2000, EMB
  std::vector<Eigen::Matrix3d> cam_from_eclip;
  CameraModel camera;
  Eigen::Quaterniond cam_from_body = Eigen::Quaterniond::Identity();
  double radius_bias_px = 0.0;
};

// `camera` and `cam_from_body` are the true ones.
SyntheticArc MakeSyntheticArc(const SyntheticArcOptions& options,
                              const CameraModel& camera,
                              const Eigen::Quaterniond& cam_from_body);

// The AASTR-like camera with the default lens distortion
// (calibration/cameras/aastr_default.yaml's values).
CameraModel SyntheticDistortedCamera();

struct StarCatalog;
// Synthetic star frames: the catalogue's stars brighter than max_vmag
// projected with the true camera (CameraModel::Project, through
// PredictStars) at random attitudes (axis normal, angle up to 180 deg),
// frame numbers 0, frame_step, 2 frame_step, ...; Gaussian noise of
// noise_px per axis on the centroids. The attitude is the true one
// (knowledge without error).
std::vector<BatchStarFrame> SyntheticStarFrames(
    const StarCatalog& catalog,
    const CameraModel& camera,
    const Eigen::Quaterniond& cam_from_body,
    int frames,
    int frame_step,
    double noise_px,
    std::uint64_t seed,
    double max_vmag = 6.0);

}  // namespace limbnav

#endif  // LIMBNAV_BATCH_SYNTHETIC_H_
