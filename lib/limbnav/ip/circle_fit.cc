#include "limbnav/ip/circle_fit.h"

#include <glog/logging.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

#include "limbnav/util/error.h"
#include "limbnav/util/random.h"

namespace limbnav {

std::string_view CircleFitMethodName(CircleFitMethod method) {
  switch (method) {
    case CircleFitMethod::kKasa:
      return "kasa";
    case CircleFitMethod::kHyper:
      return "hyper";
    case CircleFitMethod::kGeometric:
      return "geometric";
  }
  return "unknown";
}

double CircleResidual(const PixelCircle& circle, const Eigen::Vector2d& p) {
  return (p - circle.center_px).norm() - circle.radius_px;
}

namespace {

// Points mapped to x' = (x - mean) / scale, scale the RMS distance to the
// mean, so every fit works on O(1) numbers.
struct Normalised {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  double scale = 1.0;
  Eigen::MatrixX2d xy;  // n x 2
};

// Shared input checks. Returns kOk and fills *norm, or the failure status.
LimbStatus Normalise(const std::vector<Eigen::Vector2d>& points,
                     Normalised* norm) {
  for (const auto& p : points) {
    if (!p.allFinite()) return LimbStatus::kBadInput;
  }
  if (points.size() < 3) return LimbStatus::kTooFewPoints;
  const int n = static_cast<int>(points.size());
  norm->mean.setZero();
  for (const auto& p : points) norm->mean += p;
  norm->mean /= n;
  norm->xy.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    norm->xy.row(i) = (points[i] - norm->mean).transpose();
  }
  // Scatter matrix: collinear (or coincident) points have a vanishing
  // smallest eigenvalue relative to the largest.
  const Eigen::Matrix2d scatter = norm->xy.transpose() * norm->xy / n;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter);
  const double lambda_max = eig.eigenvalues()(1);
  const double lambda_min = eig.eigenvalues()(0);
  if (!(lambda_max > 0.0) || lambda_min <= 1e-14 * lambda_max) {
    return LimbStatus::kDegenerate;
  }
  norm->scale = std::sqrt(scatter.trace());
  norm->xy /= norm->scale;
  return LimbStatus::kOk;
}

double RmsResidual(const std::vector<Eigen::Vector2d>& points,
                   const PixelCircle& circle) {
  if (points.empty()) return 0.0;
  double sum = 0.0;
  for (const auto& p : points) {
    const double e = CircleResidual(circle, p);
    sum += e * e;
  }
  return std::sqrt(sum / static_cast<double>(points.size()));
}

// Circle from algebraic coefficients in normalised coordinates, mapped back.
bool CircleFromCoefficients(const Eigen::Vector4d& coeffs,
                            const Normalised& norm,
                            PixelCircle* circle) {
  const double a = coeffs(0), b = coeffs(1), c = coeffs(2), d = coeffs(3);
  if (!coeffs.allFinite() || std::abs(a) <= 1e-14 * coeffs.norm()) {
    return false;  // a line, not a circle
  }
  const double disc = b * b + c * c - 4.0 * a * d;
  if (!(disc > 0.0)) return false;
  const Eigen::Vector2d center(-b / (2.0 * a), -c / (2.0 * a));
  const double radius = std::sqrt(disc) / (2.0 * std::abs(a));
  circle->center_px = norm.mean + norm.scale * center;
  circle->radius_px = norm.scale * radius;
  return circle->center_px.allFinite() && std::isfinite(circle->radius_px);
}

CircleFit Finish(const std::vector<Eigen::Vector2d>& points,
                 const PixelCircle& circle) {
  CircleFit fit;
  fit.status = LimbStatus::kOk;
  fit.circle = circle;
  fit.n_points = static_cast<int>(points.size());
  fit.rms_px = RmsResidual(points, circle);
  return fit;
}

}  // namespace

