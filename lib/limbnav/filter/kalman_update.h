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
#include <algorithm>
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
  // Linearisations used (IteratedKalmanUpdateJoseph; 1 for the one-step
  // update) and whether the iteration met its tolerance.
  int iterations = 1;
  bool converged = true;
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

// The iterated update (iterated EKF: Jazwinski 1970, sec. 8.3; Bell and
// Cathey 1993 show it is the Gauss-Newton method on the maximum a
// posteriori cost) for a nonlinear h. model(x, &h, &H) gives h(x) and its
// Jacobian. From the prior (x, P), with x_0 = x:
//   H_i = dh/dx (x_i),  K_i = P H_i^T (H_i P H_i^T + R)^-1,
//   x_{i+1} = x + K_i (z - h(x_i) - H_i (x - x_i)),
// until every |x_{i+1} - x_i| is below tolerance times its prior sigma, or
// max_iterations linearisations; then P+ is the Joseph form with the last
// (K_i, H_i). The NIS and the gate use the prior's innovation z - h(x_0)
// and S_0, as the one-step update does, so the first iterate is
// KalmanUpdateJoseph's result; for a linear h the second iterate equals
// it. Consider states (the last num_consider) keep a zero gain row, so they
// stay at the prior in every iterate (the Schmidt update of each
// linearisation).
template <int N, int M, class Model>
KalmanUpdateInfo IteratedKalmanUpdateJoseph(
    const Eigen::Matrix<double, M, 1>& z,
    const Model& model,
    const Eigen::Matrix<double, M, M>& R,
    double gate_threshold,
    Eigen::Matrix<double, N, 1>* x,
    Eigen::Matrix<double, N, N>* P,
    int num_consider,
    int max_iterations,
    double tolerance) {
  using VecN = Eigen::Matrix<double, N, 1>;
  using MatN = Eigen::Matrix<double, N, N>;
  using MatMN = Eigen::Matrix<double, M, N>;
  using MatNM = Eigen::Matrix<double, N, M>;
  using MatM = Eigen::Matrix<double, M, M>;
  KalmanUpdateInfo info;
  info.iterations = 0;
  info.converged = false;
  const VecN x_prior = *x;
  const MatN& P_prior = *P;
  const VecN sigma = P_prior.diagonal().cwiseSqrt();
  VecN xi = x_prior;
  Eigen::Matrix<double, M, 1> h;
  MatMN H;
  MatNM K;
  for (int i = 0; i < std::max(1, max_iterations); ++i) {
    model(xi, &h, &H);
    ++info.iterations;
    const MatNM PHt = P_prior * H.transpose();
    MatM S = H * PHt + R;
    S = 0.5 * (S + S.transpose()).eval();
    const Eigen::LLT<MatM> llt(S);
    if (llt.info() != Eigen::Success) {
      info.outcome = KalmanUpdateOutcome::kSingular;
      return info;  // (x, P) unchanged
    }
    if (i == 0) {
      const Eigen::Matrix<double, M, 1> nu = z - h;
      info.nis = nu.dot(llt.solve(nu));
      if (!std::isfinite(info.nis)) {
        info.outcome = KalmanUpdateOutcome::kSingular;
        return info;
      }
      if (info.nis > gate_threshold) {
        info.outcome = KalmanUpdateOutcome::kGated;
        info.converged = true;
        return info;
      }
    }
    K = llt.solve(PHt.transpose()).transpose();
    if (num_consider > 0) K.bottomRows(num_consider).setZero();
    const VecN next = x_prior + K * (z - h - H * (x_prior - xi));
    bool small = true;
    for (int j = 0; j < static_cast<int>(next.size()); ++j) {
      const double step = std::abs(next(j) - xi(j));
      small = small && (sigma(j) > 0.0 ? step <= tolerance * sigma(j)
                                       : step == 0.0);
    }
    xi = next;
    if (small) {
      info.converged = true;
      break;
    }
  }
  *x = xi;
  const int n = static_cast<int>(P_prior.rows());
  const MatN IKH = MatN::Identity(n, n) - K * H;
  const MatN Pn = IKH * P_prior * IKH.transpose() + K * R * K.transpose();
  *P = 0.5 * (Pn + Pn.transpose());
  info.outcome = KalmanUpdateOutcome::kApplied;
  return info;
}

}  // namespace limbnav

#endif  // LIMBNAV_FILTER_KALMAN_UPDATE_H_
