#include "identify/detail/lapack_singular_values.hpp"

#include <lapacke.h>

#include <algorithm>
#include <limits>

namespace kincal::detail {

Eigen::VectorXd lapackSingularValues(const Eigen::MatrixXd& A) {
  const Eigen::Index count = std::min(A.rows(), A.cols());
  if (count == 0) return Eigen::VectorXd(0);
  Eigen::MatrixXd work = A;  // dgesvd overwrites its input
  const auto m = static_cast<lapack_int>(A.rows());
  const auto n = static_cast<lapack_int>(A.cols());
  Eigen::VectorXd s(count);
  Eigen::VectorXd superb(std::max<Eigen::Index>(1, count - 1));
  const lapack_int info = LAPACKE_dgesvd(LAPACK_COL_MAJOR, 'N', 'N', m, n, work.data(), m,
                                         s.data(), nullptr, 1, nullptr, 1, superb.data());
  if (info != 0) s.setConstant(std::numeric_limits<double>::quiet_NaN());
  return s;
}

bool lapackSingularValuesAndVectors(const Eigen::MatrixXd& A, Eigen::VectorXd* s,
                                    Eigen::MatrixXd* V) {
  const Eigen::Index count = std::min(A.rows(), A.cols());
  s->resize(count);
  V->setIdentity(A.cols(), A.cols());
  if (count == 0) return true;
  Eigen::MatrixXd work = A;  // dgesdd overwrites its input
  const auto m = static_cast<lapack_int>(A.rows());
  const auto n = static_cast<lapack_int>(A.cols());
  Eigen::MatrixXd VT(A.cols(), A.cols());
  lapack_int info = 0;
  if (m >= n) {
    // 'O': U overwrites the input, the whole V^T (n x n) is returned.
    info = LAPACKE_dgesdd(LAPACK_COL_MAJOR, 'O', m, n, work.data(), m, s->data(), nullptr, 1,
                          VT.data(), n);
  } else {
    // Fewer rows than columns: the full V, whose last columns span part of the null space.
    Eigen::MatrixXd U(A.rows(), A.rows());
    info = LAPACKE_dgesdd(LAPACK_COL_MAJOR, 'A', m, n, work.data(), m, s->data(), U.data(), m,
                          VT.data(), n);
  }
  if (info != 0) return false;
  *V = VT.transpose();
  return true;
}

}  // namespace kincal::detail