CircleFit FitCircleKasa(const std::vector<Eigen::Vector2d>& points_px) {
  CircleFit fit;
  Normalised norm;
  fit.status = Normalise(points_px, &norm);
  if (fit.status != LimbStatus::kOk) return fit;
  const int n = static_cast<int>(norm.xy.rows());
  Eigen::MatrixX3d design(n, 3);
  Eigen::VectorXd rhs(n);
  for (int i = 0; i < n; ++i) {
    const double x = norm.xy(i, 0), y = norm.xy(i, 1);
    design.row(i) << x, y, 1.0;
    rhs(i) = -(x * x + y * y);
  }
  const Eigen::JacobiSVD<Eigen::MatrixX3d> svd(
      design, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::Vector3d bcd = svd.solve(rhs);
  PixelCircle circle;
  if (!CircleFromCoefficients(
          Eigen::Vector4d(1.0, bcd(0), bcd(1), bcd(2)), norm, &circle)) {
    fit.status = LimbStatus::kDegenerate;
    return fit;
  }
  return Finish(points_px, circle);
}

CircleFit FitCircleHyper(const std::vector<Eigen::Vector2d>& points_px) {
  CircleFit fit;
  Normalised norm;
  fit.status = Normalise(points_px, &norm);
  if (fit.status != LimbStatus::kOk) return fit;
  const int n = static_cast<int>(norm.xy.rows());
  Eigen::MatrixX4d z_mat(n, 4);
  double z_mean = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = norm.xy(i, 0), y = norm.xy(i, 1);
    const double z = x * x + y * y;
    z_mat.row(i) << z, x, y, 1.0;
    z_mean += z;
  }
  z_mean /= n;
  const Eigen::JacobiSVD<Eigen::MatrixX4d> svd(z_mat, Eigen::ComputeThinV);
  const Eigen::Vector4d s = svd.singularValues();
  const Eigen::Matrix4d v = svd.matrixV();
  Eigen::Vector4d coeffs;
  if (s(3) <= 1e-12 * s(0)) {
    coeffs = v.col(3);  // the points lie exactly on a circle (or line)
  } else {
    // Centred data (xbar = ybar = 0): H = [8 zbar 0 0 2; 0 1 0 0; 0 0 1 0;
    // 2 0 0 0], whose inverse is [0 0 0 1/2; 0 1 0 0; 0 0 1 0;
    // 1/2 0 0 -2 zbar].
    Eigen::Matrix4d h_inv = Eigen::Matrix4d::Zero();
    h_inv(0, 3) = h_inv(3, 0) = 0.5;
    h_inv(1, 1) = h_inv(2, 2) = 1.0;
    h_inv(3, 3) = -2.0 * z_mean;
    const Eigen::Matrix4d y = v * s.asDiagonal() * v.transpose();
    const Eigen::Matrix4d q = y * h_inv * y;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(
        0.5 * (q + q.transpose()));
    int pick = -1;
    for (int k = 0; k < 4; ++k) {  // eigenvalues are ascending
      if (eig.eigenvalues()(k) > 0.0) {
        pick = k;
        break;
      }
    }
    if (pick < 0) {
      fit.status = LimbStatus::kDegenerate;
      return fit;
    }
    const Eigen::Vector4d b = eig.eigenvectors().col(pick);
    coeffs = v * s.cwiseInverse().asDiagonal() * v.transpose() * b;
  }
  PixelCircle circle;
  if (!CircleFromCoefficients(coeffs, norm, &circle)) {
    fit.status = LimbStatus::kDegenerate;
    return fit;
  }
  return Finish(points_px, circle);
}

