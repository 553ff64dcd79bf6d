#include "limbnav/filter/ekf.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <functional>

#include "limbnav/astro/ephemeris.h"
#include "limbnav/astro/time.h"
#include "limbnav/filter/chi_square.h"
#include "limbnav/filter/filter_test_util.h"
#include "limbnav/filter/nav_input.h"
#include "limbnav/filter/uncertainty.h"
#include "limbnav/util/error.h"
#include "limbnav/util/random.h"

namespace limbnav {
namespace {

using testing_util::DefaultArc;

struct ArcRun {
  std::vector<NavEpoch> epochs;
  SyntheticTruth truth;
  NavInitialState init;
};

ArcRun MakeRun(const std::vector<MeasurementRow>& rows,
               const SyntheticTruth& truth,
               const FilterOptions& options,
               int run_index = 0) {
  const SyntheticArc& arc = DefaultArc();
  ArcRun run;
  run.truth = truth;
  run.epochs = BuildNavEpochs(arc.frames, rows);
  const Perturbation p = DrawPerturbation(UncertaintyModel{}, 7, run_index);
  run.init = DrawInitialState(truth.r_eclip_km[0],
                              truth.v_eclip_kms[0],
                              arc.moon_eclip_km[0],
                              p,
                              options);
  return run;
}

double PositionError(const FilterRun& run, const SyntheticTruth& truth, int k) {
  return (run.epochs[k].x.segment<3>(kNavPos) - truth.r_eclip_km[k]).norm();
}
double VelocityError(const FilterRun& run, const SyntheticTruth& truth, int k) {
  return (run.epochs[k].x.segment<3>(kNavVel) - truth.v_eclip_kms[k]).norm();
}

TEST(Ekf, ConvergesToTruthOnNoiseFreeMeasurements) {
  const SyntheticArc& arc = DefaultArc();
  const SyntheticTruth truth = PropagateSyntheticTruth(arc, {}, 0);
  FilterOptions options;
  const ArcRun r =
      MakeRun(testing_util::NoiseFreeRows(arc, truth), truth, options);
  const auto start = std::chrono::steady_clock::now();
  const FilterRun run = RunNavFilter(r.epochs, r.init, options, arc.table);
  const double ms = 1e3 * std::chrono::duration<double>(
                              std::chrono::steady_clock::now() - start)
                              .count();
  ASSERT_EQ(run.status, FilterStatus::kOk) << run.message;
  const int last = static_cast<int>(run.epochs.size()) - 1;
  const double e0 = (r.init.x.segment<3>(kNavPos) - truth.r_eclip_km[0]).norm();
  const double v0 =
      (r.init.x.segment<3>(kNavVel) - truth.v_eclip_kms[0]).norm();
  const double ef = PositionError(run, truth, last);
  const double vf = VelocityError(run, truth, last);
  std::printf(
      "noise-free: initial error %.1f km %.4f km/s -> final %.4f km %.3e km/s; "
      "sigma_r %.3f km; %d updates, %d gated; %.2f ms\n",
      e0,
      v0,
      ef,
      vf,
      std::sqrt(run.epochs[last].P.block<3, 3>(0, 0).trace()),
      run.num_updates,
      run.num_gated,
      ms);
  EXPECT_GT(e0, 1000.0);  // the test starts far away
  EXPECT_LT(ef, 1e-3 * e0);
  EXPECT_LT(ef, 1.0);
  EXPECT_LT(vf, 1e-5);  // 1 cm/s
  EXPECT_EQ(run.num_gated, 0);
  EXPECT_EQ(run.num_updates, last + 1);
  // The error decreases over the arc: after 12 h it is far below the start.
  EXPECT_LT(PositionError(run, truth, 144), 0.05 * e0);
}

TEST(Ekf, ConsiderParameterKeepsConvergenceOnNoiseFreeMeasurements) {
  // The default config's tuning (consider radius bias, short b time
  // constant) on exact measurements: the estimate still converges, and the
  // reported sigma covers the error.
  const SyntheticArc& arc = DefaultArc();
  const SyntheticTruth truth = PropagateSyntheticTruth(arc, {}, 0);
  const FilterOptions options = FilterOptionsForConfig("default", "nominal");
  ASSERT_GT(options.consider_radius_bias_px, 0.0);
  const ArcRun r =
      MakeRun(testing_util::NoiseFreeRows(arc, truth), truth, options);
  const FilterRun run = RunNavFilter(r.epochs, r.init, options, arc.table);
  ASSERT_EQ(run.status, FilterStatus::kOk) << run.message;
  const int last = static_cast<int>(run.epochs.size()) - 1;
  const double e0 = (r.init.x.segment<3>(kNavPos) - truth.r_eclip_km[0]).norm();
  const double ef = PositionError(run, truth, last);
  const double sigma_f =
      std::sqrt(run.epochs[last].P.block<3, 3>(kNavPos, kNavPos).trace());
  std::printf(
      "noise-free, default tuning: %.1f km -> %.3f km (sigma %.2f km)\n",
      e0,
      ef,
      sigma_f);
  EXPECT_LT(ef, 1e-3 * e0);
  EXPECT_LT(ef, 3.0 * sigma_f);
}

TEST(Ekf, GateRejectsA50SigmaOutlierAndLogsItsNis) {
  const SyntheticArc& arc = DefaultArc();
  const SyntheticTruth truth = PropagateSyntheticTruth(arc, {}, 0);
  std::vector<MeasurementRow> rows = SynthesizeMeasurements(
      arc, truth, SyntheticMeasurementOptions{}, nullptr, 11);
  const int k_bad = 500;
  // 50 sigma along the boresight-most uncertain axis of the measurement.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(rows[k_bad].cov_km2);
  rows[k_bad].moon_in_cam_km +=
      50.0 * std::sqrt(eig.eigenvalues()(2)) * eig.eigenvectors().col(2);
  FilterOptions options;
  const ArcRun r = MakeRun(rows, truth, options);
  const FilterRun run = RunNavFilter(r.epochs, r.init, options, arc.table);
  ASSERT_EQ(run.status, FilterStatus::kOk) << run.message;
  EXPECT_EQ(run.epochs[k_bad].status, NavEpochStatus::kGated);
  EXPECT_GT(run.epochs[k_bad].nis, 1000.0);
  EXPECT_EQ(run.num_gated, 1);
  EXPECT_EQ(run.epochs[k_bad - 1].status, NavEpochStatus::kUpdated);
  EXPECT_EQ(run.epochs[k_bad + 1].status, NavEpochStatus::kUpdated);
  EXPECT_GT(run.gate_threshold, 21.0);  // chi2(3) 99.99%: 21.11
  EXPECT_LT(run.gate_threshold, 21.2);

  // Without the gate the outlier is used and pulls the estimate away.
  FilterOptions open = options;
  open.gate_enabled = false;
  const FilterRun ungated = RunNavFilter(r.epochs, r.init, open, arc.table);
  EXPECT_EQ(ungated.epochs[k_bad].status, NavEpochStatus::kUpdated);
  EXPECT_NEAR(ungated.epochs[k_bad].nis,
              run.epochs[k_bad].nis,
              1e-9 * run.epochs[k_bad].nis);
  EXPECT_GT(PositionError(ungated, truth, k_bad),
            3.0 * PositionError(run, truth, k_bad));
}

TEST(Ekf, PropagatesAcrossMissingFrames) {
  const SyntheticArc& arc = DefaultArc();
  const SyntheticTruth truth = PropagateSyntheticTruth(arc, {}, 0);
  std::vector<MeasurementRow> rows = SynthesizeMeasurements(
      arc, truth, SyntheticMeasurementOptions{}, nullptr, 3);
  rows.erase(rows.begin() + 300, rows.begin() + 400);  // 100 frames missing
  rows[450].status = "no_limb";                        // a failed frame
  FilterOptions options;
  const ArcRun r = MakeRun(rows, truth, options);
  const FilterRun run = RunNavFilter(r.epochs, r.init, options, arc.table);
  ASSERT_EQ(run.status, FilterStatus::kOk) << run.message;
  for (int k = 300; k < 400; ++k) {
    EXPECT_EQ(run.epochs[k].status, NavEpochStatus::kPropagated);
    EXPECT_EQ(r.epochs[k].measurement_status, "missing");
  }
  EXPECT_EQ(run.epochs[550].status, NavEpochStatus::kPropagated);
  EXPECT_EQ(r.epochs[550].measurement_status, "no_limb");
  auto trace = [&](int k) { return run.epochs[k].P.block<3, 3>(0, 0).trace(); };
  EXPECT_GT(trace(399), 1.5 * trace(299));  // uncertainty grows over the gap
  EXPECT_LT(trace(420), trace(399));        // and shrinks after it
  EXPECT_LT(PositionError(run, truth, 864), 50.0);
}

TEST(Ekf, DivergenceIsAStatusNotNumbers) {
  const SyntheticArc& arc = DefaultArc();
  const SyntheticTruth truth = PropagateSyntheticTruth(arc, {}, 0);
  std::vector<MeasurementRow> rows = SynthesizeMeasurements(
      arc, truth, SyntheticMeasurementOptions{}, nullptr, 5);
  // From frame 400 on, the measurements jump by 20,000 km: every one is
  // gated, the filter reports divergence after 36 of them.
  for (std::size_t k = 400; k < rows.size(); ++k) {
    rows[k].moon_in_cam_km += Eigen::Vector3d(20000.0, 0.0, 0.0);
  }
  FilterOptions options;
  const ArcRun r = MakeRun(rows, truth, options);
  const FilterRun run = RunNavFilter(r.epochs, r.init, options, arc.table);
  EXPECT_EQ(run.status, FilterStatus::kDiverged);
  EXPECT_EQ(run.diverged_epoch, 400 + options.divergence_consecutive_gated - 1);
  EXPECT_NE(run.message.find("consecutive measurements gated"),
            std::string::npos)
      << run.message;
  EXPECT_NE(run.message.find("frame 435"), std::string::npos) << run.message;
  for (std::size_t k = run.diverged_epoch; k < run.epochs.size(); ++k) {
    EXPECT_EQ(run.epochs[k].status, NavEpochStatus::kDiverged);
    EXPECT_FALSE(run.epochs[k].has_estimate());
  }
  EXPECT_TRUE(run.epochs[399].x.allFinite());

  // A covariance beyond the bound is divergence too.
  FilterOptions tight = options;
  tight.divergence_position_sigma_km = 10.0;
  const FilterRun run2 = RunNavFilter(r.epochs, r.init, tight, arc.table);
  EXPECT_EQ(run2.status, FilterStatus::kDiverged);
  EXPECT_EQ(run2.diverged_epoch, 0);
  EXPECT_NE(run2.message.find("trace P_rr"), std::string::npos) << run2.message;
}

TEST(Ekf, RefusesDuplicateAndUnsortedEpochs) {
  const SyntheticArc& arc = DefaultArc();
  const SyntheticTruth truth = PropagateSyntheticTruth(arc, {}, 0);
  FilterOptions options;
  ArcRun r = MakeRun(testing_util::NoiseFreeRows(arc, truth), truth, options);
  std::vector<NavEpoch> dup = r.epochs;
  dup[10].tdb_s = dup[9].tdb_s;
  dup[10].t_s = dup[9].t_s;
  try {
    RunNavFilter(dup, r.init, options, arc.table);
    FAIL() << "duplicate epoch accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("duplicate or unsorted epochs"),
              std::string::npos)
        << e.what();
  }
  std::vector<NavEpoch> unsorted = r.epochs;
  std::swap(unsorted[20], unsorted[21]);
  EXPECT_THROW(RunNavFilter(unsorted, r.init, options, arc.table), Error);
  std::vector<NavEpoch> nan = r.epochs;
  nan[30].moon_in_cam_km.x() = std::nan("");
  EXPECT_THROW(RunNavFilter(nan, r.init, options, arc.table), Error);
}

TEST(Ekf, TruthFreeStartFromTheFirstMeasurement) {
  const SyntheticArc& arc = DefaultArc();
  const SyntheticTruth truth = PropagateSyntheticTruth(arc, {}, 0);
  std::vector<MeasurementRow> rows = testing_util::NoiseFreeRows(arc, truth);
  rows[0].status = "no_limb";  // the first usable measurement is frame 1
  FilterOptions options;
  const std::vector<NavEpoch> epochs = BuildNavEpochs(arc.frames, rows);
  const NavInitialState init =
      InitialStateFromFirstMeasurement(epochs, options);
  EXPECT_EQ(init.epoch_index, 1);
  EXPECT_TRUE(init.from_measurement);
  // Exact measurement and no bias: r0 is the truth (ephemeris Moon from
  // ComputeSolarSystemSnapshot, the same as the environment's to ~1e-9).
  EXPECT_LT((init.x.segment<3>(kNavPos) - truth.r_eclip_km[1]).norm(), 1e-6);
  // The co-rotating velocity guess is within 3 sigma of the truth.
  const double dv = (init.x.segment<3>(kNavVel) - truth.v_eclip_kms[1]).norm();
  std::printf("co-rotating velocity guess error: %.3f km/s\n", dv);
  EXPECT_LT(dv, 3.0 * options.truth_free_velocity_sigma_kms);
  const FilterRun run = RunNavFilter(epochs, init, options, arc.table);
  ASSERT_EQ(run.status, FilterStatus::kOk) << run.message;
  EXPECT_EQ(run.epochs[0].status, NavEpochStatus::kNotInitialized);
  EXPECT_EQ(run.epochs[1].status, NavEpochStatus::kInitialized);
  EXPECT_LT(PositionError(run, truth, 864), 1.0);
}

// ---------------------------------------------------------------------------
// Linear-Gaussian check: with every body switched off the model is linear,
// r'' = a_r, and the EKF must equal the exact Gaussian conditional of the
// state on all measurements so far, computed here in one batch from the
// closed-form transition matrix and process noise (no recursion, no Joseph
// form, no RK4).

// Tapley et al. 2004 sec. 4.9 closed forms, per axis (as in nav_model_test).
Eigen::Matrix3d ClosedFormQ(double T, double tau, double q) {
  const double b = 1.0 / tau;
  const double e1 = std::exp(-b * T), e2 = std::exp(-2.0 * b * T);
  const double I1 = (1.0 - e1) / b, I2 = (1.0 - e2) / (2.0 * b);
  const double J1 = (1.0 - e1 * (1.0 + b * T)) / (b * b);
  const double Kq = T - 2.0 * I1 + I2;
  Eigen::Matrix3d Q;
  Q(2, 2) = q * I2;
  Q(1, 2) = Q(2, 1) = q / b * (I1 - I2);
  Q(1, 1) = q / (b * b) * Kq;
  Q(0, 2) = Q(2, 0) = q * (J1 / b - (I1 - I2) / (b * b));
  Q(0, 1) = Q(1, 0) = q * ((0.5 * T * T - J1) / (b * b) - Kq / (b * b * b));
  Q(0, 0) = q * (T * T * T / (3.0 * b * b) - (T * T - 2.0 * J1) / (b * b * b) +
                 Kq / (b * b * b * b));
  return Q;
}

TEST(Ekf, LinearGaussianCaseEqualsBatchConditioning) {
  FilterOptions options;
  options.gravity.include_earth = false;
  options.gravity.include_moon = false;
  options.gravity.include_sun = false;
  options.max_step_s = 30.0;
  options.acc_tau_s = 3000.0;
  options.acc_sigma_kms2 = 1e-6;
  options.bias_tau_s = 900.0;
  options.bias_sigma_km = Eigen::Vector3d(1.0, 2.0, 3.0);
  options.attitude_sigma_arcsec = 0.0;
  options.edge_sigma_px = 2.0;
  options.gate_enabled = false;

  constexpr int K = 12;
  const double dt = 300.0;
  const double tdb0 = UtcIsoToTdbSeconds("2025-12-16T06:45:00");
  Rng rng(42);
  std::vector<NavEpoch> epochs(K);
  for (int k = 0; k < K; ++k) {
    NavEpoch& e = epochs[k];
    e.frame = k;
    e.t_s = k * dt;
    e.tdb_s = tdb0 + e.t_s;
    e.cam_from_eclip = Eigen::Quaterniond(StandardNormal(&rng),
                                          StandardNormal(&rng),
                                          StandardNormal(&rng),
                                          StandardNormal(&rng))
                           .normalized()
                           .toRotationMatrix();
    e.has_measurement = true;
    Eigen::Matrix3d A = Eigen::Matrix3d::Random();
    e.moon_cov_km2 = A * A.transpose() + Eigen::Matrix3d::Identity();
    e.moon_in_cam_km =
        1000.0 * StandardNormal3(&rng) + Eigen::Vector3d(0.0, 0.0, 60000.0);
  }
  NavInitialState init;
  init.x.setZero();
  init.x.segment<3>(kNavPos) = Eigen::Vector3d(-4e5, 1e5, 2e4);
  init.x.segment<3>(kNavVel) = Eigen::Vector3d(0.1, -1.0, 0.05);
  init.P = InitialCovariance(options, 10000.0, 0.2);
  init.P(0, 3) = init.P(3, 0) = 0.3 * std::sqrt(init.P(0, 0) * init.P(3, 3));

  const FilterRun run = RunNavFilter(epochs, init, options, nullptr);
  ASSERT_EQ(run.status, FilterStatus::kOk) << run.message;

  // Closed-form transition over dt.
  const double beta = 1.0 / options.acc_tau_s;
  const double e = std::exp(-beta * dt);
  NavMatrix Phi = NavMatrix::Identity();
  Phi.block<3, 3>(0, 3) = dt * Eigen::Matrix3d::Identity();
  Phi.block<3, 3>(0, 6) =
      (dt / beta - (1.0 - e) / (beta * beta)) * Eigen::Matrix3d::Identity();
  Phi.block<3, 3>(3, 6) = (1.0 - e) / beta * Eigen::Matrix3d::Identity();
  Phi.block<3, 3>(6, 6) = e * Eigen::Matrix3d::Identity();
  Phi.block<3, 3>(9, 9) =
      std::exp(-dt / options.bias_tau_s) * Eigen::Matrix3d::Identity();
  const double q =
      2.0 * std::pow(options.acc_sigma_kms2, 2) / options.acc_tau_s;
  const Eigen::Matrix3d Qa = ClosedFormQ(dt, options.acc_tau_s, q);
  NavMatrix Q = NavMatrix::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) Q(3 * a + i, 3 * b + i) = Qa(a, b);
    }
    Q(9 + i, 9 + i) = std::pow(options.bias_sigma_km[i], 2) *
                      (1.0 - std::exp(-2.0 * dt / options.bias_tau_s));
  }

  // X = [x0; w1; ...; w_{K-1}], x_k = L_k X.
  const int nX = 12 * K;
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(nX);
  mu.head<12>() = init.x;
  Eigen::MatrixXd Sigma = Eigen::MatrixXd::Zero(nX, nX);
  Sigma.topLeftCorner<12, 12>() = init.P;
  for (int j = 1; j < K; ++j) Sigma.block<12, 12>(12 * j, 12 * j) = Q;
  std::vector<Eigen::MatrixXd> L(K, Eigen::MatrixXd::Zero(12, nX));
  for (int k = 0; k < K; ++k) {
    NavMatrix power = NavMatrix::Identity();  // Phi^(k - j)
    for (int j = k; j >= 0; --j) {
      L[k].block<12, 12>(0, 12 * j) = power;
      power = power * Phi;
    }
  }
  for (int k = 0; k < K; ++k) {
    const int nY = 3 * (k + 1);
    Eigen::MatrixXd M(nY, nX);
    Eigen::VectorXd y(nY);
    Eigen::MatrixXd Rall = Eigen::MatrixXd::Zero(nY, nY);
    for (int j = 0; j <= k; ++j) {
      const NavEpoch& ej = epochs[j];
      NavMeasurementJacobian H = NavMeasurementJacobian::Zero();
      H.block<3, 3>(0, 0) = -ej.cam_from_eclip;
      H.block<3, 3>(0, 9).setIdentity();
      M.middleRows(3 * j, 3) = H * L[j];
      const Eigen::Vector3d moon =
          ComputeSolarSystemSnapshot(ej.tdb_s)
              .Relative(EphemerisBody::kMoon,
                        EphemerisBody::kEarthMoonBarycentre,
                        EphemerisFrame::kEclipJ2000)
              .r_km;
      y.segment<3>(3 * j) = ej.moon_in_cam_km - ej.cam_from_eclip * moon;
      Rall.block<3, 3>(3 * j, 3 * j) =
          options.edge_sigma_px * options.edge_sigma_px * ej.moon_cov_km2;
    }
    const Eigen::MatrixXd Syy = M * Sigma * M.transpose() + Rall;
    const Eigen::MatrixXd Sxy = L[k] * Sigma * M.transpose();
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(Syy);
    const Eigen::VectorXd mean = L[k] * mu + Sxy * ldlt.solve(y - M * mu);
    const Eigen::MatrixXd cov =
        L[k] * Sigma * L[k].transpose() - Sxy * ldlt.solve(Sxy.transpose());
    const NavEpochEstimate& est = run.epochs[k];
    for (int i = 0; i < 12; ++i) {
      const double si = std::sqrt(cov(i, i));
      EXPECT_NEAR(est.x[i], mean[i], 1e-5 * si)
          << "epoch " << k << " state " << i;
      for (int j = 0; j < 12; ++j) {
        const double sj = std::sqrt(cov(j, j));
        EXPECT_NEAR(est.P(i, j), cov(i, j), 1e-6 * si * sj)
            << "epoch " << k << " P(" << i << "," << j << ")";
      }
    }
  }
}

