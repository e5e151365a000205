#include "kincal/identify/identifiability.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "identify/detail/lapack_singular_values.hpp"
#include "kincal/input_error.hpp"

namespace kincal {
namespace {

// How the elimination loop works, and why it is fast.
//
// Every matrix of the loop is a set of columns of the scaled candidate Jacobian A = J_c S. With
// A = Q R (Q orthonormal, R square) the columns of A and of R have the same singular values,
// right singular vectors and least-squares fits, so the loop works on R: 30 x 30 instead of
// 90 x 30 for the paper's problem, and as small for 10,000 poses.
//
// Removals come in two phases.
//  - Exact redundancies (singular values at most rank_tolerance * S_1: zero but for rounding).
//    Their singular vectors span a null space; when it has several dimensions the "right
//    singular vector of the smallest singular value" is any unit vector of it, picked by
//    rounding. kincal takes the one with the largest single component: with N an orthonormal
//    basis of the null space, the parameter j with the largest row norm |N_j| (ties to the
//    earliest in the chain) and the vector N N_j^T / |N_j|. For a one-dimensional null space
//    this is the paper's rule exactly. Removing j leaves the null space of the others, {x in
//    span N : x_j = 0}, one dimension smaller: no new SVD is needed, only S_1 and the smallest
//    singular value of the smaller set, for the reported condition numbers.
//  - Then, while k(J) is above the threshold, the paper's rule on a full SVD of the set.

constexpr double kInfinity = std::numeric_limits<double>::infinity();

double conditionOf(double largest, double smallest, Eigen::Index columns) {
  if (largest == 0.0) return columns == 0 ? 0.0 : kInfinity;
  return smallest > 0.0 ? largest / smallest : kInfinity;
}

// The columns `columns` of `A`.
Eigen::MatrixXd columnsOf(const Eigen::MatrixXd& A, const std::vector<int>& columns) {
  Eigen::MatrixXd out(A.rows(), static_cast<Eigen::Index>(columns.size()));
  for (size_t c = 0; c < columns.size(); ++c)
    out.col(static_cast<Eigen::Index>(c)) = A.col(columns[c]);
  return out;
}

// Singular values of `A`, descending, padded with zeros to its number of columns (a matrix with
// fewer rows than columns has that many zero singular values more).
Eigen::VectorXd paddedSingularValues(const Eigen::MatrixXd& A) {
  Eigen::VectorXd s = Eigen::VectorXd::Zero(A.cols());
  const Eigen::VectorXd values = detail::lapackSingularValues(A);
  s.head(values.size()) = values;
  return s;
}

struct Decomposition {
  Eigen::VectorXd singular_values;    // descending, padded with zeros to the number of columns
  Eigen::VectorXd weakest_direction;  // right singular vector of the smallest singular value
  double condition = 0.0;
};

// Full SVD of `A`: with fewer rows than columns the last column of the full V spans part of the
// null space.
Decomposition decompose(const Eigen::MatrixXd& A) {
  Decomposition d;
  d.singular_values = Eigen::VectorXd::Zero(A.cols());
  Eigen::VectorXd values;
  Eigen::MatrixXd V;
  if (detail::lapackSingularValuesAndVectors(A, &values, &V)) {
    d.singular_values.head(values.size()) = values;
    d.weakest_direction = V.col(A.cols() - 1);
  } else {  // LAPACK refused (an entry not finite): Eigen's Jacobi SVD says what it can
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
    d.singular_values.head(svd.singularValues().size()) = svd.singularValues();
    d.weakest_direction = svd.matrixV().col(A.cols() - 1);
  }
  d.condition =
      conditionOf(d.singular_values.size() > 0 ? d.singular_values[0] : 0.0,
                  d.singular_values.size() > 0 ? d.singular_values[A.cols() - 1] : 0.0, A.cols());
  return d;
}

// An orthonormal basis (columns) of the numerical null space of `A`, of dimension `nullity`:
// from a column-pivoted QR, A P = Q [R11 R12; 0 R22], as P [-R11^-1 R12; I], orthonormalized.
// When that basis does not annihilate A to within `tolerance` (pivoted QR failed to reveal the
// rank), the last right singular vectors of a full SVD instead.
Eigen::MatrixXd nullSpace(const Eigen::MatrixXd& A, Eigen::Index nullity, double tolerance) {
  const Eigen::Index k = A.cols();
  const Eigen::Index rank = k - nullity;
  Eigen::MatrixXd basis(k, nullity);
  if (rank <= A.rows()) {
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
    const Eigen::MatrixXd R =
        qr.matrixQR().topRows(std::min(A.rows(), k)).triangularView<Eigen::Upper>();
    Eigen::MatrixXd Z(k, nullity);
    Z.topRows(rank) = -R.topLeftCorner(rank, rank)
                           .triangularView<Eigen::Upper>()
                           .solve(R.block(0, rank, rank, nullity));
    Z.bottomRows(nullity).setIdentity();
    const Eigen::MatrixXd PZ = qr.colsPermutation() * Z;
    Eigen::HouseholderQR<Eigen::MatrixXd> orthonormal(PZ);
    basis = orthonormal.householderQ() * Eigen::MatrixXd::Identity(k, nullity);
    if (basis.allFinite() && (A * basis).norm() <= tolerance) return basis;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  return svd.matrixV().rightCols(nullity);
}

// Largest eigenvalue of the symmetric tridiagonal matrix with diagonal alpha[0..n) and
// off-diagonal beta[0..n-1), within [lower, upper]: bisection on Sturm counts (the number of
// negative pivots of T - x I is the number of eigenvalues below x) to `tolerance` relative.
double largestTridiagonalEigenvalue(const double* alpha, const double* beta, Eigen::Index n,
                                    double lower, double upper, double tolerance) {
  const double tiny = std::numeric_limits<double>::min();
  lower = std::min(lower, upper);
  for (int iteration = 0; iteration < 200 && upper - lower > tolerance * std::abs(upper);
       ++iteration) {
    const double x = 0.5 * (lower + upper);
    Eigen::Index below = 0;
    double pivot = 1.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      pivot = alpha[i] - x - (i > 0 ? beta[i - 1] * beta[i - 1] / pivot : 0.0);
      if (pivot == 0.0) pivot = -tiny;
      if (pivot < 0.0) ++below;
    }
    if (below == n) {
      upper = x;
    } else {
      lower = x;
    }
  }
  return 0.5 * (lower + upper);
}

// Eigenvector of the same tridiagonal matrix for its largest eigenvalue `theta`: one step of
// inverse iteration with the shift just above theta, where T - shift I is negative definite
// and its LDL^T factorization stable.
Eigen::VectorXd topTridiagonalEigenvector(const double* alpha, const double* beta, Eigen::Index n,
                                          double theta) {
  const double shift = theta + 1e-10 * std::max(std::abs(theta), 1e-300);
  Eigen::VectorXd d(n), y = Eigen::VectorXd::Ones(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    d[i] = alpha[i] - shift - (i > 0 ? beta[i - 1] * beta[i - 1] / d[i - 1] : 0.0);
    if (d[i] == 0.0) d[i] = -std::numeric_limits<double>::min();
  }
  for (int pass = 0; pass < 2; ++pass) {
    // Solve L D L^T x = y, L unit lower bidiagonal with l_i = beta_i / d_i.
    for (Eigen::Index i = 1; i < n; ++i) y[i] -= beta[i - 1] / d[i - 1] * y[i - 1];
    for (Eigen::Index i = 0; i < n; ++i) y[i] /= d[i];
    for (Eigen::Index i = n - 2; i >= 0; --i) y[i] -= beta[i] / d[i] * y[i + 1];
    y /= y.norm();
  }
  return y;
}

// Largest eigenvalue of the symmetric positive semidefinite `G` (lower triangle), by Lanczos
// with full reorthogonalization started from `x` (the previous set's top eigenvector); `x`
// returns the top Ritz vector. The top Ritz value grows monotonically to the eigenvalue; it
// stops when a step adds less than 1e-10 of it, or after dim(G) steps, when it is exact. It
// serves the condition numbers of the sets between exact removals, whose smallest singular
// value is rounding noise: ten digits of S_1 are more than they carry.
double largestEigenvalue(const Eigen::MatrixXd& G, Eigen::VectorXd& x) {
  const Eigen::Index k = G.rows();
  if (k == 0) return 0.0;
  if (k == 1) {
    x = Eigen::VectorXd::Ones(1);
    return G(0, 0);
  }
  Eigen::MatrixXd Q(k, k);
  Eigen::VectorXd alpha(k), beta(k), w(k), h(k);
  double start = x.size() == k ? x.norm() : 0.0;
  if (!(start > 0.0) || !std::isfinite(start)) {
    x = Eigen::VectorXd::Ones(k);
    start = x.norm();
  }
  Q.col(0) = x / start;
  double theta = 0.0;
  Eigen::Index steps = k;
  for (Eigen::Index j = 0; j < k; ++j) {
    w.noalias() = G.selfadjointView<Eigen::Lower>() * Q.col(j);
    alpha[j] = Q.col(j).dot(w);
    for (int pass = 0; pass < 2; ++pass) {
      h.head(j + 1).noalias() = Q.leftCols(j + 1).transpose() * w;
      w.noalias() -= Q.leftCols(j + 1) * h.head(j + 1);
    }
    beta[j] = w.norm();
    const double previous = theta;
    if (j == 0) {
      theta = alpha[0];
    } else {
      // Ritz values interlace, so the new top one lies in [previous, max(previous, alpha_j) +
      // |beta_(j-1)|] (Weyl).
      theta =
          largestTridiagonalEigenvalue(alpha.data(), beta.data(), j + 1, previous,
                                       std::max(previous, alpha[j]) + std::abs(beta[j - 1]), 1e-12);
    }
    if (j + 1 == k || beta[j] <= 1e-14 * std::abs(theta) ||
        (j > 0 && theta - previous <= 1e-10 * std::abs(theta))) {
      steps = j + 1;
      break;
    }
    Q.col(j + 1) = w / beta[j];
  }
  x = Q.leftCols(steps) * topTridiagonalEigenvector(alpha.data(), beta.data(), steps, theta);
  return theta;
}

// The compact Gram matrix G[positions, positions] (lower triangle) of the full Gram G.
Eigen::MatrixXd gramOf(const Eigen::MatrixXd& G, const std::vector<int>& positions) {
  const Eigen::Index k = static_cast<Eigen::Index>(positions.size());
  Eigen::MatrixXd out(k, k);
  for (Eigen::Index j = 0; j < k; ++j) {
    for (Eigen::Index i = j; i < k; ++i) {
      out(i, j) = G(positions[static_cast<size_t>(i)], positions[static_cast<size_t>(j)]);
    }
  }
  return out;
}

// "%.*g", as an ostream with that precision writes a double.
std::string number(double value, int precision) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*g", precision, value);
  return text;
}

std::string formatRatio(double ratio, const char* unit_of, const char* unit_per) {
  return number(ratio, 3) + " " + unit_of + "/" + unit_per;
}

std::string explain(const EliminationStep& step, const KinematicModel& model) {
  const ElementaryTransform& removed = model.chain[static_cast<size_t>(step.parameter)];
  std::string out;
  if (step.aliases.empty()) {
    out += step.name + " has " + (step.exactly_redundant ? "no" : "almost no") +
           " effect on the measured TCP positions of these poses";
    return out;
  }
  if (step.alias_fit_residual > 0.5) {
    out += step.name + " is barely observable on these poses (k(J) " +
           number(step.condition_before, 6) + "); what comes closest to it is ";
  } else {
    out += step.name + (step.exactly_redundant ? " acts like " : " acts almost like ");
  }
  if (step.aliases.size() > 1) out += "a combination of ";
  for (size_t a = 0; a < step.aliases.size(); ++a) {
    const Alias& alias = step.aliases[a];
    const ElementaryTransform& other = model.chain[static_cast<size_t>(alias.parameter)];
    if (a > 0) out += (a + 1 == step.aliases.size() ? " and " : ", ");
    out += alias.name + " (" +
           formatRatio(alias.ratio, parameterUnit(other.motion), parameterUnit(removed.motion)) +
           ")";
  }
  if (step.alias_fit_residual > 0.5) return out;
  out += (step.exactly_redundant ? ": the measurements cannot tell them apart"
                                 : ": the poses barely tell them apart");
  return out;
}

// Fills the aliases of `step`: `fit` holds the scaled coefficients of the columns `kept`
// (positions in the candidate list) that best reproduce the removed column.
void addAliases(EliminationStep& step, const Eigen::VectorXd& fit, const std::vector<int>& kept,
                const std::vector<int>& candidates, const std::vector<std::string>& names,
                const Eigen::VectorXd& scales, const IdentifiabilityOptions& options) {
  const double largest_coefficient = fit.size() > 0 ? fit.cwiseAbs().maxCoeff() : 0.0;
  for (Eigen::Index j = 0; j < fit.size(); ++j) {
    const double weight = std::abs(fit[j]) / largest_coefficient;
    if (!(weight >= options.alias_threshold)) continue;
    const int parameter = candidates[static_cast<size_t>(kept[static_cast<size_t>(j)])];
    Alias alias;
    alias.parameter = parameter;
    alias.name = names[static_cast<size_t>(parameter)];
    alias.weight = weight;
    // Scaled coefficient c_j: J_r s_r = sum_j c_j J_j s_j, so 1 unit of r ~ c_j s_j / s_r of j.
    alias.ratio = fit[j] * scales[parameter] / scales[step.parameter];
    step.aliases.push_back(alias);
  }
  std::sort(step.aliases.begin(), step.aliases.end(),
            [](const Alias& a, const Alias& b) { return a.weight > b.weight; });
}

/// The elimination loop's state: the scaled candidate Jacobian reduced to `work` (R of A = Q R,
/// or A itself when it has no more rows than columns), the set still kept and its condition.
struct Elimination {
  const KinematicModel& model;
  const IdentifiabilityOptions& options;
  IdentifiabilityResult& result;
  Eigen::VectorXd column_norms;  ///< of J, by parameter
  Eigen::VectorXd scales;        ///< column scale factors, by parameter
  double negligible = 0.0;       ///< a column norm below this has no effect at all
  double zero = 0.0;             ///< a singular value at most this is an exact zero
  Eigen::MatrixXd work;
  std::vector<int> current;      ///< positions in the candidate list (columns of work), chain order
  double condition = 0.0;        ///< k(J) of the current set
  double smallest = 0.0;         ///< its smallest singular value
};

/// Throws on a Jacobian that does not fit the model or a candidate out of range; fills names,
/// candidates (sorted) and equations. False when there is nothing to analyse.
bool startResult(const KinematicModel& model, const Eigen::MatrixXd& J,
                 const std::vector<int>& candidates, IdentifiabilityResult& result) {
  if (J.cols() != parameterCount(model)) {
    throw InputError("identifiability: the Jacobian has " + std::to_string(J.cols()) +
                     " columns, the model " + std::to_string(parameterCount(model)) +
                     " parameters");
  }
  result.names = parameterNames(model);
  result.candidates = candidates;
  std::sort(result.candidates.begin(), result.candidates.end());
  result.equations = static_cast<int>(J.rows());
  for (int c : result.candidates) {
    if (c < 0 || c >= J.cols()) throw InputError("identifiability: parameter index out of range");
  }
  if (result.candidates.empty()) {
    result.message = "no parameters to analyse";
    return false;
  }
  return true;
}

/// The scaled candidate columns reduced by QR, the condition numbers and singular values of
/// the whole candidate set, and the loop's start.
void reduceCandidates(const Eigen::MatrixXd& J, int rows_per_pose, Elimination& e) {
  IdentifiabilityResult& result = e.result;
  // Scale factors depend on each column alone, so they are computed once for all steps.
  const int poses = rows_per_pose > 0 ? static_cast<int>(J.rows()) / rows_per_pose : 1;
  e.column_norms = J.colwise().norm().transpose();
  e.scales = columnScalesFromNorms(e.column_norms, e.options.scaling, poses);
  e.negligible = negligibleColumnNorm(e.column_norms);
  const Eigen::Index k0 = static_cast<Eigen::Index>(result.candidates.size());
  Eigen::MatrixXd A(J.rows(), k0);
  for (Eigen::Index c = 0; c < k0; ++c) {
    const int parameter = result.candidates[static_cast<size_t>(c)];
    A.col(c) = J.col(parameter) * e.scales[parameter];
  }
  if (A.rows() > k0) {
    Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(A);
    e.work = A.topRows(k0).triangularView<Eigen::Upper>();
  } else {
    e.work = A;
  }
  {
    // The unscaled Jacobian is A S^-1, whose singular values are those of R S^-1.
    Eigen::MatrixXd raw = e.work;
    for (Eigen::Index c = 0; c < k0; ++c) {
      raw.col(c) /= e.scales[result.candidates[static_cast<size_t>(c)]];
    }
    result.condition_unscaled = J.rows() < k0 ? kInfinity : conditionNumber(raw);
  }
  result.singular_values = paddedSingularValues(e.work);
  const double largest = result.singular_values[0];
  e.zero = e.options.rank_tolerance * largest;
  for (Eigen::Index i = 0; i < k0; ++i) {
    if (result.singular_values[i] > e.zero) ++result.numerical_rank;
  }
  result.condition_initial = conditionOf(largest, result.singular_values[k0 - 1], k0);
  e.current.resize(static_cast<size_t>(k0));
  for (Eigen::Index c = 0; c < k0; ++c) e.current[static_cast<size_t>(c)] = static_cast<int>(c);
  e.condition = result.condition_initial;
  e.smallest = result.singular_values[k0 - 1];
}

/// A removal step as it starts: which parameter, and the set's figures before it.
EliminationStep startStep(const Elimination& e, int removed, double condition_before,
                          double smallest) {
  EliminationStep step;
  step.parameter = e.result.candidates[static_cast<size_t>(removed)];
  step.name = e.result.names[static_cast<size_t>(step.parameter)];
  step.parameters_before = static_cast<int>(e.current.size());
  step.condition_before = condition_before;
  step.smallest_singular_value = smallest;
  step.exactly_redundant = smallest <= e.zero;
  return step;
}

/// Records a finished step.
void finishStep(Elimination& e, EliminationStep step, double condition_after) {
  step.condition_after = condition_after;
  step.explanation = explain(step, e.model);
  e.result.removed.push_back(step.parameter);
  e.result.steps.push_back(std::move(step));
}

/// The null space of the others once row `worst` of the basis N (k x nullity) is removed:
/// N turned by a reflector so that row `worst` is (|N_worst|, 0, ...), then that row and the
/// first column dropped.
Eigen::MatrixXd nullSpaceWithout(Eigen::MatrixXd& N, Eigen::Index worst) {
  const Eigen::Index k = N.rows();
  const Eigen::Index nullity = N.cols();
  Eigen::MatrixXd reduced(k - 1, nullity - 1);
  if (nullity > 1) {
    Eigen::VectorXd h = N.row(worst).transpose();
    double beta = 0.0;
    double tau = 0.0;
    h.makeHouseholderInPlace(tau, beta);
    Eigen::VectorXd essential = h.tail(nullity - 1);
    Eigen::VectorXd workspace(k);
    N.applyHouseholderOnTheRight(essential, tau, workspace.data());
    reduced.topRows(worst) = N.block(0, 1, worst, nullity - 1);
    reduced.bottomRows(k - 1 - worst) = N.block(worst + 1, 1, k - 1 - worst, nullity - 1);
  }
  return reduced;
}

/// What the removed parameter (position `worst`, null vector v) acts like: v says
/// J_removed = -sum_i (v_i / v_removed) J_i; the least-squares fit of minimum norm is that minus
/// its part in the others' null space (`reduced`, columns: nullity - 1).
void aliasesFromNullVector(const Elimination& e, const Eigen::VectorXd& v, Eigen::Index worst,
                           const std::vector<int>& kept, const Eigen::MatrixXd& reduced,
                           EliminationStep& step) {
  if (!(e.column_norms[step.parameter] > e.negligible)) return;
  const Eigen::Index k = v.size();
  const int removed = e.current[static_cast<size_t>(worst)];
  Eigen::VectorXd fit(k - 1);
  fit.head(worst) = -v.head(worst) / v[worst];
  fit.tail(k - 1 - worst) = -v.tail(k - 1 - worst) / v[worst];
  if (reduced.cols() > 0) fit -= reduced * (reduced.transpose() * fit);
  const Eigen::VectorXd target = e.work.col(removed);
  const double target_norm = target.norm();
  Eigen::VectorXd residual = target;
  for (Eigen::Index j = 0; j < k - 1; ++j) {
    residual -= fit[j] * e.work.col(kept[static_cast<size_t>(j)]);
  }
  step.alias_fit_residual = target_norm > 0.0 ? residual.norm() / target_norm : 0.0;
  if (target_norm > 0.0) {
    addAliases(step, fit, kept, e.result.candidates, e.result.names, e.scales, e.options);
  }
}

/// The condition number of the current set after an exact removal at position `worst`, with
/// the null-space basis N of the set (nullity columns): the smallest singular value is that of
/// A N, the largest by Lanczos on the Gram matrix G from the previous top eigenvector `top`.
void conditionAfterExactRemoval(Elimination& e, const Eigen::MatrixXd& N, const Eigen::MatrixXd& G,
                                Eigen::Index worst, Eigen::VectorXd& top) {
  const Eigen::Index k = static_cast<Eigen::Index>(e.current.size()) + 1;  // before the removal
  const Eigen::MatrixXd A_current = columnsOf(e.work, e.current);
  if (N.cols() > 0) {
    const Eigen::VectorXd null_values = detail::lapackSingularValues(A_current * N);
    e.smallest = null_values.size() > 0 ? null_values[null_values.size() - 1] : 0.0;
    if (top.size() == k) {
      Eigen::VectorXd start(k - 1);
      start.head(worst) = top.head(worst);
      start.tail(k - 1 - worst) = top.tail(k - 1 - worst);
      top = start;
    }
    const double top_value = largestEigenvalue(gramOf(G, e.current), top);
    e.condition = conditionOf(std::sqrt(std::max(top_value, 0.0)), e.smallest, k - 1);
  } else {
    const Eigen::VectorXd values = paddedSingularValues(A_current);
    e.smallest = values[values.size() - 1];
    e.condition = conditionOf(values[0], e.smallest, values.size());
  }
}

/// Phase 1: the exact redundancies, from a basis N of the null space (rows follow `current`).
void eliminateExactRedundancies(Elimination& e) {
  Eigen::Index nullity = static_cast<Eigen::Index>(e.current.size()) - e.result.numerical_rank;
  if (!(nullity > 0 && e.condition > e.options.condition_threshold && e.current.size() > 1)) return;
  Eigen::MatrixXd N =
      nullSpace(e.work, nullity, std::sqrt(static_cast<double>(nullity)) * e.zero);
  const Eigen::MatrixXd G = e.work.transpose() * e.work;
  // Top eigenvector of the current set's Gram matrix, the start of the next Lanczos run; empty
  // until the first run (S_1 of the full set is known from its SVD).
  Eigen::VectorXd top;
  while (nullity > 0 && e.condition > e.options.condition_threshold && e.current.size() > 1) {
    const Eigen::VectorXd row_norms = N.rowwise().norm();
    const double best = row_norms.maxCoeff();
    Eigen::Index worst = 0;
    while (row_norms[worst] < best * (1.0 - 1e-9)) ++worst;  // ties: earliest in the chain
    const Eigen::VectorXd v = N * N.row(worst).transpose() / row_norms[worst];
    EliminationStep step =
        startStep(e, e.current[static_cast<size_t>(worst)], e.condition, e.smallest);
    Eigen::MatrixXd reduced = nullSpaceWithout(N, worst);
    std::vector<int> kept = e.current;
    kept.erase(kept.begin() + worst);
    aliasesFromNullVector(e, v, worst, kept, reduced, step);
    e.current = std::move(kept);
    N = std::move(reduced);
    --nullity;
    conditionAfterExactRemoval(e, N, G, worst, top);
    finishStep(e, std::move(step), e.condition);
  }
}

/// What the parameter removed acts like: its scaled column fitted by the columns kept. A column
/// that is rounding noise (no effect at all) acts like nothing. `R` is the triangular factor of the phase's columns (triangularFactor), `columns` those of its
/// columns kept and `removed_column` the one removed: the fit of the columns of A is the fit of
/// those of R.
void aliasesByFit(const Elimination& e, const Eigen::MatrixXd& R, const std::vector<int>& columns,
                  int removed_column, EliminationStep& step) {
  if (!(e.column_norms[step.parameter] > e.negligible)) return;
  const Eigen::MatrixXd kept = columnsOf(R, columns);
  const Eigen::VectorXd target = R.col(removed_column);
  const Eigen::VectorXd fit = kept.completeOrthogonalDecomposition().solve(target);
  const double target_norm = target.norm();
  step.alias_fit_residual = target_norm > 0.0 ? (target - kept * fit).norm() / target_norm : 0.0;
  if (target_norm > 0.0) {
    addAliases(step, fit, e.current, e.result.candidates, e.result.names, e.scales, e.options);
  }
}

/// Phase 2: the paper's rule, one full SVD per removal.
/// The triangular factor R of A = Q R when A has more rows than columns (else A itself): any
/// set of A's columns has the singular values and right singular vectors of the same columns
/// of R, which has as many rows as A has columns.
Eigen::MatrixXd triangularFactor(const Eigen::MatrixXd& A) {
  if (A.rows() <= A.cols()) return A;
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  return qr.matrixQR().topRows(A.cols()).triangularView<Eigen::Upper>();
}

void eliminateByConditionNumber(Elimination& e) {
  if (!(e.condition > e.options.condition_threshold && e.current.size() > 1)) return;
  const Eigen::MatrixXd R = triangularFactor(columnsOf(e.work, e.current));
  std::vector<int> columns(e.current.size());  // the columns of R still kept
  for (size_t c = 0; c < columns.size(); ++c) columns[c] = static_cast<int>(c);
  Decomposition d = decompose(R);
  while (d.condition > e.options.condition_threshold && e.current.size() > 1) {
    Eigen::Index worst = 0;
    d.weakest_direction.cwiseAbs().maxCoeff(&worst);
    const int removed = e.current[static_cast<size_t>(worst)];
    const int removed_column = columns[static_cast<size_t>(worst)];
    EliminationStep step = startStep(e, removed, d.condition,
                                     d.singular_values[d.singular_values.size() - 1]);
    e.current.erase(e.current.begin() + worst);
    columns.erase(columns.begin() + worst);
    aliasesByFit(e, R, columns, removed_column, step);
    d = decompose(columnsOf(R, columns));
    finishStep(e, std::move(step), d.condition);
  }
  e.condition = d.condition;
}

/// The identifiable set, the final condition number and the one-line message.
void summarise(const Elimination& e) {
  IdentifiabilityResult& result = e.result;
  for (int position : e.current) {
    result.identifiable.push_back(result.candidates[static_cast<size_t>(position)]);
  }
  result.condition_final = e.condition;
  result.reached_threshold = e.condition <= e.options.condition_threshold;
  result.message = std::to_string(result.identifiable.size()) + " of " +
                   std::to_string(result.candidates.size()) + " parameters identifiable from " +
                   std::to_string(result.equations) + " equations; k(J) " +
                   number(result.condition_initial, 3) + " -> " + number(result.condition_final, 3);
  if (!result.reached_threshold) {
    result.message +=
        " (still above the threshold " + number(e.options.condition_threshold, 3) + ")";
  }
}

}  // namespace

