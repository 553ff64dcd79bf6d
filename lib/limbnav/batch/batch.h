// The batch estimator: the whole arc as one least-squares problem (Ceres)
// that estimates the trajectory and calibrates the camera. docs/batch.md
// has the equations and the choices; limb_residual.h and
// dynamics_residual.h the residuals.
//
// Unknowns (parameter blocks):
//   intrinsics      fx, fy, cx, cy, k1, k2, k3, p1, p2 (camera_projection.h)
//   cam_from_body   the mounting, a quaternion on EigenQuaternionManifold
//   radius_bias_px  the chain's limb-radius bias [px, outwards positive]
//   x_k             r, v, a_r per frame (ECLIPJ2000, EMB; km, km/s, km/s^2)
//   dtheta_k        attitude knowledge error per frame, white and
//                   Gauss-Markov parts (rad), when modelled
// Each calibration group is fixed (SubsetManifold / constant block), held
// by a prior from the calibration file's uncertainty section, or free.
//
// Inputs are knowledge only: limb points, the frames' epochs and attitude
// knowledge, and a calibration file. No truth enters (the link rule keeps
// sim, render, eval and mc out of this module).
#ifndef LIMBNAV_BATCH_BATCH_H_
#define LIMBNAV_BATCH_BATCH_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "limbnav/batch/dynamics_residual.h"
#include "limbnav/batch/single_shooting.h"
#include "limbnav/camera/camera_projection.h"
#include "limbnav/io/calibration.h"