// A filter told the truth's model: no b, no a_r, no attitude noise in the
// measurements (the synthetic truth has none), and no gate (the covariance
// is tested, not the gate). With nothing else between truth and model, the
// consider tests below give a mean NEES of 5.4.
FilterOptions TruthMatchedOptions() {
  FilterOptions o;
  o.gate_enabled = false;
  o.bias_sigma_km = Eigen::Vector3d::Constant(1e-3);
  o.acc_sigma_kms2 = 1e-14;
  o.attitude_sigma_arcsec = 0.0;
  return o;
}

// NEES of position and velocity at the last epoch, averaged over `runs`
// runs whose measurements are SynthesizeMeasurements(seed 100 + i) moved by
// perturb(i, rows), each filtered with `plain` and with `consider`; the
// 99% region of chi-square(6 runs) / runs.
struct NeesPair {
  double plain = 0.0, consider = 0.0, lo = 0.0, hi = 0.0;
};
NeesPair MeanFinalNees(
    int runs,
    const FilterOptions& plain,
    const FilterOptions& consider,
    const std::function<void(int, std::vector<MeasurementRow>*)>& perturb) {
  const SyntheticArc& arc = DefaultArc();
  const SyntheticTruth truth = PropagateSyntheticTruth(arc, {}, 0);
  NeesPair out;
  for (int i = 0; i < runs; ++i) {
    std::vector<MeasurementRow> rows =
        SynthesizeMeasurements(arc, truth, {}, nullptr, 100 + i);
    perturb(i, &rows);
    for (const FilterOptions* options : {&plain, &consider}) {
      const ArcRun r = MakeRun(rows, truth, *options, i);
      const FilterRun run = RunNavFilter(r.epochs, r.init, *options, arc.table);
      EXPECT_EQ(run.status, FilterStatus::kOk) << run.message;
      const int last = static_cast<int>(run.epochs.size()) - 1;
      Eigen::Matrix<double, 6, 1> e;
      e << run.epochs[last].x.segment<3>(kNavPos) - truth.r_eclip_km[last],
          run.epochs[last].x.segment<3>(kNavVel) - truth.v_eclip_kms[last];
      const Eigen::Matrix<double, 6, 6> P =
          run.epochs[last].P.topLeftCorner<6, 6>();
      (options == &plain ? out.plain : out.consider) +=
          e.dot(P.ldlt().solve(e)) / runs;
    }
  }
  out.lo = ChiSquareQuantile(0.005, 6.0 * runs) / runs;
  out.hi = ChiSquareQuantile(0.995, 6.0 * runs) / runs;
  return out;
}