void IdentifiabilityOptions::validate() const {
  if (!(condition_threshold > 1.0)) {
    throw InputError("condition threshold must be above 1 (got " +
                     std::to_string(condition_threshold) + ")");
  }
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) {
    throw InputError("rank tolerance must lie in (0, 1)");
  }
  if (!(alias_threshold > 0.0 && alias_threshold < 1.0)) {
    throw InputError("alias threshold must lie in (0, 1)");
  }
}

double conditionNumber(const Eigen::MatrixXd& A) {
  if (A.cols() == 0 || A.rows() == 0) return 0.0;
  const Eigen::VectorXd s = detail::lapackSingularValues(A);
  if (A.rows() < A.cols() || s[s.size() - 1] == 0.0) return kInfinity;
  return s[0] / s[s.size() - 1];
}

IdentifiabilityResult analyzeIdentifiability(const KinematicModel& model, const Eigen::MatrixXd& J,
                                             const std::vector<int>& candidates,
                                             const IdentifiabilityOptions& options,
                                             int rows_per_pose) {
  options.validate();
  IdentifiabilityResult result;
  if (!startResult(model, J, candidates, result)) return result;
  Elimination e{model, options, result, {}, {}, 0.0, 0.0, {}, {}, 0.0, 0.0};
  reduceCandidates(J, rows_per_pose, e);
  eliminateExactRedundancies(e);
  eliminateByConditionNumber(e);
  summarise(e);
  return result;
}