CircleFit FitCircleGeometric(const std::vector<Eigen::Vector2d>& points_px,
                             const PixelCircle& initial) {
  CircleFit fit;
  Normalised norm;
  fit.status = Normalise(points_px, &norm);
  if (fit.status != LimbStatus::kOk) return fit;
  if (!initial.center_px.allFinite() || !std::isfinite(initial.radius_px) ||
      initial.radius_px <= 0.0) {
    fit.status = LimbStatus::kBadInput;
    return fit;
  }
  const int n = static_cast<int>(norm.xy.rows());
  // Parameters (cx, cy, r) in normalised coordinates.
  Eigen::Vector3d x((initial.center_px - norm.mean).x() / norm.scale,
                    (initial.center_px - norm.mean).y() / norm.scale,
                    initial.radius_px / norm.scale);
  auto cost_of = [&](const Eigen::Vector3d& params) {
    double cost = 0.0;
    for (int i = 0; i < n; ++i) {
      const double e =
          (norm.xy.row(i).transpose() - params.head<2>()).norm() - params(2);
      cost += e * e;
    }
    return cost;
  };
  double cost = cost_of(x);
  double lambda = 1e-3;
  bool converged = false;
  for (int iteration = 0; iteration < 200; ++iteration) {
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jte = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d d = norm.xy.row(i).transpose() - x.head<2>();
      const double dist = d.norm();
      if (dist == 0.0) continue;  // a point at the centre: no gradient
      const double e = dist - x(2);
      const Eigen::Vector3d j(-d.x() / dist, -d.y() / dist, -1.0);
      jtj += j * j.transpose();
      jte += j * e;
    }
    Eigen::Matrix3d damped = jtj;
    damped.diagonal() *= (1.0 + lambda);
    const Eigen::Vector3d step = damped.ldlt().solve(-jte);
    if (!step.allFinite()) break;
    const Eigen::Vector3d trial = x + step;
    const double trial_cost = cost_of(trial);
    if (trial_cost <= cost) {
      x = trial;
      const bool small = step.norm() < 1e-14 * (1.0 + x.norm()) ||
                         cost - trial_cost <= 1e-16 * (1.0 + cost);
      cost = trial_cost;
      lambda = std::max(lambda / 10.0, 1e-12);
      if (small) {
        converged = true;
        break;
      }
    } else {
      lambda *= 10.0;
      if (lambda > 1e12) {
        converged = true;  // no descent direction left: at the minimum
        break;
      }
    }
  }
  PixelCircle circle;
  circle.center_px = norm.mean + norm.scale * x.head<2>();
  circle.radius_px = norm.scale * std::abs(x(2));
  if (!converged || !circle.center_px.allFinite() ||
      !std::isfinite(circle.radius_px) || circle.radius_px <= 0.0) {
    fit.status = LimbStatus::kDegenerate;
    return fit;
  }
  return Finish(points_px, circle);
}

CircleFit FitCircle(const std::vector<Eigen::Vector2d>& points_px,
                    CircleFitMethod method) {
  switch (method) {
    case CircleFitMethod::kKasa:
      return FitCircleKasa(points_px);
    case CircleFitMethod::kHyper:
      return FitCircleHyper(points_px);
    case CircleFitMethod::kGeometric: {
      const CircleFit start = FitCircleHyper(points_px);
      if (start.status != LimbStatus::kOk) return start;
      return FitCircleGeometric(points_px, start.circle);
    }
  }
  LOG(FATAL) << "unknown CircleFitMethod";
  return CircleFit{};
}

void RansacOptions::Check() const {
  LIMBNAV_REQUIRE(
      std::isfinite(inlier_threshold_px) && inlier_threshold_px > 0.0,
      "ransac.inlier_threshold_px: " << inlier_threshold_px << " must be > 0");
  LIMBNAV_REQUIRE(confidence > 0.0 && confidence < 1.0,
                  "ransac.confidence: " << confidence << " must be in (0, 1)");
  LIMBNAV_REQUIRE(
      min_iterations >= 1,
      "ransac.min_iterations: " << min_iterations << " must be >= 1");
  LIMBNAV_REQUIRE(max_iterations >= min_iterations,
                  "ransac.max_iterations: " << max_iterations
                                            << " must be >= min_iterations ("
                                            << min_iterations << ")");
  LIMBNAV_REQUIRE(refinement_passes >= 0 && refinement_passes <= 100,
                  "ransac.refinement_passes: " << refinement_passes
                                               << " must be in [0, 100]");
}