// The consider filter inside the region, the plain one far above it.
void ExpectHonestOnlyWithConsider(const NeesPair& nees,
                                  const char* what,
                                  double s_px) {
  std::printf(
      "%s %.2f px: mean NEES %.2f considered, %.2f not (99%% region "
      "[%.2f, %.2f])\n",
      what,
      s_px,
      nees.consider,
      nees.plain,
      nees.lo,
      nees.hi);
  EXPECT_GT(nees.consider, nees.lo) << what;
  EXPECT_LT(nees.consider, nees.hi) << what;
  EXPECT_GT(nees.plain, 3.0 * nees.hi) << what;
}

TEST(Ekf, ConsiderRadiusBiasKeepsTheCovarianceHonest) {
  // Every run's measurements share one limb-radius bias dr ~ N(0, s^2)
  // [px], which scales all its ranges by (1 - dr / r_px), as the image
  // chain's does; the dynamics barely see such a scale. With dr considered
  // the filter is consistent; without, it claims a precision the bias does
  // not allow.
  const SyntheticArc& arc = DefaultArc();
  const double s_px = 0.3;
  const double focal_px = arc.options.camera.fx_px;
  const double radius_km = arc.options.moon_radius_km;
  const FilterOptions plain = TruthMatchedOptions();
  FilterOptions consider = plain;
  consider.consider_radius_bias_px = s_px;
  const NeesPair nees = MeanFinalNees(
      30, plain, consider, [&](int i, std::vector<MeasurementRow>* rows) {
        Rng rng(5000 + i);
        const double dr_px = s_px * StandardNormal(&rng);
        for (MeasurementRow& row : *rows) {
          const double rho = row.moon_in_cam_km.norm();
          row.radius_px = focal_px * radius_km /
                          std::sqrt(rho * rho - radius_km * radius_km);
          row.moon_in_cam_km *= 1.0 - dr_px / row.radius_px;
        }
      });
  ExpectHonestOnlyWithConsider(nees, "radius bias", s_px);
}

