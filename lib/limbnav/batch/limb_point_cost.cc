#include "limbnav/batch/limb_point_cost.h"

#include <ceres/jet.h>
#include <ceres/rotation.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>

namespace limbnav {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d m;
  m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return m;
}

// The projection's local scale [px/rad] of limb_residual.h at the line of
// sight s = (x, y, 1) across the limb of centre c, as LimbPointResidual
// computes it; T = double or a Jet over (x, y, c, fx, fy, k1..p2).
template <typename T>
T ScalePxPerRad(const T& x,
                const T& y,
                const T* c,
                const T& fx,
                const T& fy,
                const T* k1_to_p2,
                double skew_px) {
  using std::sqrt;
  const Eigen::Matrix<T, 3, 1> s(x, y, T(1.0));
  const Eigen::Matrix<T, 3, 1> cv(c[0], c[1], c[2]);
  const Eigen::Matrix<T, 3, 1> s_unit = s / s.norm();
  const Eigen::Matrix<T, 3, 1> c_unit = cv / cv.norm();
  Eigen::Matrix<T, 3, 1> t = s_unit * s_unit.dot(c_unit) - c_unit;
  t /= t.norm();
  const T dx = (t.x() - x * t.z()) / s_unit.z();
  const T dy = (t.y() - y * t.z()) / s_unit.z();
  T intrinsics[kIntrinsicsSize];
  intrinsics[kIntrinsicFx] = fx;
  intrinsics[kIntrinsicFy] = fy;
  intrinsics[kIntrinsicCx] = T(0.0);  // not used by the Jacobian
  intrinsics[kIntrinsicCy] = T(0.0);
  for (int i = 0; i < 5; ++i) intrinsics[kIntrinsicK1 + i] = k1_to_p2[i];
  T J[4];
  DistortNormalizedJacobian(intrinsics, x, y, J);
  const T dxd = J[0] * dx + J[1] * dy;
  const T dyd = J[2] * dx + J[3] * dy;
  const T du = fx * dxd + T(skew_px) * dyd;
  const T dv = fy * dyd;
  return sqrt(du * du + dv * dv);
}

}  // namespace

