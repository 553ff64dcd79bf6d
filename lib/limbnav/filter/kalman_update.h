// The Kalman measurement update in Joseph form with innovation gating,
// shared by the navigation EKF and tested on its own against closed-form
// linear-Gaussian answers.
//
// With prior (x, P), measurement z = H x + v, v ~ N(0, R), innovation
// nu = z - h(x):
//   S = H P H^T + R,  NIS = nu^T S^-1 nu,  K = P H^T S^-1,
//   x+ = x + K nu,
//   P+ = (I - K H) P (I - K H)^T + K R K^T        (Joseph form; Bucy &
//        Joseph 1968; Tapley, Schutz, Born 2004, Eq. 4.7.19)
// then P+ = (P+ + P+^T) / 2. The Joseph form is a sum of a congruence of a
// positive definite P and a positive semidefinite K R K^T, so P+ stays
// positive definite for any gain, even when round-off makes K slightly
// suboptimal. The innovation is gated before the update: NIS above the
// threshold leaves (x, P) unchanged (Bar-Shalom et al. 2001, sec. 5.4).
//
// Consider parameters (Schmidt 1966; Tapley, Schutz, Born 2004, sec. 6.4):
// the last num_consider states enter H and P but are not estimated. Their
// rows of K are set to zero before the update, so they and their variance
// stay as they were, while the Joseph form, valid for any gain, carries
// their uncertainty into the other states' covariance.
#ifndef LIMBNAV_FILTER_KALMAN_UPDATE_H_
#define LIMBNAV_FILTER_KALMAN_UPDATE_H_

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace limbnav {

enum class KalmanUpdateOutcome {
  kApplied,   // (x, P) updated
  kGated,     // NIS above the gate; (x, P) unchanged
  kSingular,  // S not positive definite; (x, P) unchanged
};

struct KalmanUpdateInfo {
  KalmanUpdateOutcome outcome = KalmanUpdateOutcome::kSingular;
  double nis = std::numeric_limits<double>::quiet_NaN();
};

// N state size, M measurement size (fixed or Eigen::Dynamic).
// gate_threshold = +inf disables the gate.
template <int N, int M>
KalmanUpdateInfo KalmanUpdateJoseph(
    const Eigen::Matrix<double, M, 1>& innovation,
    const Eigen::Matrix<double, M, N>& H,
    const Eigen::Matrix<double, M, M>& R,
    double gate_threshold,
    Eigen::Matrix<double, N, 1>* x,
    Eigen::Matrix<double, N, N>* P,
    Eigen::Matrix<double, M, M>* S_out = nullptr,
    int num_consider = 0) {
  KalmanUpdateInfo info;
  const Eigen::Matrix<double, N, M> PHt = (*P) * H.transpose();
  Eigen::Matrix<double, M, M> S = H * PHt + R;
  S = 0.5 * (S + S.transpose()).eval();
  if (S_out != nullptr) *S_out = S;
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
  if (llt.info() != Eigen::Success) return info;
  info.nis = innovation.dot(llt.solve(innovation));
  if (!std::isfinite(info.nis)) return info;
  if (info.nis > gate_threshold) {
    info.outcome = KalmanUpdateOutcome::kGated;
    return info;
  }
  // K = P H^T S^-1, from S K^T = H P (S symmetric).
  Eigen::Matrix<double, N, M> K = llt.solve(PHt.transpose()).transpose();
  const int n = static_cast<int>(P->rows());
  if (num_consider > 0) K.bottomRows(num_consider).setZero();
  *x += K * innovation;
  Eigen::Matrix<double, N, N> IKH =
      Eigen::Matrix<double, N, N>::Identity(n, n) - K * H;
  Eigen::Matrix<double, N, N> Pn =
      IKH * (*P) * IKH.transpose() + K * R * K.transpose();
  *P = 0.5 * (Pn + Pn.transpose());
  info.outcome = KalmanUpdateOutcome::kApplied;
  return info;
}

}  // namespace limbnav

#endif  // LIMBNAV_FILTER_KALMAN_UPDATE_H_