TEST(Ekf, ConsiderSunOffsetKeepsTheCovarianceHonest) {
  // As above, with a limb-centre shift ds ~ N(0, s^2) [px] towards the
  // Sun's direction on the sky, common to a run's frames: it moves every
  // measurement by (R / r_px) ds along that direction. The STR's roll
  // differs from frame to frame, so in camera axes the shift points a new
  // way every frame.
  const SyntheticArc& arc = DefaultArc();
  const SyntheticTruth truth = PropagateSyntheticTruth(arc, {}, 0);
  const double s_px = 0.3;
  const double radius_km = arc.options.moon_radius_km;
  const FilterOptions plain = TruthMatchedOptions();
  FilterOptions consider = plain;
  consider.consider_sun_offset_px = s_px;
  const NeesPair nees = MeanFinalNees(
      30, plain, consider, [&](int i, std::vector<MeasurementRow>* rows) {
        Rng rng(7000 + i);
        const double ds_px = s_px * StandardNormal(&rng);
        for (size_t k = 0; k < rows->size(); ++k) {
          MeasurementRow& row = (*rows)[k];
          const Eigen::Vector3d los = truth.moon_in_cam_km[k].normalized();
          // The Sun's direction (from the spacecraft; seen from the Moon it
          // differs by under 0.2 deg).
          const Eigen::Vector3d& sun = arc.frames[k].sun_in_cam;
          const Eigen::Vector3d sky = (sun - sun.dot(los) * los).normalized();
          row.moon_in_cam_km += (radius_km / row.radius_px) * ds_px * sky;
        }
      });
  ExpectHonestOnlyWithConsider(nees, "sun offset", s_px);
}