void CircleFitOptions::Check() const {
  ransac.Check();
  LIMBNAV_REQUIRE(min_points >= 3,
                  "circle_fit.min_points: " << min_points << " must be >= 3");
  LIMBNAV_REQUIRE(min_inliers >= 3,
                  "circle_fit.min_inliers: " << min_inliers << " must be >= 3");
  LIMBNAV_REQUIRE(
      std::isfinite(min_radius_px) && min_radius_px > 0.0,
      "circle_fit.min_radius_px: " << min_radius_px << " must be > 0");
  LIMBNAV_REQUIRE(std::isfinite(max_radius_px) && max_radius_px > min_radius_px,
                  "circle_fit.max_radius_px: " << max_radius_px
                                               << " must be > min_radius_px ("
                                               << min_radius_px << ")");
}

namespace internal {

bool CircleThroughThreePoints(const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b,
                              const Eigen::Vector2d& c,
                              PixelCircle* circle) {
  const Eigen::Vector2d ab = b - a;
  const Eigen::Vector2d ac = c - a;
  const double d = 2.0 * (ab.x() * ac.y() - ab.y() * ac.x());
  const double scale = ab.norm() * ac.norm();
  if (!(std::abs(d) > 1e-10 * scale) || scale == 0.0) return false;
  const double ab2 = ab.squaredNorm();
  const double ac2 = ac.squaredNorm();
  const Eigen::Vector2d offset((ac.y() * ab2 - ab.y() * ac2) / d,
                               (ab.x() * ac2 - ac.x() * ab2) / d);
  circle->center_px = a + offset;
  circle->radius_px = offset.norm();
  return circle->center_px.allFinite() && std::isfinite(circle->radius_px);
}

}  // namespace internal

namespace {

// Indices of points within the threshold of the circle.
std::vector<int> SelectInliers(const std::vector<Eigen::Vector2d>& points,
                               const PixelCircle& circle,
                               double threshold_px) {
  std::vector<int> inliers;
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    if (std::abs(CircleResidual(circle, points[i])) < threshold_px) {
      inliers.push_back(i);
    }
  }
  return inliers;
}

std::vector<Eigen::Vector2d> Gather(const std::vector<Eigen::Vector2d>& points,
                                    const std::vector<int>& indices) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(indices.size());
  for (int i : indices) out.push_back(points[i]);
  return out;
}

// Points scored between two checks of the RANSAC early exit.
constexpr int kScoreBlock = 16;

bool RadiusInBounds(const PixelCircle& circle, const CircleFitOptions& opt) {
  return circle.radius_px >= opt.min_radius_px &&
         circle.radius_px <= opt.max_radius_px;
}

}  // namespace

