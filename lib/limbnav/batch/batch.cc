#include "limbnav/batch/batch.h"

#include <ceres/ceres.h>
#include <ceres/dynamic_autodiff_cost_function.h>
#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

#include "limbnav/astro/frames.h"
#include "limbnav/batch/limb_point_cost.h"
#include "limbnav/batch/limb_residual.h"
#include "limbnav/batch/marginal_covariance.h"
#include "limbnav/batch/single_shooting.h"
#include "limbnav/batch/star_residual.h"
#include "limbnav/opnav/locate.h"
#include "limbnav/util/error.h"

namespace limbnav {
namespace {

constexpr double kArcsecPerRad = 180.0 / M_PI * 3600.0;

bool Estimated(BatchParameterMode mode) {
  return mode != BatchParameterMode::kFixed;
}

BatchParameterMode IntrinsicMode(const BatchOptions& o, int index) {
  switch (index) {
    case kIntrinsicFx:
    case kIntrinsicFy:
      return o.focal;
    case kIntrinsicCx:
    case kIntrinsicCy:
      return o.center;
    case kIntrinsicK1:
    case kIntrinsicK2:
    case kIntrinsicK3:
      return o.distortion;
    default:
      return o.tangential;
  }
}

// The calibration file's 1 sigma of an intrinsic (0 when it has none).
double IntrinsicPriorSigma(const SensorCalibration& c, int index) {
  const CalibrationUncertainty& u = c.uncertainty;
  const auto params = ToIntrinsics(c.camera);
  switch (index) {
    case kIntrinsicFx:
    case kIntrinsicFy:
      return u.focal_length_px;
    case kIntrinsicCx:
    case kIntrinsicCy:
      return u.principal_point_px;
    case kIntrinsicK1:
    case kIntrinsicK2:
    case kIntrinsicK3:
      return u.distortion_fraction * std::abs(params[index]);
    default:
      return 0.0;
  }
}

// Rotation vector of a quaternion (shortest rotation).
Eigen::Vector3d RotationVector(const Eigen::Quaterniond& q) {
  const Eigen::AngleAxisd aa(q.w() < 0.0 ? Eigen::Quaterniond(-q.coeffs()) : q);
  return aa.angle() * aa.axis();
}

struct InitialPosition {
  bool ok = false;
  Eigen::Vector3d r_eclip_km = Eigen::Vector3d::Zero();
};

// Local quadratic fit r(t) = a + b dt + c dt^2 per axis to the positions
// within half_window_s of t (at least 3 of them; the window grows to the
// 5 nearest when fewer are inside).
bool LocalQuadratic(const std::vector<double>& t,
                    const std::vector<InitialPosition>& positions,
                    int k,
                    double half_window_s,
                    Eigen::Vector3d* r,
                    Eigen::Vector3d* v) {
  std::vector<int> used;
  for (int j = 0; j < static_cast<int>(t.size()); ++j) {
    if (positions[j].ok && std::abs(t[j] - t[k]) <= half_window_s) {
      used.push_back(j);
    }
  }
  if (used.size() < 5) {
    used.clear();
    for (int j = 0; j < static_cast<int>(t.size()); ++j) {
      if (positions[j].ok) used.push_back(j);
    }
    std::sort(used.begin(), used.end(), [&](int a, int b) {
      return std::abs(t[a] - t[k]) < std::abs(t[b] - t[k]);
    });
    if (used.size() > 5) used.resize(5);
  }
  if (used.size() < 3) return false;
  Eigen::MatrixXd A(used.size(), 3);
  Eigen::MatrixXd B(used.size(), 3);
  // Time in units of the window for conditioning.
  const double scale = std::max(half_window_s, 1.0);
  for (size_t i = 0; i < used.size(); ++i) {
    const double dt = (t[used[i]] - t[k]) / scale;
    A.row(i) << 1.0, dt, dt * dt;
    B.row(i) = positions[used[i]].r_eclip_km.transpose();
  }
  const Eigen::Matrix3d normal = A.transpose() * A;
  if (std::abs(normal.determinant()) < 1e-12) return false;
  const Eigen::MatrixXd coef = normal.ldlt().solve(A.transpose() * B);
  *r = coef.row(0).transpose();
  *v = coef.row(1).transpose() / scale;
  return true;
}

// Scaling of the single-shooting parameters: x0 = [r; v Ts], a Ts^2
// (all in km, as dynamics_residual.h's state scaling).
Eigen::VectorXd ShotUnscale(int num_parameters) {
  const double ts = kStateTimeScaleS;
  Eigen::VectorXd d = Eigen::VectorXd::Ones(num_parameters);
  d.segment<3>(3).setConstant(1.0 / ts);
  d.tail(num_parameters - 6).setConstant(1.0 / (ts * ts));
  return d;
}

// Propagates the single-shooting trajectory once per evaluation point and
// keeps the frames' states and their sensitivities to the scaled
// parameters, for every limb residual of the evaluation.
class TrajectoryCache : public ceres::EvaluationCallback {
 public:
  TrajectoryCache(const SingleShootingTrajectory* trajectory,
                  const double* x0_scaled,
                  const double* a_scaled)
      : trajectory_(trajectory),
        x0_scaled_(x0_scaled),
        a_scaled_(a_scaled),
        unscale_(ShotUnscale(trajectory->num_parameters())) {}

  void PrepareForEvaluation(bool evaluate_jacobians,
                            bool new_evaluation_point) override {
    if (!new_evaluation_point && (have_jacobians_ || !evaluate_jacobians)) {
      return;
    }
    Update(evaluate_jacobians);
  }

  void Update(bool with_sensitivities) {
    const int np = trajectory_->num_parameters();
    Eigen::VectorXd p(np);
    for (int i = 0; i < 6; ++i) p[i] = x0_scaled_[i];
    for (int i = 6; i < np; ++i) p[i] = a_scaled_[i - 6];
    const Eigen::VectorXd x = p.cwiseProduct(unscale_);
    trajectory_->Propagate(x.head<6>(),
                           x.tail(np - 6),
                           &states_,
                           with_sensitivities ? &sensitivities_ : nullptr);
    if (with_sensitivities) {
      for (Eigen::MatrixXd& S : sensitivities_) S = S * unscale_.asDiagonal();
    }
    have_jacobians_ = with_sensitivities;
  }

  const Vector6d& state(int k) const { return states_[k]; }
  // d[r; v](t_k) / d(scaled parameters), 6 x num_parameters.
  const Eigen::MatrixXd& sensitivity(int k) const { return sensitivities_[k]; }

 private:
  const SingleShootingTrajectory* trajectory_;
  const double* x0_scaled_;
  const double* a_scaled_;
  Eigen::VectorXd unscale_;
  std::vector<Vector6d> states_;
  std::vector<Eigen::MatrixXd> sensitivities_;
  bool have_jacobians_ = false;
};

// One step of the drifting radius bias's random walk: (b_j - b_{j-1}) / q
// [px / px].
class BiasStep {
 public:
  explicit BiasStep(double q_px) : inv_q_(1.0 / q_px) {}
  template <typename T>
  bool operator()(const T* b_prev, const T* b_next, T* residual) const {
    residual[0] = (b_next[0] - b_prev[0]) * inv_q_;
    return true;
  }
  static ceres::CostFunction* Create(double q_px) {
    return new ceres::AutoDiffCostFunction<BiasStep, 1, 1, 1>(
        new BiasStep(q_px));
  }

