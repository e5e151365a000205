// kincal (private): singular values alone, by LAPACK's dgesvd (Householder bidiagonalization,
// then the square-root-free dqds iteration on the bidiagonal), as the identifiability analysis
// needs them.
//
//   Eigen::VectorXd s = detail::lapackSingularValues(A);   // descending, min(rows, cols) values
#pragma once

#include <Eigen/Core>

namespace kincal::detail {

/// Singular values of `A` (any shape), in descending order; min(rows, cols) of them. NaN when
/// LAPACK cannot compute them (an entry of `A` that is not finite).
Eigen::VectorXd lapackSingularValues(const Eigen::MatrixXd& A);

}  // namespace kincal::detail