TEST(Ekf, EstimatedRadiusBiasIsHonestAndFindsTheBias) {
  // The same common radius bias as above, now a state of the filter
  // (estimate_radius_bias). Over 30 runs, with the true dr of each known:
  // the position-velocity NEES is consistent at every checked epoch of the
  // arc (3 h, 6 h, then every 12 h; 99 % chi-square regions with a
  // Bonferroni correction for the 8 epochs: NEES ~ chi2(6 runs) / runs if
  // the covariance is right), the normalised error of the estimated bias
  // (dr_hat - dr)^2 / sigma_dr^2 is consistent at the last epoch (chi2(runs)
  // / runs), and the arc tells something about dr (posterior sigma far
  // below the prior). The one-step update (max_update_iterations = 1),
  // linearised at the Monte Carlo start 10 % of the range off, is run on
  // the same data and must fail: its dr looks observable after an hour.
  const SyntheticArc& arc = DefaultArc();
  const SyntheticTruth truth = PropagateSyntheticTruth(arc, {}, 0);
  const double s_px = 0.3;
  const double focal_px = arc.options.camera.fx_px;
  const double radius_km = arc.options.moon_radius_km;
  FilterOptions options = TruthMatchedOptions();
  options.consider_radius_bias_px = s_px;
  options.estimate_radius_bias = true;
  const int runs = 30;
  const std::vector<int> checked = {36, 72, 144, 288, 432, 576, 720, 864};
  std::vector<double> nees(checked.size(), 0.0);
  double dr_nees = 0.0, sigma_dr_mean = 0.0;
  std::vector<double> nees_one_step(checked.size(), 0.0);
  FilterOptions one_step = options;
  one_step.max_update_iterations = 1;
  int max_iterations = 0;
  for (int i = 0; i < runs; ++i) {
    std::vector<MeasurementRow> rows =
        SynthesizeMeasurements(arc, truth, {}, nullptr, 100 + i);
    Rng rng(5000 + i);
    const double dr_px = s_px * StandardNormal(&rng);
    for (MeasurementRow& row : rows) {
      const double rho = row.moon_in_cam_km.norm();
      row.radius_px =
          focal_px * radius_km / std::sqrt(rho * rho - radius_km * radius_km);
      row.moon_in_cam_km *= 1.0 - dr_px / row.radius_px;
    }
    const ArcRun r = MakeRun(rows, truth, options, i);
    const FilterRun run = RunNavFilter(r.epochs, r.init, options, arc.table);
    ASSERT_EQ(run.status, FilterStatus::kOk) << run.message;
    EXPECT_EQ(run.num_unconverged_updates, 0);
    const FilterRun run1 = RunNavFilter(r.epochs, r.init, one_step, arc.table);
    ASSERT_EQ(run1.status, FilterStatus::kOk) << run1.message;
    EXPECT_EQ(run1.max_update_iterations, 1);
    max_iterations = std::max(max_iterations, run.max_update_iterations);
    ASSERT_EQ(static_cast<int>(run.epochs.size()) - 1, checked.back());
    for (std::size_t j = 0; j < checked.size(); ++j) {
      const int k = checked[j];
      const NavEpochEstimate& est = run.epochs[k];
      Eigen::Matrix<double, 6, 1> e;
      e << est.x.segment<3>(kNavPos) - truth.r_eclip_km[k],
          est.x.segment<3>(kNavVel) - truth.v_eclip_kms[k];
      nees[j] += e.dot(est.P.topLeftCorner<6, 6>().ldlt().solve(e)) / runs;
      const NavEpochEstimate& est1 = run1.epochs[k];
      e << est1.x.segment<3>(kNavPos) - truth.r_eclip_km[k],
          est1.x.segment<3>(kNavVel) - truth.v_eclip_kms[k];
      nees_one_step[j] +=
          e.dot(est1.P.topLeftCorner<6, 6>().ldlt().solve(e)) / runs;
    }
    const NavEpochEstimate& last = run.epochs.back();
    ASSERT_TRUE(std::isfinite(last.radius_bias_px));
    const double z = (last.radius_bias_px - dr_px) / last.radius_bias_sigma_px;
    dr_nees += z * z / runs;
    sigma_dr_mean += last.radius_bias_sigma_px / runs;
  }
  const double tail = 0.005 / static_cast<double>(checked.size());
  const double lo6 = ChiSquareQuantile(tail, 6.0 * runs) / runs;
  const double hi6 = ChiSquareQuantile(1.0 - tail, 6.0 * runs) / runs;
  const double lo1 = ChiSquareQuantile(0.005, 1.0 * runs) / runs;
  const double hi1 = ChiSquareQuantile(0.995, 1.0 * runs) / runs;
  for (std::size_t j = 0; j < checked.size(); ++j) {
    std::printf(
        "estimated radius bias: %4.1f h: mean NEES %.2f [%.2f, %.2f], "
        "one-step update %.2f\n",
        checked[j] * arc.options.step_s / 3600.0, nees[j], lo6, hi6,
        nees_one_step[j]);
    EXPECT_GT(nees[j], lo6) << "epoch " << checked[j];
    EXPECT_LT(nees[j], hi6) << "epoch " << checked[j];
  }
  std::printf(
      "estimated radius bias: dr NEES %.2f [%.2f, %.2f], sigma_dr %.4f px "
      "(prior %.3f); at most %d linearisations per update\n",
      dr_nees, lo1, hi1, sigma_dr_mean, s_px, max_iterations);
  EXPECT_GT(dr_nees, lo1);
  EXPECT_LT(dr_nees, hi1);
  EXPECT_LT(sigma_dr_mean, 0.1 * s_px);
  EXPECT_GT(nees_one_step.front(), 3.0 * hi6);
}

