// kincal (private): singular values alone, for the small dense matrices of the identifiability
// analysis.
//
//   Eigen::VectorXd s = detail::singularValues(A);   // descending, min(rows, cols) values
//
// Householder bidiagonalization, then Golub-Kahan implicit-shift QR on the bidiagonal without
// accumulating U or V. The values have the absolute accuracy of any backward-stable SVD (a few
// eps * S_1), like Eigen's JacobiSVD, at a fraction of its cost when no vectors are wanted.
#pragma once

#include <Eigen/Core>

namespace kincal::detail {

/// Singular values of `A` (any shape), in descending order; min(rows, cols) of them.
Eigen::VectorXd singularValues(const Eigen::MatrixXd& A);

/// Singular values of the bidiagonal matrix with diagonal `d` and superdiagonal `e`
/// (e[i] = B(i, i + 1), size d.size() - 1), overwriting `d` (descending) and destroying `e`.
void bidiagonalSingularValues(Eigen::VectorXd& d, Eigen::VectorXd& e);

}  // namespace kincal::detail
