#include "limbnav/batch/marginal_covariance.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/covariance.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <random>
#include <vector>

namespace limbnav {
namespace internal {
namespace {

// A measurement of a "frame": nonlinear in the globals g (3), q (a
// quaternion) and h (2, one entry fixed by a SubsetManifold) and in the
// frame's nuisance w (3) and m (2), with random coefficients.
struct FrameMeasurement {
  Eigen::Vector3d v;
  Eigen::Vector2d target;
  template <typename T>
  bool operator()(const T* g,
                  const T* q_xyzw,
                  const T* h,
                  const T* w,
                  const T* m,
                  T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(q_xyzw);
    const Eigen::Matrix<T, 3, 1> p = q * v.cast<T>();
    r[0] = g[0] * v.x() + T(0.3) * g[1] * g[1] + p.y() + h[0] * v.z() + w[0] +
           w[1] * v.y() + m[0] * v.x() - T(target.x());
    r[1] = g[2] * p.z() + sin(g[1]) + h[1] * v.x() + w[2] * v.z() + m[1] +
           T(0.5) * w[0] * m[1] - T(target.y());
    return true;
  }
};

// Chains the nuisance m from frame to frame, as the batch's Gauss-Markov
// steps do.
struct Chain {
  template <typename T>
  bool operator()(const T* m0, const T* m1, T* r) const {
    r[0] = T(3.0) * (m1[0] - T(0.9) * m0[0]);
    r[1] = T(3.0) * (m1[1] - T(0.9) * m0[1]);
    return true;
  }
};

struct Prior3 {
  template <typename T>
  bool operator()(const T* w, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = T(2.0) * w[i];
    return true;
  }
};

// An extra global that enters only through g[0] + z: then g[0] and z are
// not separately determined.
struct WithDegenerate {
  FrameMeasurement f;
  template <typename T>
  bool operator()(const T* g,
                  const T* z,
                  const T* q,
                  const T* h,
                  const T* w,
                  const T* m,
                  T* r) const {
    const T shifted[3] = {g[0] + z[0], g[1], g[2]};
    return f(shifted, q, h, w, m, r);
  }
};

struct Blocks {
  std::array<double, 3> g = {0.4, -0.2, 1.1};
  std::array<double, 4> q;
  std::array<double, 2> h = {0.7, 0.05};
  std::array<double, 1> z = {0.0};
  std::vector<std::array<double, 3>> w;
  std::vector<std::array<double, 2>> m;
};

// Frames of points with random geometry; Huber loss on the points so that
// the loss's correction of the Jacobian is exercised.
void Build(int frames,
           bool degenerate,
           Blocks* b,
           ceres::Problem* problem,
           std::vector<const double*>* nuisance) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  const Eigen::Quaterniond q0 = Eigen::Quaterniond(
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, -1, 2).normalized()));
  b->q = {q0.x(), q0.y(), q0.z(), q0.w()};
  b->w.resize(frames);
  b->m.resize(frames);
  for (int k = 0; k < frames; ++k) {
    for (double& x : b->w[k]) x = 0.1 * normal(rng);
    for (double& x : b->m[k]) x = 0.1 * normal(rng);
  }
  problem->AddParameterBlock(
      b->q.data(), 4, new ceres::EigenQuaternionManifold);
  problem->AddParameterBlock(b->h.data(), 2, new ceres::SubsetManifold(2, {1}));
  for (int k = 0; k < frames; ++k) {
    for (int i = 0; i < 6; ++i) {
      FrameMeasurement f;
      f.v = Eigen::Vector3d(normal(rng), normal(rng), 1.0 + 0.2 * normal(rng));
      f.target = Eigen::Vector2d(normal(rng), normal(rng));  // off: Huber acts
      if (degenerate) {
        problem->AddResidualBlock(
            new ceres::
                AutoDiffCostFunction<WithDegenerate, 2, 3, 1, 4, 2, 3, 2>(
                    new WithDegenerate{f}),
            new ceres::HuberLoss(1.0),
            b->g.data(),
            b->z.data(),
            b->q.data(),
            b->h.data(),
            b->w[k].data(),
            b->m[k].data());
      } else {
        problem->AddResidualBlock(
            new ceres::AutoDiffCostFunction<FrameMeasurement, 2, 3, 4, 2, 3, 2>(
                new FrameMeasurement(f)),
            new ceres::HuberLoss(1.0),
            b->g.data(),
            b->q.data(),
            b->h.data(),
            b->w[k].data(),
            b->m[k].data());
      }
    }
    problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<Prior3, 3, 3>(new Prior3),
        nullptr,
        b->w[k].data());
    if (k > 0) {
      problem->AddResidualBlock(
          new ceres::AutoDiffCostFunction<Chain, 2, 2, 2>(new Chain),
          nullptr,
          b->m[k - 1].data(),
          b->m[k].data());
    }
    nuisance->push_back(b->w[k].data());
    nuisance->push_back(b->m[k].data());
  }
}

TEST(MarginalCovariance, EqualsCeresSparseQrCovariance) {
  Blocks b;
  ceres::Problem problem;
  std::vector<const double*> nuisance;
  Build(40, false, &b, &problem, &nuisance);
  const std::vector<const double*> globals = {
      b.g.data(), b.q.data(), b.h.data()};
  const int tangent[3] = {3, 3, 1};

  MarginalCovariance marginal;
  ASSERT_TRUE(marginal.Compute(globals, 1, &problem));

  ceres::Covariance::Options options;
  options.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance qr(options);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (int i = 0; i < 3; ++i) {
    for (int j = i; j < 3; ++j) pairs.emplace_back(globals[i], globals[j]);
  }
  ASSERT_TRUE(qr.Compute(pairs, &problem));
  int compared = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = i; j < 3; ++j) {
      std::vector<double> ours(tangent[i] * tangent[j]);
      std::vector<double> theirs(tangent[i] * tangent[j]);
      marginal.GetCovarianceBlockInTangentSpace(
          globals[i], globals[j], ours.data());
      ASSERT_TRUE(qr.GetCovarianceBlockInTangentSpace(
          globals[i], globals[j], theirs.data()));
      for (size_t e = 0; e < ours.size(); ++e) {
        EXPECT_NEAR(ours[e], theirs[e], 1e-9 * (1e-3 + std::abs(theirs[e])))
            << "blocks " << i << ", " << j << " entry " << e;
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 9 + 9 + 3 + 9 + 3 + 1);
}

TEST(MarginalCovariance, RankDeficientGlobalsAreRefused) {
  Blocks b;
  ceres::Problem problem;
  std::vector<const double*> nuisance;
  Build(20, true, &b, &problem, &nuisance);
  MarginalCovariance marginal;
  EXPECT_FALSE(marginal.Compute(
      {b.g.data(), b.z.data(), b.q.data(), b.h.data()}, 1, &problem));
}

}  // namespace
}  // namespace internal
}  // namespace limbnav
