#include "limbnav/opnav/christian_robinson.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "limbnav/util/error.h"

namespace limbnav {
namespace {

// Solves the (weighted) system diag(r) H n = r in the requested sense;
// noise_normal = sum_i r_i^2 R_h,i for the bias-compensated solver. Returns
// false if the solution is undefined.
bool SolveHorizonSystem(const Eigen::MatrixX3d& h,
                        const Eigen::VectorXd& row_scale,
                        HorizonSolver solver,
                        const Eigen::Matrix3d& noise_normal,
                        Eigen::Vector3d* n) {
  const Eigen::Index rows = h.rows();
  switch (solver) {
    case HorizonSolver::kOrdinaryLeastSquares: {
      const Eigen::MatrixX3d hw = row_scale.asDiagonal() * h;
      *n = hw.colPivHouseholderQr().solve(row_scale);
      return n->allFinite();
    }
    case HorizonSolver::kBiasCompensatedLeastSquares: {
      // (R^T R - N) n = R^T c with diag(r) H = Q R, c = (Q^T r)(0:2), solved
      // without forming R^T R: m = (I - R^-T N R^-1)^-1 c, n = R^-1 m.
      const Eigen::MatrixX3d hw = row_scale.asDiagonal() * h;
      const Eigen::HouseholderQR<Eigen::MatrixX3d> qr(hw);
      const Eigen::Matrix3d r =
          qr.matrixQR().topRows<3>().triangularView<Eigen::Upper>();
      const Eigen::Vector3d c =
          (qr.householderQ().transpose() * row_scale).head<3>();
      const Eigen::Matrix3d r_inv =
          r.triangularView<Eigen::Upper>().solve(Eigen::Matrix3d::Identity());
      const Eigen::Matrix3d k = r_inv.transpose() * noise_normal * r_inv;
      const Eigen::Matrix3d i_minus_k =
          Eigen::Matrix3d::Identity() - 0.5 * (k + k.transpose());
      const Eigen::LLT<Eigen::Matrix3d> llt(i_minus_k);
      if (llt.info() != Eigen::Success) return false;  // noise too large
      *n = r_inv * llt.solve(c);
      return n->allFinite();
    }
    case HorizonSolver::kTotalLeastSquares:
      break;
  }
  Eigen::MatrixX4d b(rows, 4);
  b.leftCols<3>() = h;
  b.col(3).setOnes();
  b = row_scale.asDiagonal() * b;
  const Eigen::JacobiSVD<Eigen::MatrixX4d> svd(b, Eigen::ComputeFullV);
  const Eigen::Vector4d v = svd.matrixV().col(3);
  // [H 1] v = 0  =>  H (-v(0:2) / v(3)) = 1.
  if (!(std::abs(v(3)) > 1e-14 * v.norm())) return false;
  *n = -v.head<3>() / v(3);
  return n->allFinite();
}

}  // namespace

HorizonBody HorizonBody::Sphere(double radius_km) {
  HorizonBody body;
  body.radii_km = Eigen::Vector3d::Constant(radius_km);
  body.Check();
  return body;
}

HorizonBody HorizonBody::Ellipsoid(const Eigen::Vector3d& radii_km,
                                   const Eigen::Matrix3d& body_from_cam) {
  HorizonBody body;
  body.radii_km = radii_km;
  body.body_from_cam = body_from_cam;
  body.Check();
  return body;
}

void HorizonBody::Check() const {
  for (int i = 0; i < 3; ++i) {
    LIMBNAV_REQUIRE(std::isfinite(radii_km(i)) && radii_km(i) > 0.0,
                    "horizon body: radii_km(" << i << ") must be positive "
                                              << "and finite (got "
                                              << radii_km(i) << ")");
  }
  LIMBNAV_REQUIRE(body_from_cam.allFinite(),
                  "horizon body: body_from_cam is not finite");
  const double orthonormality =
      (body_from_cam * body_from_cam.transpose() - Eigen::Matrix3d::Identity())
          .cwiseAbs()
          .maxCoeff();
  LIMBNAV_REQUIRE(orthonormality < 1e-9 && body_from_cam.determinant() > 0.0,
                  "horizon body: body_from_cam is not a rotation "
                  "(|R R^T - I| = "
                      << orthonormality
                      << ", det = " << body_from_cam.determinant() << ")");
}

Eigen::Matrix3d HorizonBody::ScaledFromCam() const {
  return radii_km.cwiseInverse().asDiagonal() * body_from_cam;
}

Eigen::Matrix3d HorizonBody::CamFromScaled() const {
  return body_from_cam.transpose() * radii_km.asDiagonal();
}

Eigen::Matrix3d HorizonBody::ShapeInCam() const {
  const Eigen::Matrix3d u = ScaledFromCam();
  return u.transpose() * u;
}

const char* HorizonStatusName(HorizonStatus status) {
  switch (status) {
    case HorizonStatus::kOk:
      return "ok";
    case HorizonStatus::kTooFewPoints:
      return "too_few_points";
    case HorizonStatus::kNonFiniteInput:
      return "non_finite_input";
    case HorizonStatus::kDegenerateGeometry:
      return "degenerate_geometry";
    case HorizonStatus::kNoExteriorSolution:
      return "no_exterior_solution";
  }
  return "unknown";
}

void ChristianRobinsonOptions::Check() const {
  LIMBNAV_REQUIRE(
      min_points >= 3,
      "christian_robinson: min_points must be >= 3 (got " << min_points << ")");
  LIMBNAV_REQUIRE(std::isfinite(min_singular_ratio) &&
                      min_singular_ratio >= 0.0 && min_singular_ratio < 1.0,
                  "christian_robinson: min_singular_ratio must be in [0, 1) "
                  "(got "
                      << min_singular_ratio << ")");
}

HorizonEstimate EstimateChristianRobinson(
    const std::vector<Eigen::Vector3d>& rays_in_cam,
    const HorizonBody& body,
    const ChristianRobinsonOptions& options,
    const std::vector<Eigen::Matrix3d>& ray_covariances) {
  options.Check();
  body.Check();
  const bool with_covariance = !ray_covariances.empty();
  LIMBNAV_REQUIRE(
      !with_covariance || ray_covariances.size() == rays_in_cam.size(),
      "christian_robinson: " << ray_covariances.size()
                             << " ray covariances for " << rays_in_cam.size()
                             << " rays");
  LIMBNAV_REQUIRE(
      with_covariance ||
          options.solver != HorizonSolver::kBiasCompensatedLeastSquares,
      "christian_robinson: the bias-compensated solver needs ray "
      "covariances");
  HorizonEstimate out;
  const int n_rays = static_cast<int>(rays_in_cam.size());
  out.n_points = n_rays;
  if (n_rays < std::max(3, options.min_points)) {
    out.status = HorizonStatus::kTooFewPoints;
    return out;
  }
  for (int i = 0; i < n_rays; ++i) {
    if (!rays_in_cam[i].allFinite() || rays_in_cam[i].norm() == 0.0 ||
        (with_covariance && !ray_covariances[i].allFinite())) {
      out.status = HorizonStatus::kNonFiniteInput;
      return out;
    }
  }

  // Rows h_i = U s_i / |U s_i| and the scale 1/|U s_i| for the gradients.
  const Eigen::Matrix3d u = body.ScaledFromCam();
  const Eigen::Matrix3d u_inv = body.CamFromScaled();
  Eigen::MatrixX3d h(n_rays, 3);
  Eigen::VectorXd inv_length(n_rays);
  for (int i = 0; i < n_rays; ++i) {
    const Eigen::Vector3d scaled = u * rays_in_cam[i];
    inv_length(i) = 1.0 / scaled.norm();
    h.row(i) = (scaled * inv_length(i)).transpose();
  }

  const Eigen::Vector3d singular_values =
      Eigen::JacobiSVD<Eigen::MatrixX3d>(h).singularValues();
  out.singular_ratio = singular_values(2) / singular_values(0);
  if (!(out.singular_ratio >= options.min_singular_ratio) ||
      singular_values(2) == 0.0) {
    out.status = HorizonStatus::kDegenerateGeometry;
    return out;
  }

  // Covariances of the rows h_i (bias-compensated solver).
  std::vector<Eigen::Matrix3d> row_covariances;
  if (with_covariance) {
    row_covariances.resize(n_rays);
    for (int i = 0; i < n_rays; ++i) {
      const Eigen::Vector3d hi = h.row(i).transpose();
      const Eigen::Matrix3d p =
          (Eigen::Matrix3d::Identity() - hi * hi.transpose()) * u *
          inv_length(i);
      row_covariances[i] = p * ray_covariances[i] * p.transpose();
    }
  }
  auto noise_normal_for = [&](const Eigen::VectorXd& scale) {
    Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
    for (size_t i = 0; i < row_covariances.size(); ++i) {
      sum += scale(i) * scale(i) * row_covariances[i];
    }
    return sum;
  };

  Eigen::VectorXd row_scale = Eigen::VectorXd::Ones(n_rays);
  Eigen::Vector3d n;
  if (!SolveHorizonSystem(
          h, row_scale, options.solver, noise_normal_for(row_scale), &n)) {
    out.status = HorizonStatus::kDegenerateGeometry;
    return out;
  }

  // Gradients g_i = U^T (I - h_i h_i^T) n / |U s_i| and residual variances.
  auto gradients_at = [&](const Eigen::Vector3d& n_at,
                          std::vector<Eigen::Vector3d>* g) {
    g->resize(n_rays);
    for (int i = 0; i < n_rays; ++i) {
      const Eigen::Vector3d hi = h.row(i).transpose();
      (*g)[i] = u.transpose() * (n_at - hi * hi.dot(n_at)) * inv_length(i);
    }
  };
  std::vector<Eigen::Vector3d> gradients;
  Eigen::VectorXd variance;
  auto variances_at = [&](const std::vector<Eigen::Vector3d>& g) {
    Eigen::VectorXd var(n_rays);
    for (int i = 0; i < n_rays; ++i) {
      var(i) = g[i].dot(ray_covariances[i] * g[i]);
    }
    return var;
  };
  if (with_covariance && options.weight_by_covariance) {
    gradients_at(n, &gradients);
    variance = variances_at(gradients);
    if (!(variance.minCoeff() > 0.0) || !variance.allFinite()) {
      out.status = HorizonStatus::kDegenerateGeometry;
      return out;
    }
    row_scale = variance.cwiseSqrt().cwiseInverse();
    if (!SolveHorizonSystem(
            h, row_scale, options.solver, noise_normal_for(row_scale), &n)) {
      out.status = HorizonStatus::kDegenerateGeometry;
      return out;
    }
  }

  out.n = n;
  const double nn = n.squaredNorm();
  if (!(nn > 1.0)) {
    out.status = HorizonStatus::kNoExteriorSolution;
    return out;
  }
  const double scale = 1.0 / std::sqrt(nn - 1.0);
  out.moon_in_cam_km = scale * (u_inv * n);

  gradients_at(n, &gradients);
  out.residuals.resize(n_rays);
  double sum_sq = 0.0;
  for (int i = 0; i < n_rays; ++i) {
    out.residuals[i] = h.row(i).dot(n) - 1.0;
    sum_sq += out.residuals[i] * out.residuals[i];
  }
  out.residual_rms = std::sqrt(sum_sq / n_rays);
  out.residual_gradients = gradients;

  if (with_covariance) {
    variance = variances_at(gradients);
    double normalized_sq = 0.0;
    for (int i = 0; i < n_rays; ++i) {
      if (variance(i) > 0.0) {
        normalized_sq += out.residuals[i] * out.residuals[i] / variance(i);
      }
    }
    out.normalized_residual_rms = std::sqrt(normalized_sq / n_rays);
    // P_n = (H^T W H)^-1 (H^T W S W H) (H^T W H)^-1 with W = diag(w_i),
    // w_i = row_scale_i^2.
    const Eigen::VectorXd w = row_scale.cwiseAbs2();
    const Eigen::Matrix3d normal = h.transpose() * w.asDiagonal() * h;
    const Eigen::VectorXd wsw = w.cwiseProduct(variance).cwiseProduct(w);
    const Eigen::Matrix3d middle = h.transpose() * wsw.asDiagonal() * h;
    const Eigen::Matrix3d normal_inv = normal.inverse();
    const Eigen::Matrix3d p_n = normal_inv * middle * normal_inv;
    const Eigen::Matrix3d f =
        scale * u_inv *
        (Eigen::Matrix3d::Identity() - n * n.transpose() / (nn - 1.0));
    const Eigen::Matrix3d p_r = f * p_n * f.transpose();
    out.cov_moon_in_cam_km2 = 0.5 * (p_r + p_r.transpose());
    out.has_covariance = true;
  }
  // A geometry so weak that the position or its covariance overflows (for
  // example three rays, two of them nearly equal, with n^T n just above 1:
  // fuzz/ found it) is no estimate.
  if (!out.moon_in_cam_km.allFinite() ||
      (with_covariance && !out.cov_moon_in_cam_km2.allFinite())) {
    out.status = HorizonStatus::kDegenerateGeometry;
    return out;
  }
  out.status = HorizonStatus::kOk;
  return out;
}

}  // namespace limbnav