std::string IdentifiabilityResult::briefReport() const {
  std::ostringstream out;
  out.precision(3);
  out << message << "\n";
  out << "numerical rank " << numerical_rank << " of " << candidates.size() << "; unscaled k(J) "
      << condition_unscaled << "\n";
  for (const EliminationStep& s : steps) {
    out << "  removed " << s.name << ": k " << s.condition_before << " -> " << s.condition_after
        << "; " << s.explanation << "\n";
  }
  return out.str();
}

namespace {

// JSON has no infinity: an unbounded condition number is written as null.
nlohmann::json finiteOrNullJson(double x) {
  if (std::isfinite(x)) return x;
  return nullptr;
}

nlohmann::json namesOf(const std::vector<int>& indices, const std::vector<std::string>& names) {
  nlohmann::json out = nlohmann::json::array();
  for (int i : indices) out.push_back(names.at(static_cast<size_t>(i)));
  return out;
}

}  // namespace

nlohmann::json toJson(const IdentifiabilityResult& result) {
  nlohmann::json steps = nlohmann::json::array();
  for (const EliminationStep& s : result.steps) {
    nlohmann::json aliases = nlohmann::json::array();
    for (const Alias& a : s.aliases) {
      aliases.push_back({{"name", a.name}, {"ratio", a.ratio}, {"weight", a.weight}});
    }
    steps.push_back({{"removed", s.name},
                     {"parameters_before", s.parameters_before},
                     {"condition_before", finiteOrNullJson(s.condition_before)},
                     {"condition_after", finiteOrNullJson(s.condition_after)},
                     {"smallest_singular_value", s.smallest_singular_value},
                     {"exactly_redundant", s.exactly_redundant},
                     {"acts_like", aliases},
                     {"alias_fit_residual", s.alias_fit_residual},
                     {"explanation", s.explanation}});
  }
  std::vector<double> singular(result.singular_values.data(),
                               result.singular_values.data() + result.singular_values.size());
  return {{"parameter_names", result.names},
          {"candidates", namesOf(result.candidates, result.names)},
          {"identifiable", namesOf(result.identifiable, result.names)},
          {"removed", namesOf(result.removed, result.names)},
          {"elimination_steps", steps},
          {"equations", result.equations},
          {"numerical_rank", result.numerical_rank},
          {"condition_initial", finiteOrNullJson(result.condition_initial)},
          {"condition_final", finiteOrNullJson(result.condition_final)},
          {"condition_unscaled", finiteOrNullJson(result.condition_unscaled)},
          {"reached_threshold", result.reached_threshold},
          {"singular_values_scaled", singular},
          {"message", result.message},
          {"note", "condition numbers are of the column-scaled Jacobian; null means infinite"}};
}

}  // namespace kincal