bool EvaluateLimbPointPosition(const LimbPointObservation& obs,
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
                               double* J_res_bias) {
  // The Moon's centre in the camera frame (the frame's blocks).
  double c_eclip[3];
  for (int i = 0; i < 3; ++i) c_eclip[i] = obs.moon_eclip_km[i] - r_km[i];
  double c_body_known[3];
  for (int i = 0; i < 3; ++i) {
    c_body_known[i] = obs.body_from_eclip(i, 0) * c_eclip[0] +
                      obs.body_from_eclip(i, 1) * c_eclip[1] +
                      obs.body_from_eclip(i, 2) * c_eclip[2];
  }
  double c_body[3];
  ceres::AngleAxisRotatePoint(dtheta_rad, c_body_known, c_body);
  const Eigen::Map<const Eigen::Quaterniond> q(cam_from_body_xyzw);
  const Eigen::Vector3d v_body(c_body[0], c_body[1], c_body[2]);
  const Eigen::Vector3d c = q * v_body;

  // The measured line of sight (the intrinsics), as
  // UndistortNormalizedFast: the Newton iterations, then one more step.
  const double fx = intrinsics[kIntrinsicFx];
  const double fy = intrinsics[kIntrinsicFy];
  const double uv[2] = {obs.uv_px.x(), obs.uv_px.y()};
  double xd = 0.0, yd = 0.0;
  PixelToNormalizedDistorted(intrinsics, obs.skew_px, uv, &xd, &yd);
  double xi = 0.0, yi = 0.0;
  if (!UndistortNormalized(intrinsics, xd, yd, &xi, &yi)) return false;
  double Dx = 0.0, Dy = 0.0;
  DistortNormalized(intrinsics, xi, yi, &Dx, &Dy);
  double JD[4];
  DistortNormalizedJacobian(intrinsics, xi, yi, JD);
  const double det = JD[0] * JD[3] - JD[1] * JD[2];
  if (!(det > 1e-12)) return false;
  const double ex = Dx - xd;
  const double ey = Dy - yd;
  const double x = xi - (JD[3] * ex - JD[1] * ey) / det;
  const double y = yi - (-JD[2] * ex + JD[0] * ey) / det;
  const Eigen::Vector3d s(x, y, 1.0);

  const double c_norm = c.norm();
  if (!(c_norm > obs.moon_radius_km) || !(c.z() > 0.0)) return false;
  const Eigen::Vector3d n = s.cross(c);
  const double n_norm = n.norm();
  const double s_dot_c = s.dot(c);
  const double angle = std::atan2(n_norm, s_dot_c);
  const double u_rho = obs.moon_radius_km / c_norm;
  const double rho = std::asin(u_rho);
  const double e_rad = angle - rho;

  const bool want_intrinsics = J_res_intrinsics != nullptr;
  const bool want_c =
      J_res_q != nullptr || J_res_r != nullptr || J_res_dtheta != nullptr;
  if (!want_intrinsics && !want_c) {
    const double scale = ScalePxPerRad(
        x, y, c.data(), fx, fy, intrinsics + kIntrinsicK1, obs.skew_px);
    *residual =
        (scale * e_rad - radius_bias_px - obs.known_offset_px) / obs.sigma_px;
    if (J_res_bias != nullptr) *J_res_bias = -1.0 / obs.sigma_px;
    return true;
  }

  // The scale and its derivatives: Jet dimensions x, y (0, 1), c (2..4),
  // fx, fy (5, 6), k1..p2 (7..11).
  using Jet = ceres::Jet<double, 12>;
  const Jet xj(x, 0), yj(y, 1);
  const Jet cj[3] = {Jet(c.x(), 2), Jet(c.y(), 3), Jet(c.z(), 4)};
  const Jet fxj(fx, 5), fyj(fy, 6);
  Jet kj[5];
  for (int i = 0; i < 5; ++i) kj[i] = Jet(intrinsics[kIntrinsicK1 + i], 7 + i);
  const Jet scale = ScalePxPerRad(xj, yj, cj, fxj, fyj, kj, obs.skew_px);
  const double inv_sigma = 1.0 / obs.sigma_px;
  *residual =
      (scale.a * e_rad - radius_bias_px - obs.known_offset_px) / obs.sigma_px;
  if (J_res_bias != nullptr) *J_res_bias = -inv_sigma;

  // d e / d s and d e / d c (atan2 and asin).
  const Eigen::Vector3d n_unit = n / n_norm;
  const double denom = n_norm * n_norm + s_dot_c * s_dot_c;
  const Eigen::Vector3d de_ds =
      (s_dot_c * c.cross(n_unit) - n_norm * c) / denom;
  const Eigen::Vector3d de_dc =
      (s_dot_c * n_unit.cross(s) - n_norm * s) / denom +
      obs.moon_radius_km / (c_norm * c_norm * std::sqrt(1.0 - u_rho * u_rho)) *
          (c / c_norm);

  // Of distance = scale e: d/dc and d/d(x, y), per pixel.
  const Eigen::Vector3d g_c =
      (e_rad * scale.v.segment<3>(2) + scale.a * de_dc) * inv_sigma;

  if (want_intrinsics) {
    // d(x, y)/d intrinsics = J_D^-1 (d(xd, yd)/d p - dD/dp at fixed (x, y)).
    Eigen::Matrix<double, 2, kIntrinsicsSize> A =
        Eigen::Matrix<double, 2, kIntrinsicsSize>::Zero();
    A(1, kIntrinsicFy) = -yd / fy;
    A(1, kIntrinsicCy) = -1.0 / fy;
    A(0, kIntrinsicFx) = -xd / fx;
    A(0, kIntrinsicCx) = -1.0 / fx;
    A(0, kIntrinsicFy) = -obs.skew_px / fx * A(1, kIntrinsicFy);
    A(0, kIntrinsicCy) = -obs.skew_px / fx * A(1, kIntrinsicCy);
    const double r2 = xi * xi + yi * yi;
    const double r4 = r2 * r2;
    const double r6 = r4 * r2;
    A(0, kIntrinsicK1) = -xi * r2;
    A(1, kIntrinsicK1) = -yi * r2;
    A(0, kIntrinsicK2) = -xi * r4;
    A(1, kIntrinsicK2) = -yi * r4;
    A(0, kIntrinsicK3) = -xi * r6;
    A(1, kIntrinsicK3) = -yi * r6;
    A(0, kIntrinsicP1) = -2.0 * xi * yi;
    A(1, kIntrinsicP1) = -(r2 + 2.0 * yi * yi);
    A(0, kIntrinsicP2) = -(r2 + 2.0 * xi * xi);
    A(1, kIntrinsicP2) = -2.0 * xi * yi;
    Eigen::Matrix2d JD_inverse;
    JD_inverse << JD[3], -JD[1], -JD[2], JD[0];
    JD_inverse /= det;
    const Eigen::Matrix<double, 2, kIntrinsicsSize> X_p = JD_inverse * A;
    const Eigen::RowVector2d g_xy = (e_rad * scale.v.head<2>().transpose() +
                                     scale.a * de_ds.head<2>().transpose()) *
                                    inv_sigma;
    Eigen::Map<Eigen::Matrix<double, 1, kIntrinsicsSize>> J_p(J_res_intrinsics);
    J_p = g_xy * X_p;
    const double e_sigma = e_rad * inv_sigma;
    J_p[kIntrinsicFx] += e_sigma * scale.v[5];
    J_p[kIntrinsicFy] += e_sigma * scale.v[6];
    for (int i = 0; i < 5; ++i) {
      J_p[kIntrinsicK1 + i] += e_sigma * scale.v[7 + i];
    }
  }

  if (want_c) {
    // c = Q(q) v_body with Eigen's product v + w uv + u x uv, uv = 2 u x v.
    const Eigen::Vector3d u = q.vec();
    const double w = q.w();
    const Eigen::Matrix3d Q = Eigen::Matrix3d::Identity() + 2.0 * w * Skew(u) +
                              2.0 * Skew(u) * Skew(u);
    if (J_res_q != nullptr) {
      Eigen::Matrix<double, 3, 4> C_q;
      C_q.leftCols<3>() = -2.0 * w * Skew(v_body) +
                          2.0 * (u * v_body.transpose() +
                                 u.dot(v_body) * Eigen::Matrix3d::Identity() -
                                 2.0 * v_body * u.transpose());
      C_q.col(3) = 2.0 * u.cross(v_body);
      Eigen::Map<Eigen::RowVector4d> J_q(J_res_q);
      J_q = g_c.transpose() * C_q;
    }
    // R(dtheta) and d(R v)/d dtheta as ceres::AngleAxisRotatePoint.
    const Eigen::Vector3d theta(dtheta_rad[0], dtheta_rad[1], dtheta_rad[2]);
    const double phi2 = theta.squaredNorm();
    Eigen::Matrix3d R, C_theta_body;
    if (phi2 > std::numeric_limits<double>::epsilon()) {
      const double phi = std::sqrt(phi2);
      const Eigen::Matrix3d K = Skew(theta);
      R = Eigen::AngleAxisd(phi, theta / phi).toRotationMatrix();
      const Eigen::Matrix3d J_l = Eigen::Matrix3d::Identity() +
                                  (1.0 - std::cos(phi)) / phi2 * K +
                                  (phi - std::sin(phi)) / (phi2 * phi) * K * K;
      C_theta_body = -Skew(v_body) * J_l;
    } else {
      R = Eigen::Matrix3d::Identity() + Skew(theta);
      C_theta_body = -Skew(
          Eigen::Vector3d(c_body_known[0], c_body_known[1], c_body_known[2]));
    }
    const Eigen::RowVector3d g_body = g_c.transpose() * Q;
    if (J_res_dtheta != nullptr) {
      Eigen::Map<Eigen::RowVector3d> J_theta(J_res_dtheta);
      J_theta = g_body * C_theta_body;
    }
    if (J_res_r != nullptr) {
      Eigen::Map<Eigen::RowVector3d> J_r(J_res_r);
      J_r = -(g_body * R) * obs.body_from_eclip;
    }
  }
  return true;
}

bool LimbPointPositionCost::Evaluate(double const* const* parameters,
                                     double* residuals,
                                     double** jacobians) const {
  return EvaluateLimbPointPosition(
      observation_,
      parameters[0],
      parameters[1],
      parameters[2],
      parameters[3],
      parameters[4][0],
      residuals,
      jacobians != nullptr ? jacobians[0] : nullptr,
      jacobians != nullptr ? jacobians[1] : nullptr,
      jacobians != nullptr ? jacobians[2] : nullptr,
      jacobians != nullptr ? jacobians[3] : nullptr,
      jacobians != nullptr ? jacobians[4] : nullptr);
}

}  // namespace limbnav