 private:
  double inv_q_;
};

// The limb residual of limb_residual.h with the frame's position taken
// from the single-shooting trajectory: blocks intrinsics (9),
// cam_from_body (4), x0 (6), a (3 J), dtheta white (3), dtheta markov (3),
// radius bias (1). The chain rule d res / d p = (d res / d r_k) S_k[0:3].
class ShotLimbCost : public ceres::CostFunction {
 public:
  ShotLimbCost(const LimbPointObservation& observation,
               const TrajectoryCache* cache,
               int frame_index,
               int num_segments)
      : inner_(new LimbPointPositionCost(observation)),
        functor_(observation),
        cache_(cache),
        k_(frame_index) {
    set_num_residuals(1);
    *mutable_parameter_block_sizes() = {
        kIntrinsicsSize, 4, 6, 3 * num_segments, 3, 3, 1};
  }

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    const Eigen::Vector3d r = cache_->state(k_).head<3>();
    const double dtheta[3] = {parameters[4][0] + parameters[5][0],
                              parameters[4][1] + parameters[5][1],
                              parameters[4][2] + parameters[5][2]};
    const double* inner_parameters[5] = {
        parameters[0], parameters[1], r.data(), dtheta, parameters[6]};
    if (jacobians == nullptr) {
      return inner_->Evaluate(inner_parameters, residuals, nullptr);
    }
    double J_r_data[3];
    double J_dtheta[3];
    const bool want_r = jacobians[2] != nullptr || jacobians[3] != nullptr;
    const bool want_dtheta = jacobians[4] != nullptr || jacobians[5] != nullptr;
    double* inner_jacobians[5] = {jacobians[0],
                                  jacobians[1],
                                  want_r ? J_r_data : nullptr,
                                  want_dtheta ? J_dtheta : nullptr,
                                  jacobians[6]};
    if (!inner_->Evaluate(inner_parameters, residuals, inner_jacobians)) {
      return false;
    }
    for (int b = 4; b <= 5; ++b) {
      if (jacobians[b] != nullptr) {
        for (int i = 0; i < 3; ++i) jacobians[b][i] = J_dtheta[i];
      }
    }
    if (want_r) {
      const Eigen::Map<const Eigen::RowVector3d> J_r(J_r_data);
      const Eigen::MatrixXd& S = cache_->sensitivity(k_);
      if (jacobians[2] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, 1, 6>> J_x0(jacobians[2]);
        J_x0.noalias() = J_r * S.topLeftCorner(3, 6);
      }
      if (jacobians[3] != nullptr) {
        const int na = static_cast<int>(S.cols()) - 6;
        Eigen::Map<Eigen::RowVectorXd> J_a(jacobians[3], na);
        J_a.noalias() = J_r * S.topRightCorner(3, na);
      }
    }
    return true;
  }

  const LimbPointResidual& functor() const { return functor_; }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  LimbPointResidual functor_;
  const TrajectoryCache* cache_;
  int k_;
};

// Initial single-shooting fit: x0 (scaled) to the horizon positions of the
// frames in `used`, 1 sigma sigma_km each axis, accelerations zero.
class HorizonFitCost : public ceres::CostFunction {
 public:
  HorizonFitCost(const SingleShootingTrajectory* trajectory,
                 const std::vector<InitialPosition>* positions,
                 std::vector<int> used,
                 double sigma_km)
      : trajectory_(trajectory),
        positions_(positions),
        used_(std::move(used)),
        sigma_km_(sigma_km) {
    set_num_residuals(3 * static_cast<int>(used_.size()));
    *mutable_parameter_block_sizes() = {6};
  }

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    const int np = trajectory_->num_parameters();
    const Eigen::VectorXd unscale = ShotUnscale(np);
    Vector6d x0;
    for (int i = 0; i < 6; ++i) x0[i] = parameters[0][i] * unscale[i];
    std::vector<Vector6d> states;
    std::vector<Eigen::MatrixXd> S;
    const bool want = jacobians != nullptr && jacobians[0] != nullptr;
    trajectory_->Propagate(
        x0, Eigen::VectorXd::Zero(np - 6), &states, want ? &S : nullptr);
    for (size_t i = 0; i < used_.size(); ++i) {
      const int k = used_[i];
      const Eigen::Vector3d e =
          (states[k].head<3>() - (*positions_)[k].r_eclip_km) / sigma_km_;
      for (int c = 0; c < 3; ++c) residuals[3 * i + c] = e[c];
      if (want) {
        for (int c = 0; c < 3; ++c) {
          for (int j = 0; j < 6; ++j) {
            jacobians[0][(3 * i + c) * 6 + j] =
                S[k](c, j) * unscale[j] / sigma_km_;
          }
        }
      }
    }
    return true;
  }

 private:
  const SingleShootingTrajectory* trajectory_;
  const std::vector<InitialPosition>* positions_;
  std::vector<int> used_;
  double sigma_km_;
};

// The Gauss-Markov step between segments j-1 and j of the one block that
// holds all segments' accelerations.
// Segment 0 gets the stationary prior a_0 / sigma instead.
struct SegmentStep {
  GaussMarkovStepPrior prior;
  int j;
  double stationary_sigma;
  template <typename T>
  bool operator()(T const* const* parameters, T* residual) const {
    if (j == 0) {
      for (int i = 0; i < 3; ++i) {
        residual[i] = parameters[0][i] / T(stationary_sigma);
      }
      return true;
    }
    return prior(parameters[0] + 3 * (j - 1), parameters[0] + 3 * j, residual);
  }
};

}  // namespace

const char* BatchParameterModeName(BatchParameterMode mode) {
  switch (mode) {
    case BatchParameterMode::kFixed:
      return "fixed";
    case BatchParameterMode::kPrior:
      return "prior";
    case BatchParameterMode::kFree:
      return "free";
  }
  return "?";
}

BatchParameterMode ParseBatchParameterMode(const std::string& text,
                                           const std::string& what) {
  if (text == "fixed") return BatchParameterMode::kFixed;
  if (text == "prior") return BatchParameterMode::kPrior;
  if (text == "free") return BatchParameterMode::kFree;
  throw Error(what + ": '" + text + "' is not one of fixed, prior, free");
}

Eigen::Matrix3d BodyFromEclip(const Eigen::Quaterniond& body_from_j2000) {
  return body_from_j2000.toRotationMatrix() * J2000FromEclipJ2000();
}

