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

}  // namespace
}  // namespace limbnav