RobustCircleFit FitLimbCircle(const std::vector<Eigen::Vector2d>& points_px,
                              const CircleFitOptions& options,
                              const CameraModel* camera) {
  RobustCircleFit out;
  out.n_points = static_cast<int>(points_px.size());
  out.in_undistorted_pixels = options.fit_in_undistorted_pixels;
  CHECK(!options.fit_in_undistorted_pixels || camera != nullptr)
      << "FitLimbCircle: fit_in_undistorted_pixels needs a camera";

  // Usable points (finite, undistortable) and their input indices.
  std::vector<Eigen::Vector2d> pts;
  std::vector<int> source;
  for (int i = 0; i < out.n_points; ++i) {
    const Eigen::Vector2d& p = points_px[i];
    if (!p.allFinite()) continue;
    if (options.fit_in_undistorted_pixels) {
      const auto q = camera->UndistortPixel(p);
      if (!q || !q->allFinite()) continue;
      pts.push_back(*q);
    } else {
      pts.push_back(p);
    }
    source.push_back(i);
  }
  out.n_usable = static_cast<int>(pts.size());
  if (out.n_usable == 0 && out.n_points > 0) {
    out.status = LimbStatus::kBadInput;
    return out;
  }
  if (out.n_usable < options.min_points) {
    out.status = LimbStatus::kTooFewPoints;
    return out;
  }
  const int n = out.n_usable;

  std::vector<int> inliers(n);
  for (int i = 0; i < n; ++i) inliers[i] = i;
  const double t = options.ransac.inlier_threshold_px;
  if (options.ransac.enabled) {
    Rng rng(options.ransac.seed);
    auto draw = [&rng, n]() {
      return std::min(n - 1, static_cast<int>(Uniform01(&rng) * n));
    };
    double best_score = std::numeric_limits<double>::infinity();
    int best_count = 0;
    PixelCircle best;
    int needed = options.ransac.max_iterations;
    int it = 0;
    for (; it < options.ransac.max_iterations; ++it) {
      if (it >= options.ransac.min_iterations && it >= needed) break;
      const int i0 = draw();
      int i1 = draw();
      int i2 = draw();
      if (i1 == i0 || i2 == i0 || i2 == i1) continue;
      PixelCircle hypothesis;
      if (!internal::CircleThroughThreePoints(
              pts[i0], pts[i1], pts[i2], &hypothesis) ||
          !RadiusInBounds(hypothesis, options)) {
        continue;
      }
      // MSAC score. Its terms are >= 0, so the partial sums never decrease
      // (also in floating point): once one reaches best_score the
      // hypothesis cannot win and the rest is skipped (checked every
      // kScoreBlock points), which changes nothing in the outcome.
      double score = 0.0;
      int count = 0;
      for (int begin = 0; begin < n && score < best_score;
           begin += kScoreBlock) {
        const int end = std::min(n, begin + kScoreBlock);
        for (int i = begin; i < end; ++i) {
          const double e = CircleResidual(hypothesis, pts[i]);
          if (std::abs(e) < t) {
            ++count;
            score += e * e;
          } else {
            score += t * t;
          }
        }
      }
      if (score < best_score) {
        best_score = score;
        best_count = count;
        best = hypothesis;
        const double w = static_cast<double>(count) / n;
        const double miss = 1.0 - w * w * w;
        if (miss <= 0.0) {
          needed = 0;
        } else if (miss < 1.0) {
          const double k =
              std::log(1.0 - options.ransac.confidence) / std::log(miss);
          needed = static_cast<int>(
              std::min<double>(std::ceil(k), options.ransac.max_iterations));
        }
      }
    }
    out.iterations = it;
    if (best_count < 3) {
      out.status = LimbStatus::kDegenerate;
      return out;
    }
    inliers = SelectInliers(pts, best, t);
  }

  CircleFit fit = FitCircle(Gather(pts, inliers), options.method);
  if (options.ransac.enabled) {
    for (int pass = 0; pass < options.ransac.refinement_passes; ++pass) {
      if (fit.status != LimbStatus::kOk) break;
      std::vector<int> next = SelectInliers(pts, fit.circle, t);
      if (next == inliers) break;
      if (static_cast<int>(next.size()) < options.min_inliers) break;
      const CircleFit refit = FitCircle(Gather(pts, next), options.method);
      if (refit.status != LimbStatus::kOk) break;
      inliers = std::move(next);
      fit = refit;
    }
  }
  out.n_inliers = static_cast<int>(inliers.size());
  if (fit.status != LimbStatus::kOk) {
    out.status = fit.status;
    return out;
  }
  if (out.n_inliers < options.min_inliers) {
    out.status = LimbStatus::kTooFewPoints;
    return out;
  }
  if (!RadiusInBounds(fit.circle, options)) {
    out.status = LimbStatus::kDegenerate;
    return out;
  }
  out.circle = fit.circle;
  out.rms_px = fit.rms_px;
  out.inlier_indices.reserve(inliers.size());
  for (int i : inliers) out.inlier_indices.push_back(source[i]);
  out.status = LimbStatus::kOk;
  return out;
}

}  // namespace limbnav
