// The batch's star measurement: one 2-vector residual per identified star
// of a star frame (docs/batch.md, "Star frames"), the measured centroid
// minus the projection of the catalogue direction,
//   p = cam_from_body Exp(dtheta) body_from_j2000 d_j2000,
//   r = (pi(p) - uv) / sigma_px,   pi = K o D o (X/Z, Y/Z)
// (camera/camera_projection.h, the intrinsics templated for Ceres), with
// body_from_j2000 the star frame's attitude knowledge, dtheta its error as a
// nuisance (body axes, rad: body_from_j2000_true = Exp(dtheta)
// body_from_j2000, as the limb residual's), cam_from_body the mounting
// quaternion (Eigen x, y, z, w). Stars are at infinity: no position enters,
// and aberration is not modelled (the simulator does not render it).
// Blocks: intrinsics (9), cam_from_body (4), dtheta (3).
#ifndef LIMBNAV_BATCH_STAR_RESIDUAL_H_
#define LIMBNAV_BATCH_STAR_RESIDUAL_H_

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "limbnav/camera/camera_projection.h"

namespace limbnav {

struct StarObservation {
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();       // measured centroid
  Eigen::Vector3d dir_j2000 = Eigen::Vector3d::UnitZ();  // catalogue, unit
  Eigen::Matrix3d body_from_j2000 = Eigen::Matrix3d::Identity();  // knowledge
  double sigma_px = 0.1;  // 1 sigma per axis [px]
  double skew_px = 0.0;   // the camera's (fixed) skew
};

class StarDirectionResidual {
 public:
  explicit StarDirectionResidual(const StarObservation& observation)
      : obs_(observation) {
    d_body_known_ = obs_.body_from_j2000 * obs_.dir_j2000;
  }

  // Predicted distorted pixel.
  template <typename T>
  bool Predict(const T* intrinsics,
               const T* cam_from_body_xyzw,
               const T* dtheta,
               T* uv_px) const {
    const T d_known[3] = {
        T(d_body_known_.x()), T(d_body_known_.y()), T(d_body_known_.z())};
    T d_body[3];
    ceres::AngleAxisRotatePoint(dtheta, d_known, d_body);
    const Eigen::Map<const Eigen::Quaternion<T>> q(cam_from_body_xyzw);
    const Eigen::Matrix<T, 3, 1> p =
        q * Eigen::Matrix<T, 3, 1>(d_body[0], d_body[1], d_body[2]);
    const T p_in_cam[3] = {p.x(), p.y(), p.z()};
    return ProjectToPixel(intrinsics, obs_.skew_px, p_in_cam, uv_px);
  }

  template <typename T>
  bool operator()(const T* intrinsics,
                  const T* cam_from_body_xyzw,
                  const T* dtheta,
                  T* residual) const {
    T uv[2];
    if (!Predict(intrinsics, cam_from_body_xyzw, dtheta, uv)) return false;
    residual[0] = (uv[0] - T(obs_.uv_px.x())) / T(obs_.sigma_px);
    residual[1] = (uv[1] - T(obs_.uv_px.y())) / T(obs_.sigma_px);
    return true;
  }

  static ceres::CostFunction* Create(const StarObservation& observation) {
    return new ceres::
        AutoDiffCostFunction<StarDirectionResidual, 2, kIntrinsicsSize, 4, 3>(
            new StarDirectionResidual(observation));
  }

  const StarObservation& observation() const { return obs_; }

 private:
  StarObservation obs_;
  Eigen::Vector3d d_body_known_;
};

}  // namespace limbnav

#endif  // LIMBNAV_BATCH_STAR_RESIDUAL_H_