TEST(Ekf, GaussMarkovRadiusBiasRelaxesToItsPriorAcrossAGap) {
  // With radius_bias_tau_s > 0 and no measurements after frame 300, the
  // variance of dr must follow the closed form of a first-order
  // Gauss-Markov process over the whole gap, sigma^2(T) = a^2 sigma^2(0) +
  // (1 - a^2) s^2 with a = exp(-T / tau), while the filter composes it from
  // its RK4 steps; and dr's estimate decays by a.
  const SyntheticArc& arc = DefaultArc();
  const SyntheticTruth truth = PropagateSyntheticTruth(arc, {}, 0);
  std::vector<MeasurementRow> rows =
      SynthesizeMeasurements(arc, truth, {}, nullptr, 100);
  const int last_measured = 299;
  rows.erase(rows.begin() + last_measured + 1, rows.end());
  FilterOptions options = TruthMatchedOptions();
  options.estimate_radius_bias = true;
  options.consider_radius_bias_px = 0.3;
  options.radius_bias_tau_s = 20.0 * 3600.0;
  const ArcRun r = MakeRun(rows, truth, options, 0);
  const FilterRun run = RunNavFilter(r.epochs, r.init, options, arc.table);
  ASSERT_EQ(run.status, FilterStatus::kOk) << run.message;
  const NavEpochEstimate& before = run.epochs[last_measured];
  const NavEpochEstimate& after = run.epochs.back();
  ASSERT_EQ(after.status, NavEpochStatus::kPropagated);
  EXPECT_LT(before.radius_bias_sigma_px, 0.7 * options.consider_radius_bias_px);
  const double T = r.epochs.back().tdb_s - r.epochs[last_measured].tdb_s;
  const double a = std::exp(-T / options.radius_bias_tau_s);
  const double s2 = std::pow(options.consider_radius_bias_px, 2);
  const double expected_var =
      a * a * std::pow(before.radius_bias_sigma_px, 2) + (1.0 - a * a) * s2;
  EXPECT_NEAR(std::pow(after.radius_bias_sigma_px, 2), expected_var,
              1e-12 * s2);
  EXPECT_NEAR(after.radius_bias_px, a * before.radius_bias_px,
              1e-12 * options.consider_radius_bias_px);
}

TEST(Ekf, EstimatedRadiusBiasNeedsItsPrior) {
  FilterOptions options;
  options.estimate_radius_bias = true;
  options.consider_radius_bias_px = 0.0;
  EXPECT_THROW(options.Check(), Error);
  options.consider_radius_bias_px = 0.1;
  options.radius_bias_tau_s = -1.0;
  EXPECT_THROW(options.Check(), Error);
  options.radius_bias_tau_s = 0.0;
  EXPECT_NO_THROW(options.Check());
}

}  // namespace
}  // namespace limbnav