void BatchOptions::Check() const {
  dynamics_model.Check();
  LIMBNAV_REQUIRE(
      max_iterations > 0,
      "batch: max_iterations = " << max_iterations << " must be > 0");
  LIMBNAV_REQUIRE(threads > 0,
                  "batch: threads = " << threads << " must be > 0");
  LIMBNAV_REQUIRE(std::isfinite(huber_sigma),
                  "batch: huber_sigma must be finite");
  LIMBNAV_REQUIRE(std::isfinite(reject_sigma) && reject_sigma >= 0.0,
                  "batch: reject_sigma = " << reject_sigma << " must be >= 0");
  LIMBNAV_REQUIRE(reject_sigma == 0.0 || huber_sigma > 0.0,
                  "batch: reject_sigma needs huber_sigma > 0 (the first "
                  "stage of the robust loss)");
  LIMBNAV_REQUIRE(correlation_warning > 0.0 && correlation_warning <= 1.0,
                  "batch: correlation_warning = " << correlation_warning
                                                  << " must be in (0, 1]");
  LIMBNAV_REQUIRE(init_half_window_s > 0.0,
                  "batch: init_half_window_s must be > 0");
  LIMBNAV_REQUIRE(
      std::isfinite(radius_bias_segment_s) && radius_bias_segment_s >= 0.0,
      "batch: radius_bias_segment_s = " << radius_bias_segment_s
                                        << " must be >= 0");
  LIMBNAV_REQUIRE(
      radius_bias_segment_s == 0.0 ||
          (std::isfinite(radius_bias_drift_px) && radius_bias_drift_px > 0.0),
      "batch: a drifting radius bias (radius_bias_segment_s > 0) "
      "needs radius_bias_drift_px > 0, got "
          << radius_bias_drift_px);
  LIMBNAV_REQUIRE(
      radius_bias_segment_s == 0.0 || radius_bias != BatchParameterMode::kFixed,
      "batch: a drifting radius bias cannot be fixed");
  LIMBNAV_REQUIRE(std::isfinite(star_sigma_px) && star_sigma_px > 0.0,
                  "batch: star_sigma_px = " << star_sigma_px << " must be > 0");
  LIMBNAV_REQUIRE(function_tolerance > 0.0 && gradient_tolerance > 0.0 &&
                      parameter_tolerance > 0.0,
                  "batch: solver tolerances must be > 0");
}

