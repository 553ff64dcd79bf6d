#include "limbnav/filter/ekf.h"

#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "limbnav/astro/ephemeris.h"
#include "limbnav/filter/chi_square.h"
#include "limbnav/filter/kalman_update.h"
#include "limbnav/util/error.h"

namespace limbnav {
namespace {

constexpr double kArcsecToRad = M_PI / (180.0 * 3600.0);

bool AllFinite(const NavVector& x, const NavMatrix& P) {
  return x.allFinite() && P.allFinite();
}

Eigen::Matrix3d Symmetrized(const Eigen::Matrix3d& m) {
  return 0.5 * (m + m.transpose());
}

}  // namespace

DynamicsOptions NavPointMassGravity() {
  DynamicsOptions o;
  o.include_earth = true;
  o.include_moon = true;
  o.include_sun = true;
  o.include_srp = false;
  return o;
}

namespace {
// The IAU mean radius of the Moon (Archinal et al. 2011) [km], for the
// km-per-pixel scale of the consider parameters.
constexpr double kConsiderMoonRadiusKm = 1737.4;
// The iterated update of the augmented state stops when no state moves by
// more than this fraction of its prior sigma.
constexpr double kUpdateTolerance = 1e-6;
}  // namespace

FilterOptions FilterOptionsForConfig(const std::string& config,
                                     const std::string& pipeline) {
  FilterOptions options;
  if (config == "default") {
    const bool overexposed = pipeline == "overexposed";
    options.bias_sigma_km = Eigen::Vector3d(30.0, 30.0, 30.0);
    options.bias_tau_s = 0.6 * 3600.0;
    options.consider_radius_bias_px = overexposed ? 0.15 : 0.05;
  }
  return options;
}

void FilterOptions::Check() const {
  gravity.Check();
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto nonnegative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  LIMBNAV_REQUIRE(positive(max_step_s),
                  "filter: max_step_s = " << max_step_s << " must be > 0");
  LIMBNAV_REQUIRE(positive(acc_tau_s),
                  "filter: acc_tau_s = " << acc_tau_s << " must be > 0");
  LIMBNAV_REQUIRE(
      nonnegative(acc_sigma_kms2),
      "filter: acc_sigma_kms2 = " << acc_sigma_kms2 << " must be >= 0");
  LIMBNAV_REQUIRE(positive(bias_tau_s),
                  "filter: bias_tau_s = " << bias_tau_s << " must be > 0");
  for (int i = 0; i < 3; ++i) {
    LIMBNAV_REQUIRE(nonnegative(bias_sigma_km[i]),
                    "filter: bias_sigma_km[" << i << "] = " << bias_sigma_km[i]
                                             << " must be >= 0");
  }
  LIMBNAV_REQUIRE(nonnegative(consider_sun_offset_px),
                  "filter: consider_sun_offset_px = " << consider_sun_offset_px
                                                      << " must be >= 0");
  LIMBNAV_REQUIRE(nonnegative(consider_radius_bias_px),
                  "filter: consider_radius_bias_px = "
                      << consider_radius_bias_px << " must be >= 0");
  LIMBNAV_REQUIRE(!estimate_radius_bias || positive(consider_radius_bias_px),
                  "filter: estimate_radius_bias needs its prior sigma "
                  "consider_radius_bias_px > 0, got "
                      << consider_radius_bias_px);
  LIMBNAV_REQUIRE(max_update_iterations >= 1,
                  "filter: max_update_iterations = " << max_update_iterations
                                                     << " must be >= 1");
  LIMBNAV_REQUIRE(nonnegative(radius_bias_tau_s),
                  "filter: radius_bias_tau_s = " << radius_bias_tau_s
                                                 << " must be >= 0");
  LIMBNAV_REQUIRE(
      positive(edge_sigma_px),
      "filter: edge_sigma_px = " << edge_sigma_px << " must be > 0");
  LIMBNAV_REQUIRE(nonnegative(attitude_sigma_arcsec),
                  "filter: attitude_sigma_arcsec = " << attitude_sigma_arcsec
                                                     << " must be >= 0");
  LIMBNAV_REQUIRE(gate_probability > 0.0 && gate_probability < 1.0,
                  "filter: gate_probability = " << gate_probability
                                                << " must be in (0, 1)");
  LIMBNAV_REQUIRE(positive(initial_position_sigma_fraction),
                  "filter: initial_position_sigma_fraction = "
                      << initial_position_sigma_fraction << " must be > 0");
  LIMBNAV_REQUIRE(positive(initial_velocity_sigma_fraction),
                  "filter: initial_velocity_sigma_fraction = "
                      << initial_velocity_sigma_fraction << " must be > 0");
  LIMBNAV_REQUIRE(positive(truth_free_velocity_sigma_kms),
                  "filter: truth_free_velocity_sigma_kms = "
                      << truth_free_velocity_sigma_kms << " must be > 0");
  LIMBNAV_REQUIRE(positive(divergence_position_sigma_km),
                  "filter: divergence_position_sigma_km = "
                      << divergence_position_sigma_km << " must be > 0");
  LIMBNAV_REQUIRE(divergence_consecutive_gated >= 1,
                  "filter: divergence_consecutive_gated = "
                      << divergence_consecutive_gated << " must be >= 1");
}

NavDynamicsParams FilterOptions::DynamicsParams() const {
  NavDynamicsParams p;
  p.gravity = gravity;
  p.acc_tau_s = acc_tau_s;
  p.bias_tau_s = bias_tau_s;
  p.max_step_s = max_step_s;
  return p;
}

double FilterOptions::GateThreshold() const {
  if (!gate_enabled) return std::numeric_limits<double>::infinity();
  return ChiSquareQuantile(gate_probability, 3.0);
}

const char* NavEpochStatusName(NavEpochStatus status) {
  switch (status) {
    case NavEpochStatus::kNotInitialized:
      return "not_initialized";
    case NavEpochStatus::kPropagated:
      return "propagated";
    case NavEpochStatus::kUpdated:
      return "updated";
    case NavEpochStatus::kGated:
      return "gated";
    case NavEpochStatus::kInitialized:
      return "initialized";
    case NavEpochStatus::kDiverged:
      return "diverged";
  }
  return "unknown";
}

const char* FilterStatusName(FilterStatus status) {
  switch (status) {
    case FilterStatus::kOk:
      return "ok";
    case FilterStatus::kDiverged:
      return "diverged";
  }
  return "unknown";
}

std::shared_ptr<const BodyEnvironmentTable> BuildNavEnvironmentTable(
    const std::vector<NavEpoch>& epochs,
    const FilterOptions& options,
    int threads) {
  std::vector<double> tdb;
  tdb.reserve(epochs.size());
  for (const NavEpoch& e : epochs) tdb.push_back(e.tdb_s);
  CheckNavEpochs(epochs);
  return BodyEnvironmentTable::Build(NavStageEpochs(tdb, options.max_step_s),
                                     threads);
}

void CheckNavEpochs(const std::vector<NavEpoch>& epochs) {
  for (std::size_t k = 0; k < epochs.size(); ++k) {
    const NavEpoch& e = epochs[k];
    LIMBNAV_REQUIRE(std::isfinite(e.tdb_s) && std::isfinite(e.t_s),
                    "filter input: frame " << e.frame << ": non-finite epoch");
    LIMBNAV_REQUIRE(
        e.cam_from_eclip.allFinite(),
        "filter input: frame " << e.frame << ": non-finite attitude");
    if (k > 0) {
      const NavEpoch& p = epochs[k - 1];
      LIMBNAV_REQUIRE(e.frame > p.frame,
                      "filter input: frame " << e.frame << " follows frame "
                                             << p.frame
                                             << " (frames must be strictly "
                                                "increasing: duplicate or "
                                                "unsorted input)");
      LIMBNAV_REQUIRE(e.tdb_s > p.tdb_s,
                      "filter input: frame "
                          << e.frame << " has epoch t_s = " << e.t_s
                          << " not after frame " << p.frame
                          << " (t_s = " << p.t_s
                          << "): duplicate or unsorted epochs are refused");
    }
    if (e.has_measurement) {
      LIMBNAV_REQUIRE(
          e.moon_in_cam_km.allFinite() && e.moon_cov_km2.allFinite(),
          "filter input: frame " << e.frame << ": non-finite measurement");
    }
  }
}

NavMatrix InitialCovariance(const FilterOptions& options,
                            double range_km,
                            double speed_kms) {
  NavMatrix P = NavMatrix::Zero();
  const double sr = options.initial_position_sigma_fraction * range_km;
  const double sv = options.initial_velocity_sigma_fraction * speed_kms;
  for (int i = 0; i < 3; ++i) {
    P(kNavPos + i, kNavPos + i) = sr * sr;
    P(kNavVel + i, kNavVel + i) = sv * sv;
    P(kNavAcc + i, kNavAcc + i) =
        options.acc_sigma_kms2 * options.acc_sigma_kms2;
    P(kNavBias + i, kNavBias + i) =
        options.bias_sigma_km[i] * options.bias_sigma_km[i];
  }
  return P;
}

NavInitialState InitialStateFromFirstMeasurement(
    const std::vector<NavEpoch>& epochs,
    const FilterOptions& options,
    const std::optional<Eigen::Vector3d>& velocity_guess_eclip_kms) {
  options.Check();
  int first = -1;
  for (std::size_t k = 0; k < epochs.size(); ++k) {
    if (epochs[k].has_measurement) {
      first = static_cast<int>(k);
      break;
    }
  }
  LIMBNAV_REQUIRE(first >= 0,
                  "filter: no frame has a usable measurement (status ok); "
                  "cannot start without truth");
  const NavEpoch& e = epochs[first];
  const EphemerisState moon = ComputeSolarSystemSnapshot(e.tdb_s).Relative(
      EphemerisBody::kMoon,
      EphemerisBody::kEarthMoonBarycentre,
      EphemerisFrame::kEclipJ2000);
  NavInitialState init;
  init.epoch_index = first;
  init.from_measurement = true;
  init.x.setZero();
  const Eigen::Vector3d r0 =
      moon.r_km - e.cam_from_eclip.transpose() * e.moon_in_cam_km;
  init.x.segment<3>(kNavPos) = r0;
  if (velocity_guess_eclip_kms) {
    LIMBNAV_REQUIRE(velocity_guess_eclip_kms->allFinite(),
                    "filter: the initial velocity guess is not finite");
    init.x.segment<3>(kNavVel) = *velocity_guess_eclip_kms;
  } else {
    const Eigen::Vector3d w =
        moon.r_km.cross(moon.v_kms) / moon.r_km.squaredNorm();
    init.x.segment<3>(kNavVel) = w.cross(r0);
  }
  init.P = InitialCovariance(options, e.moon_in_cam_km.norm(), 1.0);
  const double sv = options.truth_free_velocity_sigma_kms;
  for (int i = 0; i < 3; ++i) init.P(kNavVel + i, kNavVel + i) = sv * sv;
  return init;
}

FilterRun RunNavFilter(const std::vector<NavEpoch>& epochs,
                       const NavInitialState& initial,
                       const FilterOptions& options,
                       std::shared_ptr<const BodyEnvironmentTable> table) {
  options.Check();
  CheckNavEpochs(epochs);
  const int n = static_cast<int>(epochs.size());
  LIMBNAV_REQUIRE(initial.epoch_index >= 0 && initial.epoch_index < n,
                  "filter: initial epoch index "
                      << initial.epoch_index << " outside [0, " << n << ")");
  LIMBNAV_REQUIRE(initial.x.allFinite() && initial.P.allFinite(),
                  "filter: the initial state or covariance is not finite");
  {
    const NavMatrix sym = 0.5 * (initial.P + initial.P.transpose());
    LIMBNAV_REQUIRE((initial.P - sym).cwiseAbs().maxCoeff() <=
                            1e-12 * initial.P.cwiseAbs().maxCoeff() &&
                        Eigen::LLT<NavMatrix>(sym).info() == Eigen::Success,
                    "filter: the initial covariance is not symmetric "
                    "positive definite");
  }

  const NavDynamics dynamics(options.DynamicsParams(), table);
  const double gate = options.GateThreshold();
  const double att_var =
      std::pow(options.attitude_sigma_arcsec * kArcsecToRad, 2);
  const double edge_var = options.edge_sigma_px * options.edge_sigma_px;
  const double max_trace = options.divergence_position_sigma_km *
                           options.divergence_position_sigma_km;

  FilterRun run;
  run.gate_threshold = gate;
  run.epochs.resize(n);
  NavVector x = initial.x;
  NavMatrix P = 0.5 * (initial.P + initial.P.transpose());
  // Consider radius bias: its variance and its cross-covariance with x.
  // Consider parameters [dr, ds] (px): the radius bias and the limb offset
  // towards the Sun; their variances and cross-covariance with x.
  const Eigen::Vector2d consider_var(
      options.consider_radius_bias_px * options.consider_radius_bias_px,
      options.consider_sun_offset_px * options.consider_sun_offset_px);
  const bool consider = consider_var.maxCoeff() > 0.0;
  // C starts at zero: the initial state is drawn (Monte Carlo) or built
  // from the first measurement, whose own radius bias is then neglected
  // against P0 (10 % of the range).
  Eigen::Matrix<double, kNavStateSize, 2> C =
      Eigen::Matrix<double, kNavStateSize, 2>::Zero();
  // Covariance of [dr, ds]. With estimate_radius_bias, dr (estimate dr_px)
  // is updated and this block evolves; otherwise it stays consider_var.
  const bool estimate_dr = options.estimate_radius_bias;
  Eigen::Matrix2d Pc = consider_var.asDiagonal();
  double dr_px = 0.0;
  if (consider) {
    for (const NavEpoch& e : epochs) {
      LIMBNAV_REQUIRE(
          !e.has_measurement ||
              (std::isfinite(e.limb_radius_px) && e.limb_radius_px > 0.0),
          "filter: frame " << e.frame
                           << " has a measurement but no limb radius "
                              "(radius_px), which the consider parameters "
                              "need; give radius_px or set their sigmas "
                              "to 0 (--consider_radius_bias_px 0 "
                              "--consider_sun_offset_px 0)");
    }
  }
  double t = epochs[initial.epoch_index].tdb_s;
  int consecutive_gated = 0;

  auto diverge = [&](int k, const std::string& why) {
    run.status = FilterStatus::kDiverged;
    run.diverged_epoch = k;
    std::ostringstream os;
    os << "filter diverged at frame " << epochs[k].frame
       << " (t_s = " << epochs[k].t_s << "): " << why;
    run.message = os.str();
    for (int j = k; j < n; ++j) {
      run.epochs[j] = NavEpochEstimate();
      run.epochs[j].status = NavEpochStatus::kDiverged;
    }
  };
  // Returns an empty string when (x, P) look healthy.
  auto health = [&]() -> std::string {
    if (!AllFinite(x, P)) return "state or covariance not finite";
    const double trace_rr = P.block<3, 3>(kNavPos, kNavPos).trace();
    if (trace_rr > max_trace) {
      std::ostringstream os;
      os << "sqrt(trace P_rr) = " << std::sqrt(trace_rr) << " km exceeds "
         << options.divergence_position_sigma_km << " km";
      return os.str();
    }
    if (Eigen::LLT<NavMatrix>(P).info() != Eigen::Success) {
      return "covariance no longer positive definite";
    }
    return "";
  };

  for (int k = initial.epoch_index; k < n; ++k) {
    const NavEpoch& e = epochs[k];
    NavEpochEstimate& out = run.epochs[k];
    // Propagation, step by step so that P = Phi P Phi^T + Q follows the
    // gravity-gradient coupling across gaps.
    if (e.tdb_s > t) {
      NavMatrix phi;
      ForEachRk4Step(
          t, e.tdb_s, options.max_step_s, [&](double ta, double tm, double tb) {
            dynamics.Step(ta, tm, tb, &x, &phi);
            const NavMatrix Q = NavProcessNoise(tb - ta,
                                                options.acc_tau_s,
                                                options.acc_sigma_kms2,
                                                options.bias_tau_s,
                                                options.bias_sigma_km);
            P = phi * P * phi.transpose() + Q;
            P = 0.5 * (P + P.transpose()).eval();
            if (consider) C = (phi * C).eval();
            if (estimate_dr && options.radius_bias_tau_s > 0.0) {
              // dr as first-order Gauss-Markov: decay e^(-dt/tau), steady
              // state variance consider_var(0).
              const double a = std::exp(-(tb - ta) / options.radius_bias_tau_s);
              dr_px *= a;
              C.col(0) *= a;
              Pc(0, 1) *= a;
              Pc(1, 0) *= a;
              Pc(0, 0) = a * a * Pc(0, 0) + (1.0 - a * a) * consider_var(0);
            }
          });
      t = e.tdb_s;
    }
    out.status = NavEpochStatus::kPropagated;
    if (k == initial.epoch_index && initial.from_measurement) {
      out.status = NavEpochStatus::kInitialized;
    } else if (e.has_measurement) {
      const DynamicsEnvironment env = dynamics.Environment(e.tdb_s);
      NavMeasurementJacobian H;
      const Eigen::Vector3d z_pred =
          PredictMoonInCam(x, env.moon_km, e.cam_from_eclip, &H);
      const Eigen::Vector3d& m = e.moon_in_cam_km;
      Eigen::Matrix3d R = edge_var * Symmetrized(e.moon_cov_km2);
      if (att_var > 0.0) {
        R += att_var * (m.squaredNorm() * Eigen::Matrix3d::Identity() -
                        m * m.transpose());
      }
      out.innovation_km = m - z_pred;
      KalmanUpdateInfo info;
      if (!consider) {
        info = KalmanUpdateJoseph<kNavStateSize, 3>(
            out.innovation_km, H, R, gate, &x, &P);
      } else {
        // The augmented state xa = [x, dr, ds] and its measurement
        //   h(xa) = m_geo(x) (1 - dr / r_px) + b + (R / r_px) ds u_sun,
        // m_geo = -C (r - r_moon): dr scales the range (Christian 2017,
        // range = R / sin of the apparent half-angle), ds moves the limb's
        // centre by ds px towards the Sun's direction on the sky, u_sun,
        // i.e. m by (rho / f) ds = (R / r_px) ds along it (r_px = f R / rho
        // to first order). Considered, dr and ds stay at 0 (their gain rows
        // are zero); estimated, dr is updated and only ds is considered.
        // h is bilinear in (r, dr), so its Jacobian depends on where it is
        // taken: taken at a prior far from the truth (the Monte Carlo start
        // is 10 % of the range per axis, ~10 deg across the line of
        // sight), the dr column points along the wrong line of sight and
        // the next, well-placed update makes dr and the range look
        // separable when they are not (docs/filter.md). The iterated update
        // relinearises at the posterior.
        constexpr int kAug = kNavStateSize + 2;
        using AugVector = Eigen::Matrix<double, kAug, 1>;
        using AugJacobian = Eigen::Matrix<double, 3, kAug>;
        Eigen::Matrix<double, kAug, kAug> Pa;
        Pa.topLeftCorner<kNavStateSize, kNavStateSize>() = P;
        Pa.topRightCorner<kNavStateSize, 2>() = C;
        Pa.bottomLeftCorner<2, kNavStateSize>() = C.transpose();
        Pa.bottomRightCorner<2, 2>() = Pc;
        const Eigen::Vector3d sun_dir =
            (e.cam_from_eclip * (env.sun_km - env.moon_km)).normalized();
        const double r_px = e.limb_radius_px;
        auto model = [&](const AugVector& xa, Eigen::Vector3d* h,
                         AugJacobian* Ha) {
          NavMeasurementJacobian Hx;
          const NavVector xs = xa.head<kNavStateSize>();
          const Eigen::Vector3d b = xs.segment<3>(kNavBias);
          const Eigen::Vector3d m_geo =
              PredictMoonInCam(xs, env.moon_km, e.cam_from_eclip, &Hx) - b;
          const Eigen::Vector3d los = m_geo.normalized();
          Eigen::Vector3d sun_sky = sun_dir - sun_dir.dot(los) * los;
          sun_sky = sun_sky.norm() > 1e-9 ? sun_sky.normalized()
                                          : Eigen::Vector3d::Zero();
          const double scale = 1.0 - xa(kNavStateSize) / r_px;
          const double ds_km = (kConsiderMoonRadiusKm / r_px) *
                               xa(kNavStateSize + 1);
          *h = scale * m_geo + b + ds_km * sun_sky;
          // The geometric columns scale by (1 - dr / r_px), b's (the
          // identity) do not. ds is always 0 here (considered), so the
          // dependence of u_sun on r drops out of the Jacobian.
          Ha->leftCols<kNavStateSize>() = scale * Hx;
          Ha->block<3, 3>(0, kNavBias) = Hx.block<3, 3>(0, kNavBias);
          Ha->col(kNavStateSize) = -m_geo / r_px;
          Ha->col(kNavStateSize + 1) = (kConsiderMoonRadiusKm / r_px) * sun_sky;
        };
        AugVector xa;
        xa << x, dr_px, 0.0;
        {
          Eigen::Vector3d h_prior;
          AugJacobian unused;
          model(xa, &h_prior, &unused);
          out.innovation_km = m - h_prior;
        }
        info = IteratedKalmanUpdateJoseph<kAug, 3>(
            m, model, R, gate, &xa, &Pa, estimate_dr ? 1 : 2,
            options.max_update_iterations, kUpdateTolerance);
        run.max_update_iterations =
            std::max(run.max_update_iterations, info.iterations);
        if (info.outcome == KalmanUpdateOutcome::kApplied &&
            options.max_update_iterations > 1 && !info.converged) {
          ++run.num_unconverged_updates;
          LOG(WARNING) << "filter: frame " << e.frame << ": the iterated "
                       << "update stopped after " << info.iterations
                       << " linearisations without meeting its tolerance";
        }
        x = xa.head<kNavStateSize>();
        P = Pa.topLeftCorner<kNavStateSize, kNavStateSize>();
        C = Pa.topRightCorner<kNavStateSize, 2>();
        if (estimate_dr) {
          dr_px = xa(kNavStateSize);
          Pc = Pa.bottomRightCorner<2, 2>();
        }
      }
      out.nis = info.nis;
      switch (info.outcome) {
        case KalmanUpdateOutcome::kApplied:
          out.status = NavEpochStatus::kUpdated;
          ++run.num_updates;
          consecutive_gated = 0;
          break;
        case KalmanUpdateOutcome::kGated:
          out.status = NavEpochStatus::kGated;
          ++run.num_gated;
          ++consecutive_gated;
          break;
        case KalmanUpdateOutcome::kSingular:
          diverge(k, "innovation covariance not positive definite");
          return run;
      }
      if (consecutive_gated >= options.divergence_consecutive_gated) {
        std::ostringstream os;
        os << consecutive_gated
           << " consecutive measurements gated (NIS persistently above " << gate
           << "; last NIS " << info.nis << ")";
        diverge(k, os.str());
        return run;
      }
    }
    const std::string problem = health();
    if (!problem.empty()) {
      diverge(k, problem);
      return run;
    }
    out.x = x;
    out.P = P;
    if (estimate_dr) {
      out.radius_bias_px = dr_px;
      out.radius_bias_sigma_px = std::sqrt(Pc(0, 0));
    }
  }
  return run;
}

}  // namespace limbnav
