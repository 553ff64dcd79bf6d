// The covariance of a few "global" parameter blocks of a Ceres problem
// with all its other free blocks (the "nuisance", e.g. the batch's
// per-frame attitude errors) marginalised. With H = J^T J (J the Jacobian
// at the current point in the blocks' tangent spaces, the robust loss
// applied as ceres::Covariance does) partitioned into global (g) and
// nuisance (n) parts, the globals' covariance is the inverse of the Schur
// complement
//   S = H_gg - H_gn H_nn^-1 H_ng
// (the marginal of a Gaussian in information form; Triggs et al.,
// "Bundle adjustment - a modern synthesis", 2000, sec. 6.1). H_nn is
// factored by a sparse LDL^T, S (the size of the globals) inverted by its
// eigen-decomposition at unit diagonal. For the batch's full arc (56
// globals, 5,190 nuisance entries, 121,197 residuals) this takes a
// fraction of the time of ceres::Covariance's sparse QR of the whole
// Jacobian, and gives the same blocks (marginal_covariance_test.cc).
#ifndef LIMBNAV_BATCH_MARGINAL_COVARIANCE_H_
#define LIMBNAV_BATCH_MARGINAL_COVARIANCE_H_

#include <ceres/problem.h>

#include <Eigen/Core>
#include <map>
#include <vector>

namespace limbnav {
namespace internal {

class MarginalCovariance {
 public:
  // Below this reciprocal condition number of S at unit diagonal the
  // globals are not determined (Compute returns false); the value of
  // ceres::Covariance::Options::min_reciprocal_condition_number.
  static constexpr double kMinReciprocalCondition = 1e-14;

  // The globals: free blocks of the problem; every other free block is
  // nuisance. False if the Jacobian cannot be evaluated, H_nn is not
  // positive definite or S is rank deficient.
  bool Compute(const std::vector<const double*>& globals,
               int threads,
               ceres::Problem* problem);

  // Row-major block of the covariance of two global blocks in their
  // tangent spaces (for a block without a manifold also the ambient one).
  void GetCovarianceBlockInTangentSpace(const double* a,
                                        const double* b,
                                        double* block) const;

 private:
  std::map<const double*, int> offset_;
  std::map<const double*, int> size_;
  Eigen::MatrixXd covariance_;
};

}  // namespace internal
}  // namespace limbnav

#endif  // LIMBNAV_BATCH_MARGINAL_COVARIANCE_H_