BatchResult SolveBatch(const std::vector<BatchFrame>& frames_in,
                       const SensorCalibration& calibration,
                       const BatchOptions& options,
                       const std::vector<BatchStarFrame>& star_frames) {
  const auto start = std::chrono::steady_clock::now();
  options.Check();
  calibration.Check();
  LIMBNAV_REQUIRE(!frames_in.empty(), "batch: no frames");

  // Input checks, and without dynamics only the frames with points.
  std::vector<BatchFrame> frames;
  int frames_with_points = 0;
  for (size_t k = 0; k < frames_in.size(); ++k) {
    const BatchFrame& f = frames_in[k];
    LIMBNAV_REQUIRE(f.points_uv_px.size() == f.sigma_px.size(),
                    "batch: frame " << f.frame << " has "
                                    << f.points_uv_px.size() << " points and "
                                    << f.sigma_px.size() << " sigmas");
    LIMBNAV_REQUIRE(std::isfinite(f.tdb_s),
                    "batch: frame " << f.frame << ": non-finite epoch");
    if (k > 0) {
      LIMBNAV_REQUIRE(
          f.tdb_s > frames_in[k - 1].tdb_s,
          "batch: frame " << f.frame << ": epochs must strictly increase");
    }
    LIMBNAV_REQUIRE(
        std::isfinite(f.sigma_inflation) && f.sigma_inflation >= 1.0,
        "batch: frame " << f.frame << ": sigma_inflation " << f.sigma_inflation
                        << " must be >= 1");
    for (size_t i = 0; i < f.points_uv_px.size(); ++i) {
      LIMBNAV_REQUIRE(f.points_uv_px[i].allFinite() &&
                          std::isfinite(f.sigma_px[i]) && f.sigma_px[i] > 0.0,
                      "batch: frame " << f.frame << " point " << i
                                      << ": non-finite or sigma_px <= 0");
    }
    const bool has_points = f.points_uv_px.size() >= 3;
    if (has_points) ++frames_with_points;
    if (options.dynamics || has_points) frames.push_back(f);
  }
  LIMBNAV_REQUIRE(frames_with_points > 0,
                  "batch: no frame has limb points (at least 3 are needed in "
                  "one frame)");
  const int n = static_cast<int>(frames.size());

  BatchResult result;
  result.n_frames = n;
  result.n_frames_with_points = frames_with_points;

  // Prior sigmas that the chosen modes need.
  for (int i = 0; i < kIntrinsicsSize; ++i) {
    if (IntrinsicMode(options, i) == BatchParameterMode::kPrior) {
      LIMBNAV_REQUIRE(IntrinsicPriorSigma(calibration, i) > 0.0,
                      "batch: " << IntrinsicName(i)
                                << " has mode prior but the calibration's "
                                   "uncertainty gives it a zero sigma");
    }
  }
  if (options.misalignment == BatchParameterMode::kPrior) {
    LIMBNAV_REQUIRE(calibration.uncertainty.misalignment_arcsec > 0.0,
                    "batch: misalignment has mode prior but "
                    "uncertainty.misalignment_arcsec is 0");
  }
  if (options.radius_bias == BatchParameterMode::kPrior) {
    LIMBNAV_REQUIRE(calibration.limb.radius_bias_sigma_px > 0.0,
                    "batch: radius_bias has mode prior but "
                    "limb.radius_bias_sigma_px is 0");
  }

  // Environment (Moon position) and attitude per frame.
  std::vector<Eigen::Vector3d> moon_eclip_km(n);
  std::vector<Eigen::Matrix3d> body_from_eclip(n);
  std::vector<double> t(n);
  for (int k = 0; k < n; ++k) {
    moon_eclip_km[k] = ComputeDynamicsEnvironment(frames[k].tdb_s).moon_km;
    body_from_eclip[k] = BodyFromEclip(frames[k].body_from_j2000);
    t[k] = frames[k].tdb_s;
  }
  const double radius_km = calibration.moon.radius_km;

  // Initial trajectory: Christian-Robinson per frame with the initial
  // calibration, smoothed.
  std::vector<InitialPosition> initial(n);
  LocateOptions locate;
  locate.camera = calibration.camera;
  locate.body = HorizonBody::Sphere(radius_km);
  const Eigen::Matrix3d cam_from_body0 =
      calibration.cam_from_body.toRotationMatrix();
  for (int k = 0; k < n; ++k) {
    if (frames[k].points_uv_px.size() < 3) continue;
    LimbPointsFile points;
    points.uv_px = frames[k].points_uv_px;
    points.sigma_px = frames[k].sigma_px;
    const LocateResult located = Locate(points, locate);
    if (!located.ok()) continue;
    const Eigen::Matrix3d cam_from_eclip = cam_from_body0 * body_from_eclip[k];
    initial[k].ok = true;
    initial[k].r_eclip_km =
        moon_eclip_km[k] - cam_from_eclip.transpose() * located.moon_in_cam_km;
  }
  // Scaled states (dynamics_residual.h).
  std::vector<BatchState> states(n, BatchState::Zero());
  for (int k = 0; k < n; ++k) {
    Eigen::Vector3d r, v;
    if (!options.initial_states.empty()) {
      LIMBNAV_REQUIRE(options.initial_states.size() == frames_in.size(),
                      "batch: " << options.initial_states.size()
                                << " initial states for " << frames_in.size()
                                << " frames");
      states[k] = ScaledFromState(options.initial_states[k]);
      continue;
    }
    if (options.dynamics) {
      LIMBNAV_REQUIRE(
          LocalQuadratic(t, initial, k, options.init_half_window_s, &r, &v),
          "batch: frame " << frames[k].frame
                          << ": cannot initialise the trajectory (fewer than "
                             "3 frames with a horizon position nearby)");
    } else {
      LIMBNAV_REQUIRE(initial[k].ok,
                      "batch: frame " << frames[k].frame
                                      << ": no horizon position to start from");
      r = initial[k].r_eclip_km;
      v.setZero();
    }
    BatchState x = BatchState::Zero();
    x.segment<3>(0) = r;
    x.segment<3>(3) = v;
    states[k] = ScaledFromState(x);
  }

  // Calibration blocks.
  std::array<double, kIntrinsicsSize> intrinsics =
      ToIntrinsics(calibration.camera);
  const std::array<double, kIntrinsicsSize> intrinsics0 = intrinsics;
  Eigen::Quaterniond q0 = calibration.cam_from_body.normalized();
  double q_xyzw[4] = {q0.x(), q0.y(), q0.z(), q0.w()};
  const double radius_bias0 = calibration.limb.radius_bias_px;
  // The radius bias: one block, or one per segment of a drifting bias.
  std::vector<int> bias_segment(n, 0);
  int num_bias_segments = 1;
  if (options.radius_bias_segment_s > 0.0) {
    for (int k = 0; k < n; ++k) {
      bias_segment[k] = static_cast<int>(
          std::floor((t[k] - t[0]) / options.radius_bias_segment_s));
    }
    num_bias_segments = bias_segment[n - 1] + 1;
  }
  std::vector<double> radius_bias(num_bias_segments, radius_bias0);
  std::vector<std::array<double, 3>> dtheta_white(n, {0.0, 0.0, 0.0});
  std::vector<std::array<double, 3>> dtheta_markov(n, {0.0, 0.0, 0.0});

  // Single shooting: x0 and the segment accelerations (scaled), fitted to
  // the horizon positions first, over growing spans of the arc (6 h, 1 day,
  // all) so that the propagation never starts far from them.
  const bool single_shooting = options.dynamics && !options.multiple_shooting;
  std::unique_ptr<SingleShootingTrajectory> trajectory;
  std::unique_ptr<TrajectoryCache> cache;
  std::array<double, 6> x0_scaled{};
  std::vector<double> a_scaled;
  if (single_shooting) {
    trajectory = std::make_unique<SingleShootingTrajectory>(
        options.dynamics_model, t, options.acc_segment_s);
    for (int i = 0; i < 6; ++i) x0_scaled[i] = states[0][i];
    a_scaled.assign(3 * trajectory->num_segments(), 0.0);
    if (options.initial_states.empty()) {
      for (double span_s : {21600.0, 86400.0, 1e300}) {
        std::vector<int> used;
        double mean_range_km = 0.0;
        for (int k = 0; k < n; ++k) {
          if (initial[k].ok && t[k] - t[0] <= span_s) {
            used.push_back(k);
            mean_range_km += (initial[k].r_eclip_km - moon_eclip_km[k]).norm();
          }
        }
        if (used.size() < 3) continue;
        mean_range_km /= used.size();
        ceres::Problem fit;
        fit.AddResidualBlock(
            new HorizonFitCost(
                trajectory.get(), &initial, used, 0.01 * mean_range_km),
            new ceres::CauchyLoss(3.0),
            x0_scaled.data());
        ceres::Solver::Options fit_options;
        fit_options.linear_solver_type = ceres::DENSE_QR;
        fit_options.max_num_iterations = 50;
        fit_options.logging_type = ceres::SILENT;
        ceres::Solver::Summary fit_summary;
        ceres::Solve(fit_options, &fit, &fit_summary);
        if (t[n - 1] - t[0] <= span_s) break;
      }
    } else {
      for (int i = 0; i < 3; ++i) {
        a_scaled[i] = states[0][6 + i];
      }
    }
    cache = std::make_unique<TrajectoryCache>(
        trajectory.get(), x0_scaled.data(), a_scaled.data());
    cache->Update(false);
  }

  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  problem_options.evaluation_callback = cache.get();
  ceres::Problem problem(problem_options);
  // Wrapped, so that the second stage (reject_sigma) can swap it.
  ceres::LossFunctionWrapper* loss =
      options.huber_sigma > 0.0 ? new ceres::LossFunctionWrapper(
                                      new ceres::HuberLoss(options.huber_sigma),
                                      ceres::TAKE_OWNERSHIP)
                                : nullptr;
  // One loss object shared by all limb residuals (the problem deletes it
  // once: Problem::Options::loss_function_ownership).

  std::vector<ceres::ResidualBlockId> limb_blocks;
  std::vector<int> limb_frame;
  std::vector<const LimbPointResidual*> limb_functors;
  for (int k = 0; k < n; ++k) {
    const BatchFrame& f = frames[k];
    for (size_t i = 0; i < f.points_uv_px.size(); ++i) {
      LimbPointObservation obs;
      obs.uv_px = f.points_uv_px[i];
      obs.sigma_px = f.sigma_px[i] * f.sigma_inflation;
      obs.skew_px = calibration.camera.skew_px;
      obs.body_from_eclip = body_from_eclip[k];
      obs.moon_eclip_km = moon_eclip_km[k];
      obs.moon_radius_km = radius_km;
      obs.known_offset_px = f.limb_offset_px;
      if (single_shooting) {
        auto* cost =
            new ShotLimbCost(obs, cache.get(), k, trajectory->num_segments());
        limb_functors.push_back(&cost->functor());
        limb_blocks.push_back(
            problem.AddResidualBlock(cost,
                                     loss,
                                     intrinsics.data(),
                                     q_xyzw,
                                     x0_scaled.data(),
                                     a_scaled.data(),
                                     dtheta_white[k].data(),
                                     dtheta_markov[k].data(),
                                     &radius_bias[bias_segment[k]]));
      } else {
        auto* functor = new LimbPointResidual(obs);
        auto* cost = new ceres::AutoDiffCostFunction<LimbPointResidual,
                                                     1,
                                                     kIntrinsicsSize,
                                                     4,
                                                     kBatchStateSize,
                                                     3,
                                                     3,
                                                     1>(functor);
        limb_functors.push_back(functor);
        limb_blocks.push_back(
            problem.AddResidualBlock(cost,
                                     loss,
                                     intrinsics.data(),
                                     q_xyzw,
                                     states[k].data(),
                                     dtheta_white[k].data(),
                                     dtheta_markov[k].data(),
                                     &radius_bias[bias_segment[k]]));
      }
      limb_frame.push_back(k);
    }
  }
  result.n_points = static_cast<int>(limb_blocks.size());

  // Dynamics.
  const double acc_sigma_scaled = options.dynamics_model.acc_sigma_kms2 *
                                  kStateTimeScaleS * kStateTimeScaleS;
  if (single_shooting) {
    // The segments' accelerations as samples of the filter's Gauss-Markov
    // a_r: stationary prior on the first, first-order steps between
    // consecutive segments.
    const std::vector<double>& starts = trajectory->segment_start_tdb_s();
    for (int j = 0; j < trajectory->num_segments(); ++j) {
      const double dt_s = j == 0 ? 1.0 : starts[j] - starts[j - 1];
      auto* cost =
          new ceres::DynamicAutoDiffCostFunction<SegmentStep>(new SegmentStep{
              GaussMarkovStepPrior(
                  dt_s, options.dynamics_model.acc_tau_s, acc_sigma_scaled),
              j,
              acc_sigma_scaled});
      cost->AddParameterBlock(static_cast<int>(a_scaled.size()));
      cost->SetNumResiduals(3);
      problem.AddResidualBlock(cost, nullptr, a_scaled.data());
    }
  } else if (options.dynamics) {
    for (int k = 0; k + 1 < n; ++k) {
      problem.AddResidualBlock(
          new DynamicsResidual(options.dynamics_model, t[k], t[k + 1]),
          nullptr,
          states[k].data(),
          states[k + 1].data());
    }
    // a_r starts from its steady-state distribution.
    Eigen::Matrix<double, kBatchStateSize, 1> sigma =
        Eigen::Matrix<double, kBatchStateSize, 1>::Zero();
    sigma.tail<3>().setConstant(acc_sigma_scaled);
    problem.AddResidualBlock(
        BlockPrior<kBatchStateSize>::Create(BatchState::Zero(), sigma),
        nullptr,
        states[0].data());
  } else {
    for (int k = 0; k < n; ++k) {
      if (!problem.HasParameterBlock(states[k].data())) continue;
      problem.SetManifold(
          states[k].data(),
          new ceres::SubsetManifold(kBatchStateSize, {3, 4, 5, 6, 7, 8}));
    }
  }

  // Attitude knowledge nuisance.
  const AttitudeKnowledgeModel& att = calibration.uncertainty.attitude;
  const double white_rad = att.white_arcsec / kArcsecPerRad;
  const double markov_rad = att.markov_arcsec / kArcsecPerRad;
  for (int k = 0; k < n; ++k) {
    if (!problem.HasParameterBlock(dtheta_white[k].data())) {
      problem.AddParameterBlock(dtheta_white[k].data(), 3);
      problem.AddParameterBlock(dtheta_markov[k].data(), 3);
    }
    if (options.attitude_nuisance && white_rad > 0.0) {
      problem.AddResidualBlock(
          BlockPrior<3>::Create(Eigen::Vector3d::Zero(),
                                Eigen::Vector3d::Constant(white_rad)),
          nullptr,
          dtheta_white[k].data());
    } else {
      problem.SetParameterBlockConstant(dtheta_white[k].data());
    }
    if (options.attitude_nuisance && markov_rad > 0.0 &&
        att.markov_tau_s > 0.0) {
      if (k == 0) {
        problem.AddResidualBlock(
            BlockPrior<3>::Create(Eigen::Vector3d::Zero(),
                                  Eigen::Vector3d::Constant(markov_rad)),
            nullptr,
            dtheta_markov[k].data());
      } else {
        problem.AddResidualBlock(
            GaussMarkovStepPrior::Create(
                t[k] - t[k - 1], att.markov_tau_s, markov_rad),
            nullptr,
            dtheta_markov[k - 1].data(),
            dtheta_markov[k].data());
      }
    } else {
      problem.SetParameterBlockConstant(dtheta_markov[k].data());
    }
  }

  // Star frames: measured centroids against the catalogue directions
  // (star_residual.h), each frame with its own attitude nuisance.
  std::vector<std::array<double, 3>> star_dtheta(
      options.stars ? star_frames.size() : 0, {0.0, 0.0, 0.0});
  std::vector<const StarDirectionResidual*> star_functors;
  std::vector<int> star_frame_of;
  if (options.stars) {
    const double total_rad = att.TotalArcsec() / kArcsecPerRad;
    auto* star_loss = options.huber_sigma > 0.0
                          ? new ceres::HuberLoss(options.huber_sigma)
                          : nullptr;
    bool loss_used = false;
    for (size_t j = 0; j < star_frames.size(); ++j) {
      const BatchStarFrame& f = star_frames[j];
      LIMBNAV_REQUIRE(f.uv_px.size() == f.dir_j2000.size(),
                      "batch: star frame "
                          << f.frame << " has " << f.uv_px.size()
                          << " centroids and " << f.dir_j2000.size()
                          << " directions");
      if (f.uv_px.empty()) continue;
      const Eigen::Matrix3d body_from_j2000 =
          f.body_from_j2000.normalized().toRotationMatrix();
      for (size_t i = 0; i < f.uv_px.size(); ++i) {
        LIMBNAV_REQUIRE(f.uv_px[i].allFinite() && f.dir_j2000[i].allFinite() &&
                            std::abs(f.dir_j2000[i].norm() - 1.0) < 1e-9,
                        "batch: star frame " << f.frame << " star " << i
                                             << ": non-finite centroid or "
                                                "non-unit direction");
        StarObservation obs;
        obs.uv_px = f.uv_px[i];
        obs.dir_j2000 = f.dir_j2000[i];
        obs.body_from_j2000 = body_from_j2000;
        obs.sigma_px = options.star_sigma_px;
        obs.skew_px = calibration.camera.skew_px;
        auto* functor = new StarDirectionResidual(obs);
        star_functors.push_back(functor);
        star_frame_of.push_back(static_cast<int>(j));
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<StarDirectionResidual,
                                            2,
                                            kIntrinsicsSize,
                                            4,
                                            3>(functor),
            star_loss,
            intrinsics.data(),
            q_xyzw,
            star_dtheta[j].data());
        loss_used = loss_used || star_loss != nullptr;
      }
      ++result.star_frames_used;
      if (options.attitude_nuisance && total_rad > 0.0) {
        problem.AddResidualBlock(
            BlockPrior<3>::Create(Eigen::Vector3d::Zero(),
                                  Eigen::Vector3d::Constant(total_rad)),
            nullptr,
            star_dtheta[j].data());
      } else {
        problem.SetParameterBlockConstant(star_dtheta[j].data());
      }
    }
    if (!loss_used) delete star_loss;
    result.stars_used = static_cast<int>(star_functors.size());
  }

  // Calibration: fixed, prior, free.
  std::vector<int> fixed_intrinsics, free_intrinsics;
  Eigen::Matrix<double, kIntrinsicsSize, 1> prior_mean, prior_sigma;
  for (int i = 0; i < kIntrinsicsSize; ++i) {
    prior_mean[i] = intrinsics0[i];
    const BatchParameterMode mode = IntrinsicMode(options, i);
    prior_sigma[i] = mode == BatchParameterMode::kPrior
                         ? IntrinsicPriorSigma(calibration, i)
                         : 0.0;
    (Estimated(mode) ? free_intrinsics : fixed_intrinsics).push_back(i);
  }
  if (free_intrinsics.empty()) {
    problem.SetParameterBlockConstant(intrinsics.data());
  } else {
    if (!fixed_intrinsics.empty()) {
      problem.SetManifold(
          intrinsics.data(),
          new ceres::SubsetManifold(kIntrinsicsSize, fixed_intrinsics));
    }
    if (prior_sigma.maxCoeff() > 0.0) {
      problem.AddResidualBlock(
          BlockPrior<kIntrinsicsSize>::Create(prior_mean, prior_sigma),
          nullptr,
          intrinsics.data());
    }
  }
  problem.SetManifold(q_xyzw, new ceres::EigenQuaternionManifold);
  if (!Estimated(options.misalignment)) {
    problem.SetParameterBlockConstant(q_xyzw);
  } else if (options.misalignment == BatchParameterMode::kPrior) {
    problem.AddResidualBlock(
        MountingPrior::Create(
            q0, calibration.uncertainty.misalignment_arcsec / kArcsecPerRad),
        nullptr,
        q_xyzw);
  }
  // Segments without points (a gap in the arc) are held by the random walk
  // alone; a block no residual uses is not in the problem.
  std::vector<int> bias_points(num_bias_segments, 0);
  for (int k : limb_frame) ++bias_points[bias_segment[k]];
  for (int j = 0; j < num_bias_segments; ++j) {
    if (!problem.HasParameterBlock(&radius_bias[j])) {
      problem.AddParameterBlock(&radius_bias[j], 1);
    }
  }
  if (!Estimated(options.radius_bias)) {
    problem.SetParameterBlockConstant(&radius_bias[0]);
  } else if (options.radius_bias == BatchParameterMode::kPrior) {
    problem.AddResidualBlock(
        BlockPrior<1>::Create(
            Eigen::Matrix<double, 1, 1>(radius_bias0),
            Eigen::Matrix<double, 1, 1>(calibration.limb.radius_bias_sigma_px)),
        nullptr,
        &radius_bias[0]);
  }
  // Random walk between consecutive segments: b_j - b_{j-1} ~ N(0, q^2),
  // q = drift sqrt(L / 1 day).
  const double q_px = options.radius_bias_drift_px *
                      std::sqrt(options.radius_bias_segment_s / 86400.0);
  for (int j = 1; j < num_bias_segments; ++j) {
    problem.AddResidualBlock(
        BiasStep::Create(q_px), nullptr, &radius_bias[j - 1], &radius_bias[j]);
  }
  // The reported radius bias: the mean over the points of their segment's
  // value (weights w_j = points of segment j / all points).
  Eigen::VectorXd bias_weight = Eigen::VectorXd::Zero(num_bias_segments);
  for (int j = 0; j < num_bias_segments; ++j) {
    bias_weight[j] = limb_frame.empty()
                         ? 1.0 / num_bias_segments
                         : static_cast<double>(bias_points[j]) /
                               static_cast<double>(limb_frame.size());
  }
  auto mean_radius_bias = [&]() {
    double b = 0.0;
    for (int j = 0; j < num_bias_segments; ++j) {
      b += bias_weight[j] * radius_bias[j];
    }
    return b;
  };

  // Solve.
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.gradient_tolerance = options.gradient_tolerance;
  solver.parameter_tolerance = options.parameter_tolerance;
  solver.num_threads = options.threads;
  // Levenberg-Marquardt from an almost Gauss-Newton first step: the
  // horizon-fitted start is close (the realistic full arc's first step
  // has a gain ratio of 1.7), and Ceres' default radius of 1e4 damps the
  // weak cx / misalignment combination so that the cost then falls by a
  // factor of about 4 per iteration (10 iterations instead of 4 to the same
  // solution; docs/performance.md "Batch estimator (issue 12)"). A step
  // that fails shrinks the radius as usual.
  solver.initial_trust_region_radius = 1e8;
  solver.minimizer_progress_to_stdout = false;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (options.reject_sigma > 0.0 && summary.IsSolutionUsable()) {
    // Second stage: Tukey's biweight from the Huber solution.
    const double huber_cost = summary.initial_cost;
    const int huber_iterations =
        static_cast<int>(summary.iterations.size()) - 1;
    loss->Reset(new ceres::TukeyLoss(options.reject_sigma),
                ceres::TAKE_OWNERSHIP);
    ceres::Solve(solver, &problem, &summary);
    summary.initial_cost = huber_cost;
    result.iterations += huber_iterations;
  }
  result.full_report = summary.FullReport();
  result.message = summary.message;
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.usable = summary.IsSolutionUsable();
  result.iterations += static_cast<int>(summary.iterations.size()) - 1;
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;

  // Single shooting: the states at the solution into `states` (scaled
  // per-frame form, with the frame's segment acceleration).
  if (single_shooting) {
    cache->Update(true);
    for (int k = 0; k < n; ++k) {
      BatchState x = BatchState::Zero();
      x.head<6>() = cache->state(k);
      if (n > 1) {
        // The segment of the interval that starts at k (the last frame:
        // the interval that ends there).
        const int j = trajectory->SegmentOfInterval(std::min(k, n - 2));
        for (int i = 0; i < 3; ++i) {
          x[6 + i] =
              a_scaled[3 * j + i] / (kStateTimeScaleS * kStateTimeScaleS);
        }
      }
      states[k] = ScaledFromState(x);
    }
  }

  // Residuals at the solution.
  std::vector<double> frame_sum_sq(n, 0.0);
  std::vector<int> frame_count(n, 0);
  double sum_sq_norm = 0.0, sum_sq_px = 0.0, sum_sq_points = 0.0;
  int counted = 0;
  for (size_t i = 0; i < limb_blocks.size(); ++i) {
    const int k = limb_frame[i];
    double distance_px = 0.0;
    if (!limb_functors[i]->DistancePx(intrinsics.data(),
                                      q_xyzw,
                                      states[k].data(),
                                      dtheta_white[k].data(),
                                      dtheta_markov[k].data(),
                                      &distance_px)) {
      continue;
    }
    const double e_px = distance_px - radius_bias[bias_segment[k]] -
                        limb_functors[i]->observation().known_offset_px;
    const double e = e_px / limb_functors[i]->observation().sigma_px;
    sum_sq_norm += e * e;
    sum_sq_px += e_px * e_px;
    const double e_points = e * frames[k].sigma_inflation;
    sum_sq_points += e_points * e_points;
    ++counted;
    frame_sum_sq[k] += e_px * e_px;
    ++frame_count[k];
    if (options.huber_sigma > 0.0 && std::abs(e) > options.huber_sigma) {
      ++result.n_downweighted;
    }
    if (options.reject_sigma > 0.0 && std::abs(e) > options.reject_sigma) {
      ++result.n_rejected;
    }
  }
  if (counted > 0) {
    result.weighted_rms = std::sqrt(sum_sq_norm / counted);
    result.weighted_rms_points = std::sqrt(sum_sq_points / counted);
    result.residual_rms_px = std::sqrt(sum_sq_px / counted);
  }
  {
    double star_sq_px = 0.0;
    int star_axes = 0;
    for (size_t i = 0; i < star_functors.size(); ++i) {
      double uv[2];
      if (!star_functors[i]->Predict(intrinsics.data(),
                                     q_xyzw,
                                     star_dtheta[star_frame_of[i]].data(),
                                     uv)) {
        continue;
      }
      const Eigen::Vector2d e =
          Eigen::Vector2d(uv[0], uv[1]) - star_functors[i]->observation().uv_px;
      star_sq_px += e.squaredNorm();
      star_axes += 2;
    }
    if (star_axes > 0) {
      result.star_residual_rms_px = std::sqrt(star_sq_px / star_axes);
      result.star_weighted_rms =
          result.star_residual_rms_px / options.star_sigma_px;
    }
  }

  // Estimates.
  result.camera = FromIntrinsics(intrinsics, calibration.camera);
  result.cam_from_body =
      Eigen::Quaterniond(q_xyzw[3], q_xyzw[0], q_xyzw[1], q_xyzw[2])
          .normalized();
  result.radius_bias_px = mean_radius_bias();
  if (options.radius_bias_segment_s > 0.0) {
    for (int j = 0; j < num_bias_segments; ++j) {
      BatchResult::RadiusBiasSegment seg;
      seg.t0_s = j * options.radius_bias_segment_s;
      seg.estimate_px = radius_bias[j];
      seg.n_points = bias_points[j];
      result.radius_bias_segments.push_back(seg);
    }
  }
  result.misalignment_change_arcsec =
      RotationVector(result.cam_from_body * q0.conjugate()) * kArcsecPerRad;
  for (int i = 0; i < kIntrinsicsSize; ++i) {
    BatchParameterEstimate p;
    p.name = IntrinsicName(i);
    p.initial = intrinsics0[i];
    p.estimate = intrinsics[i];
    p.mode = IntrinsicMode(options, i);
    result.calibration.push_back(p);
  }
  {
    BatchParameterEstimate p;
    p.name = "radius_bias_px";
    p.initial = radius_bias0;
    p.estimate = result.radius_bias_px;
    p.mode = options.radius_bias;
    result.calibration.push_back(p);
  }
  const Eigen::Matrix3d cam_from_body_est =
      result.cam_from_body.toRotationMatrix();
  for (int k = 0; k < n; ++k) {
    BatchStateEstimate s;
    s.frame = frames[k].frame;
    s.tdb_s = t[k];
    s.x = StateFromScaled(states[k]);
    s.dtheta_rad = Eigen::Vector3d(dtheta_white[k][0] + dtheta_markov[k][0],
                                   dtheta_white[k][1] + dtheta_markov[k][1],
                                   dtheta_white[k][2] + dtheta_markov[k][2]);
    const double angle = s.dtheta_rad.norm();
    const Eigen::Matrix3d correction =
        angle > 0.0
            ? Eigen::AngleAxisd(angle, s.dtheta_rad / angle).toRotationMatrix()
            : Eigen::Matrix3d::Identity();
    s.cam_from_eclip = cam_from_body_est * correction * body_from_eclip[k];
    s.n_points = frame_count[k];
    if (frame_count[k] > 0) {
      s.rms_px = std::sqrt(frame_sum_sq[k] / frame_count[k]);
    }
    result.trajectory.push_back(s);
  }

  // Covariance.
  if (options.covariance && result.usable) {
    ceres::Covariance::Options cov_options;
    cov_options.num_threads = options.threads;
    cov_options.algorithm_type = ceres::SPARSE_QR;
    ceres::Covariance covariance(cov_options);
    std::vector<const double*> calib_blocks;
    std::vector<int> calib_tangent;
    if (!free_intrinsics.empty()) {
      calib_blocks.push_back(intrinsics.data());
      calib_tangent.push_back(static_cast<int>(free_intrinsics.size()));
    }
    if (Estimated(options.misalignment)) {
      calib_blocks.push_back(q_xyzw);
      calib_tangent.push_back(3);
    }
    if (Estimated(options.radius_bias)) {
      for (double& b : radius_bias) {
        calib_blocks.push_back(&b);
        calib_tangent.push_back(1);
      }
    }
    // Single shooting: the calibration and [x0, a], with every other free
    // block (the per-frame attitude nuisance) marginalised by the Schur
    // complement (MarginalCovariance); otherwise the per-frame states are
    // wanted too and ceres::Covariance computes them.
    internal::MarginalCovariance marginal;
    if (single_shooting) {
      std::vector<const double*> globals = calib_blocks;
      globals.push_back(x0_scaled.data());
      globals.push_back(a_scaled.data());
      result.covariance_ok =
          marginal.Compute(globals, options.threads, &problem);
    } else {
      std::vector<std::pair<const double*, const double*>> pairs;
      for (size_t a = 0; a < calib_blocks.size(); ++a) {
        for (size_t b = a; b < calib_blocks.size(); ++b) {
          pairs.emplace_back(calib_blocks[a], calib_blocks[b]);
        }
      }
      for (int k = 0; k < n; ++k) {
        pairs.emplace_back(states[k].data(), states[k].data());
      }
      result.covariance_ok = covariance.Compute(pairs, &problem);
    }
    auto covariance_block = [&](const double* a, const double* b, double* out) {
      if (single_shooting) {
        marginal.GetCovarianceBlockInTangentSpace(a, b, out);
      } else {
        covariance.GetCovarianceBlockInTangentSpace(a, b, out);
      }
    };
    if (!result.covariance_ok) {
      std::string names;
      for (int i : free_intrinsics) {
        if (!names.empty()) names += ", ";
        names += IntrinsicName(i);
      }
      if (Estimated(options.misalignment)) {
        names += names.empty() ? "" : ", ";
        names += "misalignment";
      }
      if (Estimated(options.radius_bias)) {
        names += names.empty() ? "" : ", ";
        names += "radius_bias_px";
      }
      result.covariance_message =
          "the problem's Jacobian is rank deficient: the estimated set {" +
          names + "} (with the trajectory" +
          (options.dynamics ? std::string("")
                            : std::string(" free per frame, no dynamics")) +
          ") is not observable from these data";
    } else {
      // Joint covariance of the estimated calibration, tangent space.
      int dim = 0;
      std::vector<int> offset;
      for (int size : calib_tangent) {
        offset.push_back(dim);
        dim += size;
      }
      Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(dim, dim);
      for (size_t a = 0; a < calib_blocks.size(); ++a) {
        for (size_t b = a; b < calib_blocks.size(); ++b) {
          Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>
              block(calib_tangent[a], calib_tangent[b]);
          covariance_block(calib_blocks[a], calib_blocks[b], block.data());
          cov.block(offset[a], offset[b], calib_tangent[a], calib_tangent[b]) =
              block;
          cov.block(offset[b], offset[a], calib_tangent[b], calib_tangent[a]) =
              block.transpose();
        }
      }
      // A drifting radius bias: the segments' sigmas, then their weighted
      // mean in place of the segments (cov <- T cov T^T), so that the rest
      // sees one radius_bias_px as with a constant bias.
      if (Estimated(options.radius_bias) && num_bias_segments > 1) {
        const int nb = num_bias_segments;
        const int keep = dim - nb;
        for (int j = 0; j < nb; ++j) {
          result.radius_bias_segments[j].sigma_px =
              std::sqrt(std::max(0.0, cov(keep + j, keep + j)));
        }
        Eigen::MatrixXd T = Eigen::MatrixXd::Zero(keep + 1, dim);
        T.topLeftCorner(keep, keep).setIdentity();
        T.block(keep, keep, 1, nb) = bias_weight.transpose();
        cov = (T * cov * T.transpose()).eval();
        dim = keep + 1;
      }
      // EigenQuaternionManifold: Plus(q, d) = [sin|d| d/|d|, cos|d|] q, a
      // rotation by 2|d| in the camera frame: rotation vector = 2 d.
      std::vector<std::string> names;
      for (int i : free_intrinsics) names.push_back(IntrinsicName(i));
      if (Estimated(options.misalignment)) {
        const int o = offset[free_intrinsics.empty() ? 0 : 1];
        Eigen::VectorXd scale = Eigen::VectorXd::Ones(dim);
        scale.segment<3>(o).setConstant(2.0);
        cov = scale.asDiagonal() * cov * scale.asDiagonal();
        for (const char* axis :
             {"misalignment_x", "misalignment_y", "misalignment_z"}) {
          names.push_back(axis);
        }
        for (int j = 0; j < 3; ++j) {
          result.misalignment_sigma_arcsec[j] =
              std::sqrt(std::max(0.0, cov(o + j, o + j))) * kArcsecPerRad;
        }
      }
      if (Estimated(options.radius_bias)) names.push_back("radius_bias_px");
      const Eigen::VectorXd sigma = cov.diagonal().cwiseMax(0.0).cwiseSqrt();
      result.correlation_names = names;
      result.correlation = Eigen::MatrixXd::Zero(dim, dim);
      for (int a = 0; a < dim; ++a) {
        for (int b = 0; b < dim; ++b) {
          result.correlation(a, b) = sigma[a] > 0.0 && sigma[b] > 0.0
                                         ? cov(a, b) / (sigma[a] * sigma[b])
                                         : 0.0;
        }
      }
      for (size_t j = 0; j < free_intrinsics.size(); ++j) {
        result.calibration[free_intrinsics[j]].sigma = sigma[j];
      }
      if (Estimated(options.radius_bias)) {
        result.calibration.back().sigma = sigma[dim - 1];
      }
      for (int a = 0; a < dim; ++a) {
        for (int b = a + 1; b < dim; ++b) {
          if (std::abs(result.correlation(a, b)) >=
              options.correlation_warning) {
            std::ostringstream os;
            os.precision(4);
            os << names[a] << " and " << names[b] << " correlated at "
               << std::fixed << result.correlation(a, b)
               << ": only a combination of them is determined";
            result.correlation_warnings.push_back(os.str());
          }
        }
      }
      // Parameters the data do not inform beyond their prior.
      for (size_t j = 0; j < free_intrinsics.size(); ++j) {
        const int i = free_intrinsics[j];
        if (prior_sigma[i] > 0.0 && sigma[j] > 0.9 * prior_sigma[i]) {
          std::ostringstream os;
          os << IntrinsicName(i) << ": sigma " << sigma[j] << " is the prior's "
             << prior_sigma[i] << ": not determined by these data";
          result.correlation_warnings.push_back(os.str());
        }
      }
      if (single_shooting) {
        // P_k = S_k P S_k^T with S_k the sensitivities to the scaled
        // parameters and P their joint covariance.
        using RowMatrix = Eigen::
            Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
        const int na = static_cast<int>(a_scaled.size());
        RowMatrix P_xx(6, 6), P_xa(6, na), P_aa(na, na);
        covariance_block(x0_scaled.data(), x0_scaled.data(), P_xx.data());
        covariance_block(x0_scaled.data(), a_scaled.data(), P_xa.data());
        covariance_block(a_scaled.data(), a_scaled.data(), P_aa.data());
        Eigen::MatrixXd P(6 + na, 6 + na);
        P << P_xx, P_xa, P_xa.transpose(), P_aa;
        for (int k = 0; k < n; ++k) {
          const Eigen::MatrixXd& S = cache->sensitivity(k);
          result.trajectory[k].cov_rv = S * P * S.transpose();
        }
      } else {
        for (int k = 0; k < n; ++k) {
          Eigen::
              Matrix<double, kBatchStateSize, kBatchStateSize, Eigen::RowMajor>
                  block;
          covariance.GetCovarianceBlock(
              states[k].data(), states[k].data(), block.data());
          const BatchState unscale = StateFromScaledDiagonal();
          const BatchStateMatrix cov_x = unscale.asDiagonal() *
                                         BatchStateMatrix(block) *
                                         unscale.asDiagonal();
          result.trajectory[k].cov_rv = cov_x.topLeftCorner<6, 6>();
        }
      }
    }
  }

  // The calibrated file.
  SensorCalibration calibrated = calibration;
  calibrated.source = "batch";
  calibrated.comment = "limbnav batch: in-flight calibration from " +
                       std::to_string(result.n_points) + " limb points in " +
                       std::to_string(frames_with_points) + " frames";
  calibrated.camera = result.camera;
  calibrated.cam_from_body = result.cam_from_body;
  calibrated.limb.radius_bias_px = result.radius_bias_px;
  if (result.covariance_ok) {
    auto sigma_of = [&](int i) { return result.calibration[i].sigma; };
    if (Estimated(options.focal)) {
      calibrated.uncertainty.focal_length_px =
          std::max(sigma_of(kIntrinsicFx), sigma_of(kIntrinsicFy));
    }
    if (Estimated(options.center)) {
      calibrated.uncertainty.principal_point_px =
          std::max(sigma_of(kIntrinsicCx), sigma_of(kIntrinsicCy));
    }
    if (Estimated(options.distortion)) {
      double fraction = 0.0;
      for (int i = kIntrinsicK1; i <= kIntrinsicK3; ++i) {
        if (intrinsics[i] != 0.0) {
          fraction = std::max(fraction, sigma_of(i) / std::abs(intrinsics[i]));
        }
      }
      if (fraction > 0.0) calibrated.uncertainty.distortion_fraction = fraction;
    }
    if (Estimated(options.misalignment)) {
      calibrated.uncertainty.misalignment_arcsec =
          result.misalignment_sigma_arcsec.maxCoeff();
    }
    if (Estimated(options.radius_bias)) {
      calibrated.limb.radius_bias_sigma_px = result.calibration.back().sigma;
    }
  }
  result.calibrated = calibrated;
  result.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  return result;
}

}  // namespace limbnav
