// kincal (private): singular values by LAPACK, as the identifiability analysis needs them:
// alone, by dgesvd (Householder bidiagonalization, then the square-root-free dqds iteration on
// the bidiagonal), or with the right singular vectors, by dgesdd (divide and conquer).
//
//   Eigen::VectorXd s = detail::lapackSingularValues(A);   // descending, min(rows, cols) values
#pragma once

#include <Eigen/Core>

namespace kincal::detail {

/// Singular values of `A` (any shape), in descending order; min(rows, cols) of them. NaN when
/// LAPACK cannot compute them (an entry of `A` that is not finite).
Eigen::VectorXd lapackSingularValues(const Eigen::MatrixXd& A);

/// Singular values of `A` (descending, min(rows, cols) of them) and the full matrix of right
/// singular vectors V (cols x cols), by LAPACK's divide-and-conquer dgesdd. False when LAPACK
/// cannot compute them.
bool lapackSingularValuesAndVectors(const Eigen::MatrixXd& A, Eigen::VectorXd* s,
                                    Eigen::MatrixXd* V);

}  // namespace kincal::detail
