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

}  // namespace kincal::detail
