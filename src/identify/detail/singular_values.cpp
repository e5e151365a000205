#include "identify/detail/singular_values.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace kincal::detail {
namespace {

// sqrt(a^2 + b^2): the magnitudes here are far from overflow, and std::hypot costs several
// times more.
double radius(double a, double b) { return std::sqrt(a * a + b * b); }

// Householder reflector (I - beta v v^T) x = alpha e_1 for x = v on entry: v becomes the
// reflector with v_0 = x_0 - alpha. Returns alpha; beta = 0 when x is zero.
double reflector(double* v, Eigen::Index length, double* beta) {
  double norm_squared = 0.0;
  for (Eigen::Index i = 0; i < length; ++i) norm_squared += v[i] * v[i];
  if (norm_squared == 0.0) {
    *beta = 0.0;
    return 0.0;
  }
  const double norm = std::sqrt(norm_squared);
  const double alpha = v[0] > 0.0 ? -norm : norm;
  v[0] -= alpha;
  *beta = 1.0 / (-alpha * v[0]);
  return alpha;
}

}  // namespace

void bidiagonalSingularValues(Eigen::VectorXd& d, Eigen::VectorXd& e) {
  // Golub-Kahan-Reinsch implicit-shift QR on the bidiagonal (the classic Golub-Reinsch
  // iteration), values only. super[i] is B(i - 1, i); super[0] = 0.
  const Eigen::Index n = d.size();
  if (n == 0) return;
  Eigen::VectorXd super = Eigen::VectorXd::Zero(n);
  for (Eigen::Index i = 1; i < n; ++i) super[i] = e[i - 1];
  double* w = d.data();
  double* rv = super.data();
  double norm = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) norm = std::max(norm, std::abs(w[i]) + std::abs(rv[i]));
  const double negligible = std::numeric_limits<double>::epsilon() * norm;
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    for (int iteration = 0; iteration < 100; ++iteration) {
      // Find the block l..k that no negligible superdiagonal splits.
      bool cancel = true;
      Eigen::Index l = k;
      for (; l >= 0; --l) {
        if (l == 0 || std::abs(rv[l]) <= negligible) {
          cancel = false;
          break;
        }
        if (std::abs(w[l - 1]) <= negligible) break;
      }
      if (cancel) {
        // w[l - 1] is zero: rotate rv[l] away so that the block splits.
        double c = 0.0, s = 1.0;
        for (Eigen::Index i = l; i <= k; ++i) {
          const double f = s * rv[i];
          rv[i] = c * rv[i];
          if (std::abs(f) <= negligible) break;
          const double g = w[i];
          const double h = radius(f, g);
          w[i] = h;
          c = g / h;
          s = -f / h;
        }
      }
      double z = w[k];
      if (l == k) {
        w[k] = std::abs(z);
        break;
      }
      // Wilkinson-type shift from the trailing 2x2 of B^T B, then one implicit QR sweep.
      double x = w[l];
      double y = w[k - 1];
      double g = rv[k - 1];
      double h = rv[k];
      double f = ((y - z) * (y + z) + (g - h) * (g + h)) / (2.0 * h * y);
      g = radius(f, 1.0);
      f = ((x - z) * (x + z) + h * ((y / (f + std::copysign(g, f))) - h)) / x;
      double c = 1.0, s = 1.0;
      for (Eigen::Index j = l; j < k; ++j) {
        const Eigen::Index i = j + 1;
        g = rv[i];
        y = w[i];
        h = s * g;
        g = c * g;
        z = radius(f, h);
        rv[j] = z;
        c = f / z;
        s = h / z;
        f = x * c + g * s;
        g = g * c - x * s;
        h = y * s;
        y *= c;
        z = radius(f, h);
        w[j] = z;
        if (z != 0.0) {
          c = f / z;
          s = h / z;
        }
        f = c * g + s * y;
        x = c * y - s * g;
      }
      rv[l] = 0.0;
      rv[k] = f;
      w[k] = x;
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) w[i] = std::abs(w[i]);
  std::sort(w, w + n, std::greater<double>());
}

Eigen::VectorXd singularValues(const Eigen::MatrixXd& A_in) {
  // Work on a tall copy: the singular values of A and A^T are the same.
  Eigen::MatrixXd A = A_in.rows() >= A_in.cols() ? A_in : Eigen::MatrixXd(A_in.transpose());
  const Eigen::Index m = A.rows();
  const Eigen::Index n = A.cols();
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(std::max<Eigen::Index>(n - 1, 0));
  if (n == 0) return d;
  Eigen::VectorXd v(m), u(n), w(std::max(m, n));
  for (Eigen::Index j = 0; j < n; ++j) {
    // Left reflector: zero column j below the diagonal.
    const Eigen::Index rows = m - j;
    for (Eigen::Index i = 0; i < rows; ++i) v[i] = A(j + i, j);
    double beta = 0.0;
    d[j] = reflector(v.data(), rows, &beta);
    if (beta != 0.0) {
      for (Eigen::Index c = j + 1; c < n; ++c) {
        double* column = &A(j, c);
        double dot = 0.0;
        for (Eigen::Index i = 0; i < rows; ++i) dot += v[i] * column[i];
        dot *= beta;
        for (Eigen::Index i = 0; i < rows; ++i) column[i] -= dot * v[i];
      }
    }
    if (j + 1 >= n) break;
    // Right reflector: zero row j right of the superdiagonal.
    const Eigen::Index cols = n - j - 1;
    for (Eigen::Index c = 0; c < cols; ++c) u[c] = A(j, j + 1 + c);
    if (cols == 1) {
      e[j] = u[0];
      continue;
    }
    e[j] = reflector(u.data(), cols, &beta);
    if (beta == 0.0) continue;
    const Eigen::Index below = m - j - 1;
    w.head(below).setZero();
    for (Eigen::Index c = 0; c < cols; ++c) {
      const double* column = &A(j + 1, j + 1 + c);
      const double uc = u[c];
      for (Eigen::Index i = 0; i < below; ++i) w[i] += column[i] * uc;
    }
    for (Eigen::Index c = 0; c < cols; ++c) {
      double* column = &A(j + 1, j + 1 + c);
      const double factor = beta * u[c];
      for (Eigen::Index i = 0; i < below; ++i) column[i] -= factor * w[i];
    }
  }
  bidiagonalSingularValues(d, e);
  return d;
}

}  // namespace kincal::detail
