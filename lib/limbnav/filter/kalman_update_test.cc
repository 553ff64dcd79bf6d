#include "limbnav/filter/kalman_update.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

namespace limbnav {
namespace {

TEST(KalmanUpdate, ScalarMatchesClosedForm) {
  // Prior N(m, p), measurement z = x + v, v ~ N(0, r): posterior mean
  // m + p/(p+r) (z-m), variance p r / (p + r).
  const double m = 2.0, p = 4.0, r = 1.0, z = 5.0;
  Eigen::Matrix<double, 1, 1> x, P, H, R, nu;
  x << m;
  P << p;
  H << 1.0;
  R << r;
  nu << z - m;
  const KalmanUpdateInfo info = KalmanUpdateJoseph<1, 1>(
      nu, H, R, std::numeric_limits<double>::infinity(), &x, &P);
  EXPECT_EQ(info.outcome, KalmanUpdateOutcome::kApplied);
  EXPECT_NEAR(x(0), m + p / (p + r) * (z - m), 1e-15);
  EXPECT_NEAR(P(0, 0), p * r / (p + r), 1e-15);
  EXPECT_NEAR(info.nis, (z - m) * (z - m) / (p + r), 1e-15);
}

TEST(KalmanUpdate, JosephEqualsInformationFormForOptimalGain) {
  // (P^-1 + H^T R^-1 H)^-1 is the posterior covariance of the optimal
  // update (information form), an algebraically different route.
  Eigen::Matrix<double, 4, 4> A;
  A << 4, 1, 0, 0.5, 1, 3, 0.2, 0, 0, 0.2, 2, 0.1, 0.5, 0, 0.1, 1;
  Eigen::Matrix<double, 4, 4> P = A * A.transpose();
  Eigen::Matrix<double, 2, 4> H;
  H << 1, 0, 2, 0, 0, 1, 0, -1;
  Eigen::Matrix<double, 2, 2> R;
  R << 0.5, 0.1, 0.1, 0.3;
  Eigen::Matrix<double, 4, 1> x = Eigen::Matrix<double, 4, 1>::Zero();
  Eigen::Matrix<double, 2, 1> nu(1.0, -2.0);
  const Eigen::Matrix<double, 4, 4> P0 = P;
  KalmanUpdateJoseph<4, 2>(
      nu, H, R, std::numeric_limits<double>::infinity(), &x, &P);
  const Eigen::Matrix<double, 4, 4> info_cov =
      (P0.inverse() + H.transpose() * R.inverse() * H).inverse();
  EXPECT_LT((P - info_cov).cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::Matrix<double, 4, 1> info_mean =
      info_cov * H.transpose() * R.inverse() * nu;
  EXPECT_LT((x - info_mean).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(P, P.transpose());
}

TEST(KalmanUpdate, GateLeavesStateUntouched) {
  Eigen::Matrix<double, 1, 1> x, P, H, R, nu;
  x << 0.0;
  P << 1.0;
  H << 1.0;
  R << 1.0;
  nu << 50.0 * std::sqrt(2.0);  // 50 sigma of S = 2
  const KalmanUpdateInfo info =
      KalmanUpdateJoseph<1, 1>(nu, H, R, 10.0, &x, &P);
  EXPECT_EQ(info.outcome, KalmanUpdateOutcome::kGated);
  EXPECT_NEAR(info.nis, 2500.0, 1e-9);
  EXPECT_EQ(x(0), 0.0);
  EXPECT_EQ(P(0, 0), 1.0);
}

TEST(KalmanUpdate, SingularInnovationCovarianceIsReported) {
  Eigen::Matrix<double, 2, 1> x = Eigen::Matrix<double, 2, 1>::Zero();
  Eigen::Matrix<double, 2, 2> P = Eigen::Matrix<double, 2, 2>::Zero();
  Eigen::Matrix<double, 1, 2> H(1.0, 0.0);
  Eigen::Matrix<double, 1, 1> R, nu;
  R << 0.0;
  nu << 1.0;
  const KalmanUpdateInfo info = KalmanUpdateJoseph<2, 1>(
      nu, H, R, std::numeric_limits<double>::infinity(), &x, &P);
  EXPECT_EQ(info.outcome, KalmanUpdateOutcome::kSingular);
}

TEST(KalmanUpdate, ConsiderParameterGivesTheTrueErrorVariance) {
  // z_k = x + c + v_k, k = 1..N, with c ~ N(0, s2) common to all k and
  // not estimated (Schmidt), v_k ~ N(0, r), a diffuse prior on x. x and c
  // are indistinguishable, so the estimate is the mean of the z_k, whose
  // error c + mean(v) has variance s2 + r / N: the filter's P must say so,
  // and an estimator that ignores c claims r / N.
  const double s2 = 0.25, r = 1.0, p0 = 1e8;
  const int n = 50;
  Eigen::Matrix<double, 2, 2> P;
  P << p0, 0.0, 0.0, s2;
  Eigen::Matrix<double, 2, 1> x = Eigen::Matrix<double, 2, 1>::Zero();
  Eigen::Matrix<double, 1, 2> H;
  H << 1.0, 1.0;
  Eigen::Matrix<double, 1, 1> R, nu;
  R << r;
  // The same measurements to a filter that does not know c.
  Eigen::Matrix<double, 1, 1> x_plain, P_plain, H_plain;
  x_plain << 0.0;
  P_plain << p0;
  H_plain << 1.0;
  for (int k = 0; k < n; ++k) {
    nu << 1.0;
    const KalmanUpdateInfo info =
        KalmanUpdateJoseph<2, 1>(nu, H, R, HUGE_VAL, &x, &P, nullptr, 1);
    ASSERT_EQ(info.outcome, KalmanUpdateOutcome::kApplied);
    KalmanUpdateJoseph<1, 1>(nu, H_plain, R, HUGE_VAL, &x_plain, &P_plain);
  }
  EXPECT_NEAR(P(0, 0), s2 + r / n, 1e-6);
  EXPECT_NEAR(P_plain(0, 0), r / n, 1e-6);
  // The consider parameter is neither estimated nor its variance reduced.
  EXPECT_EQ(x(1), 0.0);
  EXPECT_EQ(P(1, 1), s2);
  // Cross-covariance of the errors x - x_est = -(c + mean(v)) and c - 0.
  EXPECT_NEAR(P(0, 1), -s2, 1e-6);
}


// h(x) = p (1 - d) for x = [p (2), d]: the bilinear scale of the EKF's
// radius bias, in two dimensions.
void ScaledPoint(const Eigen::Vector3d& x, Eigen::Vector2d* h,
                 Eigen::Matrix<double, 2, 3>* H) {
  *h = x.head<2>() * (1.0 - x(2));
  H->leftCols<2>() = (1.0 - x(2)) * Eigen::Matrix2d::Identity();
  H->col(2) = -x.head<2>();
}

TEST(KalmanUpdate, IteratedUpdateOfALinearModelIsTheOneStepUpdate) {
  Eigen::Matrix<double, 3, 3> A;
  A << 2, 0.3, 0, 0.3, 1, 0.2, 0, 0.2, 0.5;
  const Eigen::Matrix3d P0 = A * A.transpose();
  Eigen::Matrix<double, 2, 3> H;
  H << 1, 0, 2, 0, 1, -1;
  Eigen::Matrix2d R;
  R << 0.4, 0.1, 0.1, 0.2;
  const Eigen::Vector3d x0(0.5, -1.0, 0.25);
  const Eigen::Vector2d z(1.0, 2.0);
  auto linear = [&](const Eigen::Vector3d& x, Eigen::Vector2d* h,
                    Eigen::Matrix<double, 2, 3>* Hx) {
    *h = H * x;
    *Hx = H;
  };
  for (int consider : {0, 1}) {
    Eigen::Vector3d x1 = x0, x2 = x0;
    Eigen::Matrix3d P1 = P0, P2 = P0;
    const Eigen::Vector2d nu = z - H * x0;
    const KalmanUpdateInfo one = KalmanUpdateJoseph<3, 2>(
        nu, H, R, HUGE_VAL, &x1, &P1, nullptr, consider);
    const KalmanUpdateInfo it = IteratedKalmanUpdateJoseph<3, 2>(
        z, linear, R, HUGE_VAL, &x2, &P2, consider, 10, 1e-9);
    ASSERT_EQ(it.outcome, KalmanUpdateOutcome::kApplied);
    EXPECT_TRUE(it.converged);
    EXPECT_EQ(it.iterations, 2);  // the second iterate equals the first
    EXPECT_NEAR(it.nis, one.nis, 1e-12);
    EXPECT_LT((x2 - x1).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((P2 - P1).cwiseAbs().maxCoeff(), 1e-12);
    if (consider == 1) {
      EXPECT_EQ(x2(2), x0(2));
    }
  }
}

TEST(KalmanUpdate, IteratedUpdateFindsTheMaximumAPosteriori) {
  // The MAP cost J(x) = (x - x0)^T P0^-1 (x - x0) + (z - h(x))^T R^-1
  // (z - h(x)) is stationary at the iterated update's result (Bell and
  // Cathey 1993): its gradient, by central differences of J written out
  // here, vanishes; at the one-step update's result it does not.
  const Eigen::Vector3d x0(8.0, 3.0, 0.0);  // the prior far from z
  const Eigen::Matrix3d P0 =
      Eigen::Vector3d(25.0, 25.0, 0.04).asDiagonal();
  const Eigen::Matrix2d R = 0.01 * Eigen::Matrix2d::Identity();
  const Eigen::Vector2d z(10.0, -2.0);
  auto cost = [&](const Eigen::Vector3d& x) {
    Eigen::Vector2d h;
    Eigen::Matrix<double, 2, 3> H;
    ScaledPoint(x, &h, &H);
    const Eigen::Vector3d dx = x - x0;
    const Eigen::Vector2d r = z - h;
    return dx.dot(P0.ldlt().solve(dx)) + r.dot(R.ldlt().solve(r));
  };
  auto gradient_norm = [&](const Eigen::Vector3d& x) {
    Eigen::Vector3d g;
    for (int j = 0; j < 3; ++j) {
      const double step = 1e-6 * std::sqrt(P0(j, j));
      Eigen::Vector3d a = x, b = x;
      a(j) += step;
      b(j) -= step;
      g(j) = (cost(a) - cost(b)) / (2.0 * step) * std::sqrt(P0(j, j));
    }
    return g.norm();
  };
  Eigen::Vector3d x_it = x0, x_one = x0;
  Eigen::Matrix3d P_it = P0, P_one = P0;
  const KalmanUpdateInfo it = IteratedKalmanUpdateJoseph<3, 2>(
      z, ScaledPoint, R, HUGE_VAL, &x_it, &P_it, 0, 50, 1e-12);
  ASSERT_EQ(it.outcome, KalmanUpdateOutcome::kApplied);
  EXPECT_TRUE(it.converged);
  EXPECT_GT(it.iterations, 2);
  const KalmanUpdateInfo one = IteratedKalmanUpdateJoseph<3, 2>(
      z, ScaledPoint, R, HUGE_VAL, &x_one, &P_one, 0, 1, 1e-12);
  EXPECT_EQ(one.iterations, 1);
  EXPECT_FALSE(one.converged);
  EXPECT_NEAR(one.nis, it.nis, 1e-12);  // both gate on the prior
  const double g_it = gradient_norm(x_it), g_one = gradient_norm(x_one);
  std::printf("MAP gradient: iterated %.2e (%d linearisations), one-step "
              "%.2e\n", g_it, it.iterations, g_one);
  EXPECT_LT(g_it, 1e-5);
  EXPECT_GT(g_one, 1.0);
  // The one-step update is KalmanUpdateJoseph with the prior's Jacobian.
  Eigen::Vector2d h;
  Eigen::Matrix<double, 2, 3> H;
  ScaledPoint(x0, &h, &H);
  Eigen::Vector3d x_ref = x0;
  Eigen::Matrix3d P_ref = P0;
  KalmanUpdateJoseph<3, 2>(z - h, H, R, HUGE_VAL, &x_ref, &P_ref);
  EXPECT_LT((x_one - x_ref).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((P_one - P_ref).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(KalmanUpdate, IteratedUpdateGatesOnThePriorInnovation) {
  Eigen::Vector3d x(1.0, 1.0, 0.0);
  Eigen::Matrix3d P = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d P0 = P;
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity();
  const KalmanUpdateInfo info = IteratedKalmanUpdateJoseph<3, 2>(
      Eigen::Vector2d(100.0, 0.0), ScaledPoint, R, 21.0, &x, &P, 0, 10, 1e-9);
  EXPECT_EQ(info.outcome, KalmanUpdateOutcome::kGated);
  // S = H P H^T + R with H = [I, -p] at p = (1, 1): nu^T S^-1 nu.
  Eigen::Matrix<double, 2, 3> H;
  H << 1, 0, -1, 0, 1, -1;
  const Eigen::Matrix2d S = H * P0 * H.transpose() + R;
  const Eigen::Vector2d nu(99.0, -1.0);
  EXPECT_NEAR(info.nis, nu.dot(S.ldlt().solve(nu)), 1e-9);
  EXPECT_EQ(x, Eigen::Vector3d(1.0, 1.0, 0.0));
  EXPECT_EQ(P, P0);
}

}  // namespace
}  // namespace limbnav
