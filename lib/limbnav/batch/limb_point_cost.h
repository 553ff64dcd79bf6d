// The limb-point residual of limb_residual.h in its position-only form
// (LimbPointPositionResidual: blocks intrinsics (9), cam_from_body (4),
// r (3), dtheta (3), radius bias (1)) with hand-chained derivatives
// instead of automatic differentiation, for the batch's Jacobian
// evaluations (docs/performance.md "Batch estimator (issue 12)").
//
// The Moon's centre in the camera frame c depends only on the frame's
// blocks (mounting q, position r, attitude error dtheta), the measured
// line of sight s = (x, y, 1) only on the intrinsics, so
//   d res / d(q, r, dtheta) = (d res / d c) (d c / d(q, r, dtheta))
//   d res / d intrinsics    = (d res / d (x, y)) (d (x, y) / d intrinsics)
//                             + the scale's direct dependence,
// with
//   c = Q(q) R(dtheta) B (m - r), B = body_from_eclip, m the Moon;
//   Q(q) v = v + 2 w (u x v) + 2 u x (u x v), q = (u, w), Eigen's
//     quaternion-vector product, differentiated in q's four ambient
//     coordinates (EigenQuaternionManifold maps them to its tangent);
//   d (R(theta) v) / d theta = -[R v]x J_l(theta), J_l the left Jacobian
//     of SO(3), J_l = I + (1 - cos phi)/phi^2 [theta]x
//     + (phi - sin phi)/phi^3 [theta]x^2 (Barfoot, "State Estimation for
//     Robotics", 2017, Eq. 7.86 and 7.87); below phi^2 = epsilon,
//     ceres::AngleAxisRotatePoint's first-order form v + theta x v and its
//     derivative -[v]x;
//   (x, y) = D^-1(xd, yd): d(x, y) = J_D^-1 (d(xd, yd) - dD/dk dk) (the
//     implicit function theorem on D(x, y; k) = (xd, yd));
//   angle = atan2(|s x c|, s . c): d angle = (d d|n| - |n| d(s . c)) /
//     (|n|^2 + (s . c)^2), n = s x c, d|n| = n^ . (ds x c + s x dc);
//   rho = asin(R / |c|): d rho / d c = -R c^ / (|c|^2 sqrt(1 - R^2/|c|^2));
// and the projection's local scale differentiated in (x, y, c, fx, fy,
// k1..p2) by a 12-dimensional ceres::Jet (it is a short expression whose
// hand derivative would be long). limb_point_cost_test.cc checks every
// entry against central differences and against the automatic
// derivatives of LimbPointPositionResidual.
#ifndef LIMBNAV_BATCH_LIMB_POINT_COST_H_
#define LIMBNAV_BATCH_LIMB_POINT_COST_H_

#include <ceres/sized_cost_function.h>

#include "limbnav/batch/limb_residual.h"

namespace limbnav {

// The residual (distance - bias - known offset) / sigma and, for each
// non-null output, its gradient with respect to that block's ambient
// coordinates: J_res_intrinsics (9), J_res_q (4, x y z w), J_res_r (3),
// J_res_dtheta (3), J_res_bias (1). False where LimbPointResidual is
// false (the Moon behind the camera or the camera inside it, a singular
// undistortion).
bool EvaluateLimbPointPosition(const LimbPointObservation& observation,
                               const double* intrinsics,
                               const double* cam_from_body_xyzw,
                               const double* r_km,
                               const double* dtheta_rad,
                               double radius_bias_px,
                               double* residual,
                               double* J_res_intrinsics,
                               double* J_res_q,
                               double* J_res_r,
                               double* J_res_dtheta,
                               double* J_res_bias);

class LimbPointPositionCost
    : public ceres::SizedCostFunction<1, kIntrinsicsSize, 4, 3, 3, 1> {
 public:
  explicit LimbPointPositionCost(const LimbPointObservation& observation)
      : observation_(observation) {}

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override;

 private:
  LimbPointObservation observation_;
};

}  // namespace limbnav

#endif  // LIMBNAV_BATCH_LIMB_POINT_COST_H_
