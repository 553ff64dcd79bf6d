#include "limbnav/batch/marginal_covariance.h"

#include <ceres/crs_matrix.h>
#include <glog/logging.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <utility>

namespace limbnav {
namespace internal {

bool MarginalCovariance::Compute(const std::vector<const double*>& globals,
                                 int threads,
                                 ceres::Problem* problem) {
  // The nuisance: every other free block, in the problem's order.
  std::vector<const double*> nuisance;
  {
    std::vector<double*> all;
    problem->GetParameterBlocks(&all);
    for (double* b : all) {
      if (problem->IsParameterBlockConstant(b)) continue;
      if (std::find(globals.begin(), globals.end(), b) != globals.end()) {
        continue;
      }
      nuisance.push_back(b);
    }
  }
  offset_.clear();
  size_.clear();
  ceres::Problem::EvaluateOptions evaluate;
  int dim_g = 0;
  for (const double* b : globals) {
    offset_[b] = dim_g;
    const int size = problem->ParameterBlockTangentSize(b);
    size_[b] = size;
    dim_g += size;
    evaluate.parameter_blocks.push_back(const_cast<double*>(b));
  }
  int dim_n = 0;
  for (const double* b : nuisance) {
    dim_n += problem->ParameterBlockTangentSize(b);
    evaluate.parameter_blocks.push_back(const_cast<double*>(b));
  }
  evaluate.apply_loss_function = true;
  evaluate.num_threads = threads;
  ceres::CRSMatrix J;
  if (!problem->Evaluate(evaluate, nullptr, nullptr, nullptr, &J)) {
    return false;
  }
  CHECK_EQ(J.num_cols, dim_g + dim_n);

  // S starts as H_gg. Consecutive rows with the same nuisance columns (a
  // frame's points) are gathered into a run and accumulated by dense
  // products: H_gg += G^T G, H_ng += N^T G, H_nn += N^T N.
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(dim_g, dim_g);
  Eigen::MatrixXd H_ng = Eigen::MatrixXd::Zero(dim_n, dim_g);
  std::vector<Eigen::Triplet<double>> triplets;
  constexpr int kMaxRun = 256;
  Eigen::MatrixXd G(kMaxRun, dim_g);
  Eigen::MatrixXd N(kMaxRun, 8);
  std::vector<int> run_cols, row_cols;
  std::vector<double> row_values;
  int run_rows = 0;
  auto flush = [&]() {
    if (run_rows == 0) return;
    const auto G_run = G.topRows(run_rows);
    S.selfadjointView<Eigen::Lower>().rankUpdate(G_run.transpose());
    const int m = static_cast<int>(run_cols.size());
    if (m > 0) {
      const auto N_run = N.topLeftCorner(run_rows, m);
      const Eigen::MatrixXd NG = N_run.transpose() * G_run;
      const Eigen::MatrixXd NN = N_run.transpose() * N_run;
      for (int a = 0; a < m; ++a) {
        H_ng.row(run_cols[a]) += NG.row(a);
        for (int b = 0; b < m; ++b) {
          if (run_cols[b] <= run_cols[a]) {
            triplets.emplace_back(run_cols[a], run_cols[b], NN(a, b));
          }
        }
      }
    }
    run_rows = 0;
  };
  for (int row = 0; row < J.num_rows; ++row) {
    row_cols.clear();
    row_values.clear();
    for (int i = J.rows[row]; i < J.rows[row + 1]; ++i) {
      if (J.cols[i] >= dim_g) {
        row_cols.push_back(J.cols[i] - dim_g);
        row_values.push_back(J.values[i]);
      }
    }
    if (row_cols != run_cols || run_rows == kMaxRun) {
      flush();
      run_cols = row_cols;
      if (static_cast<int>(run_cols.size()) > N.cols()) {
        N.resize(kMaxRun, static_cast<Eigen::Index>(run_cols.size()));
      }
    }
    G.row(run_rows).setZero();
    for (int i = J.rows[row]; i < J.rows[row + 1]; ++i) {
      if (J.cols[i] < dim_g) G(run_rows, J.cols[i]) = J.values[i];
    }
    for (size_t a = 0; a < row_values.size(); ++a) {
      N(run_rows, static_cast<Eigen::Index>(a)) = row_values[a];
    }
    ++run_rows;
  }
  flush();
  if (dim_n > 0) {
    Eigen::SparseMatrix<double> H_nn(dim_n, dim_n);
    H_nn.setFromTriplets(triplets.begin(), triplets.end());
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt(
        H_nn);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0.0)) {
      return false;
    }
    const Eigen::MatrixXd Y = ldlt.solve(H_ng);
    S.triangularView<Eigen::Lower>() -= H_ng.transpose() * Y;
  }
  S = S.selfadjointView<Eigen::Lower>();

  // S^-1 by eigen-decomposition at unit diagonal.
  const Eigen::VectorXd diagonal = S.diagonal();
  if (dim_g == 0 || !(diagonal.minCoeff() > 0.0)) return false;
  const Eigen::VectorXd scale = diagonal.cwiseSqrt().cwiseInverse();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(
      scale.asDiagonal() * S * scale.asDiagonal());
  if (eigen.info() != Eigen::Success) return false;
  const Eigen::VectorXd& lambda = eigen.eigenvalues();
  if (!(lambda.minCoeff() >= kMinReciprocalCondition * lambda.maxCoeff())) {
    return false;
  }
  covariance_ = scale.asDiagonal() * eigen.eigenvectors() *
                lambda.cwiseInverse().asDiagonal() *
                eigen.eigenvectors().transpose() * scale.asDiagonal();
  return true;
}

void MarginalCovariance::GetCovarianceBlockInTangentSpace(const double* a,
                                                          const double* b,
                                                          double* block) const {
  const int oa = offset_.at(a), ob = offset_.at(b);
  const int na = size_.at(a), nb = size_.at(b);
  for (int i = 0; i < na; ++i) {
    for (int j = 0; j < nb; ++j) {
      block[i * nb + j] = covariance_(oa + i, ob + j);
    }
  }
}

}  // namespace internal
}  // namespace limbnav
