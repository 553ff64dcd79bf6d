// The navigation EKF of the reference study (DESIGN.md "Chain"): state
// x = [r, v, a_r, b] (nav_model.h), RK4 propagation of the state and STM in
// the Moon + Earth + Sun point-mass model, measurements moon_in_cam_km with
// the covariance of the position estimator, Joseph-form update with
// chi-square innovation gating (kalman_update.h), divergence detection.
//
// Measurement covariance. The Christian-Robinson covariance in
// measurements.csv (cov_*_km2) is computed for an edge-point noise of
// sigma_px = 1 px; it is linear in the pixel covariance, so for an edge
// noise of s px it is s^2 times the file's value. The filter uses
//   R = edge_sigma_px^2 C_file + sigma_att^2 (|m|^2 I - m m^T),
// the second term being the per-frame attitude-knowledge noise (a small
// rotation dtheta of the camera frame, isotropic with sigma_att per axis,
// moves the measured vector m by m x dtheta). The study used
// edge_sigma_px = 1 for the nominal images and 50 for the over-exposed ones.
//
// Divergence: the filter stops and reports FilterStatus::kDiverged (the
// remaining epochs are marked diverged, with no numbers) when the state or
// P becomes non-finite, P stops being positive definite, sqrt(trace P_rr)
// exceeds divergence_position_sigma_km, or divergence_consecutive_gated
// measurements in a row are gated (the NIS persistently huge).
#ifndef LIMBNAV_FILTER_EKF_H_
#define LIMBNAV_FILTER_EKF_H_

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "limbnav/filter/nav_model.h"

namespace limbnav {

// The filter's gravity: Moon, Earth, Sun point masses, no SRP.
DynamicsOptions NavPointMassGravity();

struct FilterOptions {
  // Force model of the filter (astro/dynamics.h). SRP off: the truth has it
  // and the residual acceleration a_r is there to absorb it.
  DynamicsOptions gravity = NavPointMassGravity();
  // Largest RK4 step [s]; intervals between frames are split into equal
  // steps no longer than this.
  double max_step_s = 300.0;
  // Residual acceleration a_r: Gauss-Markov time constant [s] and
  // steady-state 1-sigma per inertial axis [km/s^2]. The default sigma is
  // about twice the truth's SRP (1.3 * 4.54e-6 N/m^2 * 0.01 m^2/kg =
  // 5.9e-8 m/s^2 at 1 AU), the time constant one day.
  double acc_tau_s = 86400.0;
  double acc_sigma_kms2 = 1e-10;
  // Image-processing bias b: Gauss-Markov time constant [s] and
  // steady-state 1-sigma per camera axis (x, y, z) [km]. In-plane: the
  // 100 arcsec STR misalignment of Table 1 at 60,000 km is 29 km; along the
  // boresight: the study's circle-fit radius bias gives 200-250 km range
  // errors beyond 70,000 km.
  double bias_tau_s = 86400.0;
  Eigen::Vector3d bias_sigma_km = Eigen::Vector3d(30.0, 30.0, 150.0);
  // Consider parameter (Schmidt): 1 sigma [px] of a limb-radius bias common
  // to every frame of the image chain, which is not estimated. A radius
  // bias dr scales every measured range by (1 - dr / r_px) (Christian 2017,
  // range = R / sin(apparent half-angle)), a trajectory scale that the
  // dynamics barely observe over the arc; without it the filter averages
  // the frames' ranges as independent and becomes over-confident along the
  // boresight. 0 (default) turns it off; FilterOptionsForConfig sets the
  // chain's radius-bias level measured in docs/results.md (issue 4). Needs
  // each epoch's limb_radius_px.
  double consider_radius_bias_px = 0.0;
  // Estimate the radius bias instead of considering it: dr becomes a state
  // of the filter (a random constant, or first-order Gauss-Markov with
  // radius_bias_tau_s > 0), with consider_radius_bias_px as its prior and
  // steady-state 1 sigma, and the prediction m = m_geo (1 - dr / r_px) + b.
  // The range scale it carries is observable through the dynamics: the
  // range changes by 60 % over the arc while the Moon's apparent size
  // follows it (the study's filter absorbed the same error in b instead).
  bool estimate_radius_bias = false;
  double radius_bias_tau_s = 0.0;  // 0 = random constant
  // With either parameter on, the update of the augmented state is
  // iterated (kalman_update.h): h is bilinear in the position and dr, and
  // a Jacobian taken at a start 10 % of the range off points dr along the
  // wrong line of sight (docs/filter.md). At most this many
  // linearisations; 1 is the one-step EKF update.
  int max_update_iterations = 10;
  // Second consider parameter: 1 sigma [px] of a shift of the limb's
  // centre towards the Sun's direction on the sky, common to all frames
  // (the lit half-arc's share of the chain's bias). The STR's roll changes
  // from frame to frame, so b, in camera axes, cannot hold it. 0 = off.
  double consider_sun_offset_px = 0.0;
  // Edge-point noise [px] the estimator's covariance is scaled to (see the
  // header comment): 1 for nominal images, 50 for over-exposed ones.
  double edge_sigma_px = 1.0;
  // Per-frame attitude-knowledge noise [arcsec, 1 sigma per axis] added to
  // R (Table 1: 10 arcsec). 0 leaves it out.
  double attitude_sigma_arcsec = 10.0;
  // Innovation gate: a measurement whose NIS exceeds the chi-square
  // quantile of this probability (3 degrees of freedom) is not used; the
  // frame is logged as gated with its NIS. gate_enabled = false uses all.
  bool gate_enabled = true;
  double gate_probability = 0.9999;
  // Initial 1-sigma per axis (Table 1): position as a fraction of the range
  // to the Moon, velocity as a fraction of the speed (relative to the EMB,
  // in the dynamics' inertial frame).
  double initial_position_sigma_fraction = 0.10;
  double initial_velocity_sigma_fraction = 0.05;
  // Truth-free start only (InitialStateFromFirstMeasurement): 1-sigma of the
  // velocity guess per axis [km/s]. The default co-rotating guess misses
  // the halo's velocity in the Earth-Moon rotating frame (up to ~0.2 km/s
  // along the LUMIO-like orbit), so this is larger than 5% of the speed.
  double truth_free_velocity_sigma_kms = 0.3;
  // Divergence: bound on sqrt(trace(P_rr)) [km], and number of consecutive
  // gated measurements.
  double divergence_position_sigma_km = 1e6;
  int divergence_consecutive_gated = 36;

