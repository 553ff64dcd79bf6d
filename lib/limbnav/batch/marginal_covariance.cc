#include "limbnav/batch/marginal_covariance.h"

#include <ceres/crs_matrix.h>
#include <glog/logging.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <utility>

namespace limbnav {
namespace internal {

bool MarginalCovariance::Compute(const std::vector<const double*>& globals,
                                 const std::vector<const double*>& nuisance,
                                 int threads,
                                 ceres::Problem* problem) {
  {
    std::vector<double*> all;
    problem->GetParameterBlocks(&all);
    int free_blocks = 0;
    for (double* b : all) {
      if (!problem->IsParameterBlockConstant(b)) ++free_blocks;
    }
    CHECK_EQ(free_blocks, static_cast<int>(globals.size() + nuisance.size()))
        << "MarginalCovariance: globals and nuisance must be every free "
           "parameter block";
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

  // H_gg from the rows' global parts (dense), H_ng and H_nn row by row.
  Eigen::MatrixXd J_g = Eigen::MatrixXd::Zero(J.num_rows, dim_g);
  Eigen::MatrixXd H_ng = Eigen::MatrixXd::Zero(dim_n, dim_g);
  std::vector<Eigen::Triplet<double>> triplets;
  std::vector<std::pair<int, double>> row_n;
  for (int row = 0; row < J.num_rows; ++row) {
    row_n.clear();
    for (int i = J.rows[row]; i < J.rows[row + 1]; ++i) {
      const int col = J.cols[i];
      if (col < dim_g) {
        J_g(row, col) = J.values[i];
      } else {
        row_n.emplace_back(col - dim_g, J.values[i]);
      }
    }
    for (const auto& [col, value] : row_n) {
      for (int i = J.rows[row]; i < J.rows[row + 1]; ++i) {
        if (J.cols[i] < dim_g) H_ng(col, J.cols[i]) += value * J.values[i];
      }
      for (const auto& [col2, value2] : row_n) {
        if (col2 <= col) triplets.emplace_back(col, col2, value * value2);
      }
    }
  }
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(dim_g, dim_g);
  S.selfadjointView<Eigen::Lower>().rankUpdate(J_g.transpose());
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