namespace limbnav {

// What the batch knows of one frame.
struct BatchFrame {
  int frame = 0;
  double tdb_s = 0.0;  // epoch, TDB seconds past J2000
  // Attitude knowledge body_from_j2000 (frames.csv).
  Eigen::Quaterniond body_from_j2000 = Eigen::Quaterniond::Identity();
  // Limb points in distorted pixels and their 1 sigma [px].
  std::vector<Eigen::Vector2d> points_uv_px;
  std::vector<double> sigma_px;
  // Factor on every sigma of the frame for the correlation of the points
  // of one window (sqrt(n_points / n_independent) of measurements.csv;
  // 1 = independent points).
  double sigma_inflation = 1.0;
  // Known offset of this frame's limb points [px, outwards] (e.g. the
  // chain's mean terrain silhouette excess, measurements.csv
  // topography_excess_px); 0 = none.
  double limb_offset_px = 0.0;
  // Knowledge for corrections of the points before the solve (apps/
  // batch.cc, --sun_offset and --terrain_points); the solver reads neither.
  // The Sun's direction in camera axes (frames.csv sun_in_cam) and the
  // chain's estimate of the Moon's position (measurements.csv
  // moon_in_cam_*_km; NaN without one).
  Eigen::Vector3d sun_in_cam = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d chain_moon_in_cam_km =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

// What the batch knows of one star frame (batch/star_measurement.h makes
// it from the segments): the attitude knowledge of its own pointing and
// the identified stars, measured centroid and catalogue direction.
struct BatchStarFrame {
  int frame = 0;
  Eigen::Quaterniond body_from_j2000 = Eigen::Quaterniond::Identity();
  std::vector<Eigen::Vector2d> uv_px;      // distorted centroids
  std::vector<Eigen::Vector3d> dir_j2000;  // catalogue directions, unit
};

enum class BatchParameterMode {
  kFixed,  // held at the calibration file's value
  kPrior,  // estimated with the file's 1 sigma as a prior
  kFree,   // estimated without a prior
};
// "fixed", "prior", "free"; ParseBatchParameterMode throws naming `what`.
const char* BatchParameterModeName(BatchParameterMode mode);
BatchParameterMode ParseBatchParameterMode(const std::string& text,
                                           const std::string& what);

struct BatchOptions {
  // Calibration groups (the prior sigmas come from the calibration file's
  // uncertainty section: focal_length_px for fx and fy, principal_point_px,
  // distortion_fraction times |k_i|, misalignment_arcsec per axis, and
  // limb.radius_bias_sigma_px; a prior with a zero sigma is refused).
  BatchParameterMode focal = BatchParameterMode::kPrior;       // fx, fy
  BatchParameterMode center = BatchParameterMode::kPrior;      // cx, cy
  BatchParameterMode distortion = BatchParameterMode::kPrior;  // k1..k3
  BatchParameterMode tangential = BatchParameterMode::kFixed;  // p1, p2
  BatchParameterMode misalignment = BatchParameterMode::kPrior;
  BatchParameterMode radius_bias = BatchParameterMode::kFree;
  // A radius bias that drifts over the arc: 0 = one constant (the
  // default); > 0 = one value per segment of this length [s], tied
  // between consecutive segments by a random walk whose increment over a
  // segment has the 1 sigma radius_bias_drift_px * sqrt(segment / 1 day).
  // The limb points' offset from the true limb is not constant (it follows
  // the range and phase, docs/batch.md "What limits it"); one constant
  // aliases its change into the range. The reported radius bias is then
  // the points-weighted mean of the segments (with its sigma), the
  // segments are in BatchResult::radius_bias_segments; a prior
  // (radius_bias = kPrior) holds the first segment.
  double radius_bias_segment_s = 0.0;
  double radius_bias_drift_px = 0.0;  // [px per sqrt(day)]
  // What the caller did to the limb points before the solve, recorded in
  // batch.json only (the batch itself does not apply them; apps/batch.cc,
  // --sun_offset and --terrain_points): the Sun offset moved against the
  // Sun's image direction [px, 0 = none], and whether each point was moved
  // onto the sphere's limb by the chain's topography correction.
  double points_sun_offset_px = 0.0;
  bool points_terrain_corrected = false;
  // The trajectory through the dynamics; without them every frame's
  // position is free (velocity and a_r held) and frames without points are
  // dropped.
  bool dynamics = true;
  // With dynamics: single shooting (x0 and segment accelerations,
  // single_shooting.h; the default, docs/batch.md says why) or multiple
  // shooting (a state per frame, dynamics_residual.h).
  bool multiple_shooting = false;
  BatchDynamicsModel dynamics_model;
  // Single shooting: length of the residual-acceleration segments [s].
  double acc_segment_s = 21600.0;
  // Per-frame attitude knowledge error as nuisance parameters (white and
  // Gauss-Markov parts with the calibration file's attitude model).
  bool attitude_nuisance = true;
  // Star frames (the star_frames argument of SolveBatch): their residuals
  // enter when true (star_residual.h), each frame with its own attitude
  // knowledge error as a white nuisance of the model's total sigma
  // (uncertainty.attitude, sqrt(white^2 + markov^2)) when
  // attitude_nuisance is on. star_sigma_px: the centroid's 1 sigma per
  // axis (docs/batch.md, "Star frames", says where 0.15 px comes from).
  bool stars = true;
  double star_sigma_px = 0.15;
  // Huber loss threshold on the normalised limb residual [sigma]; <= 0:
  // plain least squares. The star residuals get their own Huber loss of
  // the same threshold.
  double huber_sigma = 3.0;
  // Second, redescending stage of the robust loss [sigma]; 0: off. The
  // Huber loss bounds an outlier's influence but does not remove it: a
  // coherent fault (one frame's whole limb 5 px off, 50 sigma) still moved
  // the focal length by 5.6 of its sigmas in tests/
  // fault_injection_batch_test.cc. With reject_sigma > 0 the problem is
  // solved again from the Huber solution with Tukey's biweight loss of this
  // threshold (ceres::TukeyLoss; Beaton and Tukey 1974), whose influence
  // is zero beyond it, so gross outliers drop out of the estimate and of
  // its covariance. 4.685 is the usual choice (95% efficiency for
  // Gaussian residuals). Needs huber_sigma > 0.
  double reject_sigma = 0.0;
  // Solver.
  int max_iterations = 100;
  double function_tolerance = 1e-14;
  double gradient_tolerance = 1e-16;
  // 1e-12 of |x| (0.4 mm on the 4e5 km position): near the solution the
  // cost's rounding noise (1e-13 to 6e-13 of it over 1e5 residuals) rejects
  // every further step, so a tighter tolerance only adds failed steps.
  double parameter_tolerance = 1e-12;
  int threads = 2;
  // Covariance of the calibration and the positions (batch.cc: the
  // marginal of the attitude nuisance, or ceres::Covariance).
  bool covariance = true;
  // |correlation| above which a pair of calibration parameters is reported.
  double correlation_warning = 0.95;
  // Initial trajectory: Christian-Robinson positions per frame from the
  // points with the initial calibration, smoothed by a local quadratic over
  // this half-width in time (velocity from its slope).
  double init_half_window_s = 1800.0;
  // Or the initial trajectory itself (r, v, a_r per frame of the input, in
  // order; e.g. a filter's output): empty = the horizon initialisation.
  std::vector<BatchState> initial_states;
  // Throws limbnav::Error naming the field.
  void Check() const;
};

struct BatchParameterEstimate {
  std::string name;
  double initial = 0.0;
  double estimate = 0.0;
  double sigma = NAN;  // NaN when fixed or without covariance
  BatchParameterMode mode = BatchParameterMode::kFixed;
};

struct BatchStateEstimate {
  int frame = 0;
  double tdb_s = 0.0;
  BatchState x = BatchState::Zero();  // r, v, a_r (ECLIPJ2000, EMB)
  // (single shooting: a_r is the frame's segment acceleration)
  // Covariance of r and v (ECLIPJ2000) [km^2, km^2/s^2, km^2/s]; NaN
  // without covariance.
  Eigen::Matrix<double, 6, 6> cov_rv =
      Eigen::Matrix<double, 6, 6>::Constant(NAN);
  // cam_from_eclip with the estimated mounting and the attitude knowledge
  // (corrected by the nuisance when estimated).
  Eigen::Matrix3d cam_from_eclip = Eigen::Matrix3d::Identity();
  Eigen::Vector3d dtheta_rad = Eigen::Vector3d::Zero();  // white + markov
  int n_points = 0;
  double rms_px = NAN;  // rms distance of the frame's points [px]
};

struct BatchResult {
  bool converged = false;      // Ceres reported CONVERGENCE
  bool usable = false;         // a solution exists (may not be converged)
  bool covariance_ok = false;  // ceres::Covariance succeeded
  std::string message;         // Ceres' termination message
  std::string covariance_message;
  int iterations = 0;
  double wall_s = 0.0;
  double initial_cost = 0.0, final_cost = 0.0;
  int n_frames = 0, n_frames_with_points = 0, n_points = 0;
  int n_downweighted = 0;        // points beyond huber_sigma at the solution
  int n_rejected = 0;  // points beyond reject_sigma (no weight), if it is on
  int stars_used = 0;        // star residuals (2 each) in the problem
  int star_frames_used = 0;  // star frames with at least one of them
  double star_weighted_rms = NAN;     // rms per axis, normalised
  double star_residual_rms_px = NAN;  // rms per axis [px]
  double weighted_rms = NAN;     // rms of the normalised limb residuals
  // The same over the points' own sigmas, without the correlated-point
  // inflation (BatchFrame::sigma_inflation): ~1 when sigma_px is the
  // points' noise, while weighted_rms is ~sqrt(n_independent / n_points).
  double weighted_rms_points = NAN;
  double residual_rms_px = NAN;  // rms limb distance [px]
  std::vector<BatchParameterEstimate> calibration;  // fx..p2, radius_bias_px
  // Mounting: the rotation from the initial to the estimated mounting
  // (camera axes, rotation vector) and its 1 sigma per camera axis.
  Eigen::Vector3d misalignment_change_arcsec = Eigen::Vector3d::Zero();
  Eigen::Vector3d misalignment_sigma_arcsec = Eigen::Vector3d::Constant(NAN);
  Eigen::Quaterniond cam_from_body = Eigen::Quaterniond::Identity();
  CameraModel camera;
  double radius_bias_px = 0.0;
  // With a drifting radius bias (BatchOptions::radius_bias_segment_s > 0):
  // each segment's start [s after the first frame], estimate and 1 sigma
  // [px], and its points; empty otherwise.
  struct RadiusBiasSegment {
    double t0_s = 0.0;
    double estimate_px = 0.0;
    double sigma_px = NAN;
    int n_points = 0;
  };
  std::vector<RadiusBiasSegment> radius_bias_segments;
  // Correlation of the estimated calibration parameters (names in
  // correlation_names: free intrinsics, misalignment_{x,y,z}, radius bias).
  std::vector<std::string> correlation_names;
  Eigen::MatrixXd correlation;
  std::vector<std::string> correlation_warnings;
  std::vector<BatchStateEstimate> trajectory;
  // The calibration file with the estimate (source "batch").
  SensorCalibration calibrated;
  std::string full_report;  // Ceres' FullReport()
};

// Solves the arc. Throws limbnav::Error for bad input (no frame with
// points, unsorted epochs, a frame that cannot be initialised, a prior
// with zero sigma); a solver that does not converge or a singular
// covariance are reported in the result.
BatchResult SolveBatch(const std::vector<BatchFrame>& frames,
                       const SensorCalibration& calibration,
                       const BatchOptions& options,
                       const std::vector<BatchStarFrame>& star_frames = {});

// body_from_j2000 * J2000_from_eclip.
Eigen::Matrix3d BodyFromEclip(const Eigen::Quaterniond& body_from_j2000);

}  // namespace limbnav

#endif  // LIMBNAV_BATCH_BATCH_H_