  // Throws limbnav::Error naming the field that is wrong.
  void Check() const;
  NavDynamicsParams DynamicsParams() const;
  // The NIS gate threshold (+inf when the gate is off).
  double GateThreshold() const;
};

// One epoch of the filter's input: a frame's time and attitude knowledge
// and, when the image chain produced one, the measurement.
struct NavEpoch {
  int frame = 0;
  double t_s = 0.0;    // seconds since the first frame
  double tdb_s = 0.0;  // TDB seconds past J2000
  std::string epoch_utc;
  // cam_from_body * body_from_j2000 * J2000_from_eclip, from the attitude
  // knowledge and mounting the filter is given (perturbed in Monte Carlo).
  Eigen::Matrix3d cam_from_eclip = Eigen::Matrix3d::Identity();
  bool has_measurement = false;
  Eigen::Vector3d moon_in_cam_km = Eigen::Vector3d::Zero();
  // The position estimator's covariance for sigma_px = 1 [km^2].
  Eigen::Matrix3d moon_cov_km2 = Eigen::Matrix3d::Identity();
  // The fitted limb radius [px] (measurements.csv radius_px), for the
  // consider radius bias; NaN when unknown.
  double limb_radius_px = std::numeric_limits<double>::quiet_NaN();
  // "ok", the image chain's status for frames without a measurement, or
  // "missing" when measurements.csv has no row for the frame.
  std::string measurement_status = "missing";
};

// The filter tuning for a limb-chain configuration and its pipeline
// ("nominal" or "overexposed"). "paper": the defaults above, the study's
// filter. "default": the tuning found with the 20-run campaigns of
// docs/filter.md ("Tuning for the default chain") on the nominal set: b
// with 30 km per camera axis and a 0.6 h time constant, and the chain's
// radius bias as a consider parameter at the level measured on that image
// set (docs/results.md, issue 4): 0.05 px nominal, 0.15 px over-exposed.
// Anything else: the defaults.
FilterOptions FilterOptionsForConfig(const std::string& config,
                                     const std::string& pipeline);

// Where and how the filter starts.
struct NavInitialState {
  int epoch_index = 0;  // the epoch x and P refer to
  NavVector x = NavVector::Zero();
  NavMatrix P = NavMatrix::Identity();
  // True when x was built from that epoch's measurement (which is then not
  // used a second time).
  bool from_measurement = false;
};

enum class NavEpochStatus {
  kNotInitialized,  // before the initial epoch
  kPropagated,      // no measurement: prediction only
  kUpdated,         // measurement used
  kGated,           // measurement rejected by the innovation gate
  kInitialized,     // the initial epoch (from_measurement)
  kDiverged,        // after divergence: no estimate
};
const char* NavEpochStatusName(NavEpochStatus status);

struct NavEpochEstimate {
  NavEpochStatus status = NavEpochStatus::kNotInitialized;
  NavVector x = NavVector::Constant(std::numeric_limits<double>::quiet_NaN());
  NavMatrix P = NavMatrix::Constant(std::numeric_limits<double>::quiet_NaN());
  // z - h(x^-) [km, camera frame] and its NIS; NaN without a measurement.
  Eigen::Vector3d innovation_km =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double nis = std::numeric_limits<double>::quiet_NaN();
  // The estimated radius bias and its 1 sigma [px] (estimate_radius_bias;
  // NaN otherwise).
  double radius_bias_px = std::numeric_limits<double>::quiet_NaN();
  double radius_bias_sigma_px = std::numeric_limits<double>::quiet_NaN();
  bool gated() const { return status == NavEpochStatus::kGated; }
  bool has_estimate() const {
    return status != NavEpochStatus::kNotInitialized &&
           status != NavEpochStatus::kDiverged;
  }
};

enum class FilterStatus { kOk, kDiverged };
const char* FilterStatusName(FilterStatus status);

struct FilterRun {
  FilterStatus status = FilterStatus::kOk;
  // Why it diverged (empty when ok), naming the frame.
  std::string message;
  int diverged_epoch = -1;
  int num_updates = 0;
  int num_gated = 0;
  // Iterated updates of the augmented state (consider or estimated
  // parameters): the most linearisations one update took, and how many
  // updates stopped at the iteration limit without meeting the tolerance
  // (applied with their last iterate, and logged).
  int max_update_iterations = 0;
  int num_unconverged_updates = 0;
  double gate_threshold = 0.0;
  std::vector<NavEpochEstimate> epochs;  // one per input epoch
};

// The stage epochs of the whole input (nav_model.h), for a shared table.
std::shared_ptr<const BodyEnvironmentTable> BuildNavEnvironmentTable(
    const std::vector<NavEpoch>& epochs,
    const FilterOptions& options,
    int threads = 1);

// Throws limbnav::Error if epochs are not strictly increasing in time and
// frame number (duplicates or unsorted input), are non-finite, or a
// measurement has non-finite values.
void CheckNavEpochs(const std::vector<NavEpoch>& epochs);

// Runs the filter over all epochs. table: from BuildNavEnvironmentTable for
// the same epochs (null: computed on the fly, ~100x slower). Throws
// limbnav::Error for bad input (options, epochs, initial state); divergence
// is a status.
FilterRun RunNavFilter(const std::vector<NavEpoch>& epochs,
                       const NavInitialState& initial,
                       const FilterOptions& options,
                       std::shared_ptr<const BodyEnvironmentTable> table);

// Table 1 initial covariance: diag(s_r^2 I, s_v^2 I, sigma_a^2 I, sigma_b^2)
// with s_r = initial_position_sigma_fraction * range_km and s_v =
// initial_velocity_sigma_fraction * speed_kms.
NavMatrix InitialCovariance(const FilterOptions& options,
                            double range_km,
                            double speed_kms);

// Truth-free start at the first epoch with a measurement:
//   r0 = r_moon - C^T z  (b0 = 0, a_r0 = 0),
//   v0 = velocity_guess_eclip_kms if given, else the co-rotating guess
//        v0 = w x r0 with w = (r_M x v_M) / |r_M|^2 the angular velocity of
//        the EMB-Moon line (ephemeris), the velocity a point fixed in the
//        Earth-Moon rotating frame would have;
//   sigma_r = initial_position_sigma_fraction * |z|,
//   sigma_v = truth_free_velocity_sigma_kms.
// Throws limbnav::Error if no epoch has a measurement.
NavInitialState InitialStateFromFirstMeasurement(
    const std::vector<NavEpoch>& epochs,
    const FilterOptions& options,
    const std::optional<Eigen::Vector3d>& velocity_guess_eclip_kms =
        std::nullopt);

}  // namespace limbnav

#endif  // LIMBNAV_FILTER_EKF_H_
