#include "kincal/campaign/pose_planning.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "kincal/identify/column_scaling.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/input_error.hpp"
#include "kincal/model/jacobian.hpp"

namespace kincal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kRows = 3;  // position rows per pose

std::string formatNumber(double value) {
  std::ostringstream out;
  out.precision(6);
  out << value;
  return out.str();
}

std::string describeBox(const TcpBox& box) {
  std::ostringstream out;
  out.precision(6);
  out << "the TCP box x [" << box.min_mm.x() << ", " << box.max_mm.x() << "], y [" << box.min_mm.y()
      << ", " << box.max_mm.y() << "], z [" << box.min_mm.z() << ", " << box.max_mm.z() << "] mm";
  return out.str();
}

bool hasReach(const TrackerConstraint& t) { return t.reach_mm < 1e299; }
bool hasCone(const TrackerConstraint& t) { return t.cone_half_angle_rad < kPi; }

bool insideBox(const TcpBox& box, const Eigen::Vector3d& p) {
  return (p.array() >= box.min_mm.array()).all() && (p.array() <= box.max_mm.array()).all();
}

bool withinReach(const TrackerConstraint& t, const Eigen::Vector3d& p) {
  return !hasReach(t) || (p - t.position_mm).norm() <= t.reach_mm;
}

bool insideCone(const TrackerConstraint& t, const Eigen::Vector3d& p) {
  if (!hasCone(t)) return true;
  const Eigen::Vector3d ray = p - t.position_mm;
  const double length = ray.norm();
  if (length == 0.0) return false;  // the TCP on the tracker's head cannot be measured
  const double cosine = ray.dot(t.cone_axis.normalized()) / length;
  return cosine >= std::cos(t.cone_half_angle_rad);
}

// The pool's scaled position Jacobian, restricted to the parameters: rows 3c..3c+2 belong to
// candidate c. Pose blocks are what the exchange adds to and removes from J^T J.
struct ScaledPool {
  Eigen::MatrixXd A;       // (3 K) x n
  Eigen::VectorXd scales;  // n
};

ScaledPool scaledPool(const KinematicModel& model, const CandidatePool& pool,
                      const std::vector<int>& parameters) {
  const Eigen::MatrixXd J = identificationJacobian(model, pool.configurations, Rows::kPosition);
  ScaledPool s;
  s.A.resize(J.rows(), static_cast<Eigen::Index>(parameters.size()));
  for (size_t c = 0; c < parameters.size(); ++c) {
    s.A.col(static_cast<Eigen::Index>(c)) = J.col(parameters[c]);
  }
  s.scales = columnScales(s.A, ColumnScaling::kPaper, pool.size());
  s.A = s.A * s.scales.asDiagonal();
  return s;
}

// The exchange algorithm on the pose blocks of a scaled pool.
class Exchange {
 public:
  Exchange(const KinematicModel& model, const CandidatePool& pool, const Eigen::MatrixXd& A,
           PlanCriterion criterion, double min_joint_distance_rad)
      : model_(model),
        pool_(pool),
        A_(A),
        criterion_(criterion),
        min_distance_(min_joint_distance_rad),
        n_(A.cols()),
        in_(static_cast<size_t>(pool.size()), 0) {
    // A ridge far below the information of one pose (whose scaled trace is about n) keeps the
    // inverse defined while the design is still rank deficient, in the greedy start; it changes
    // log det of a full-rank design by ridge * trace(M^-1) only.
    const double per_pose_trace = A_.squaredNorm() / std::max(pool.size(), 1);
    ridge_ = 1e-9 *
             std::max(per_pose_trace / static_cast<double>(std::max<Eigen::Index>(n_, 1)), 1e-300);
    W_ = A_.transpose() * A_ / static_cast<double>(std::max(pool.size(), 1));
  }

  const std::vector<int>& members() const { return members_; }

  // Sequential D-optimal additions; false when the joint distance leaves too few candidates.
  bool greedyStart(int poses) {
    while (static_cast<int>(members_.size()) < poses) {
      const int c =
          bestAddition(information(), static_cast<int>(members_.size()), -1, PlanCriterion::kD);
      if (c < 0) return false;
      add(c);
    }
    return true;
  }

  // Candidates in a random order, each taken when far enough from those taken before.
  bool randomStart(int poses, Random& rng) {
    for (int c : randomSubset(pool_.size(), pool_.size(), rng)) {
      if (static_cast<int>(members_.size()) == poses) break;
      if (farEnough(c, -1)) add(c);
    }
    return static_cast<int>(members_.size()) == poses;
  }

  // One accepted exchange. First DETMAX's excursions of length one: add the best candidate then
  // remove the worst pose, or remove the worst pose then add the best candidate. When neither
  // helps, Fedorov's exchange: the best one-for-one swap over every pose of the design, so that
  // the design returned is one no single swap improves. Returns false when nothing improves it.
  bool improve(int* added, int* removed) {
    const Eigen::MatrixXd M = information();
    const double current = searchValue(M, size());
    const double threshold = current + 1e-10 * std::max(1.0, std::abs(current));
    Swap swap = addThenRemove(M, threshold);
    if (!swap.found()) swap = bestReplacement(M, threshold);
    if (!swap.found()) return false;
    add(swap.added);
    remove(swap.removed);
    *added = swap.added;
    *removed = swap.removed;
    return true;
  }

  // The criterion of the current design, without the ridge.
  double exactValue() const { return exactCriterion(information(), size(), criterion_); }

 private:
  int size() const { return static_cast<int>(members_.size()); }

  // A candidate to take in and the member it replaces, with the search value after the swap.
  struct Swap {
    int added = -1;
    int removed = -1;
    double value = -kInf;
    bool found() const { return added >= 0; }
  };

  // DETMAX, add first: the best candidate, then the worst pose of the enlarged design; found
  // when that is not the candidate itself and the swap beats `threshold`.
  Swap addThenRemove(const Eigen::MatrixXd& M, double threshold) const {
    Swap swap;
    const int c = bestAddition(M, size(), -1, criterion_);
    if (c < 0) return swap;
    std::vector<int> removable = members_;
    removable.push_back(c);
    const int r = bestRemoval(withPose(M, c, 1.0), size() + 1, removable);
    if (r == c) return swap;
    const double value = swapValue(M, c, r);
    if (value > threshold) swap = {c, r, value};
    return swap;
  }

  // `best` becomes the best candidate for the place of member r when it beats `best`.
  void tryReplacing(const Eigen::MatrixXd& M, int r, Swap* best) const {
    const int c = bestAddition(withPose(M, r, -1.0), size() - 1, r, criterion_);
    if (c < 0 || c == r) return;
    const double value = swapValue(M, c, r);
    if (value > best->value) *best = {c, r, value};
  }

  // DETMAX, remove first: the worst pose, then the best candidate for its place; when that does
  // not beat `threshold`, Fedorov's best swap over every other pose.
  Swap bestReplacement(const Eigen::MatrixXd& M, double threshold) const {
    Swap best;
    best.value = threshold;
    const int worst = bestRemoval(M, size(), members_);
    tryReplacing(M, worst, &best);
    if (best.found()) return best;
    for (int r : members_) {
      if (r != worst) tryReplacing(M, r, &best);
    }
    return best;
  }

  Eigen::Ref<const Eigen::MatrixXd> block(int c) const {
    return A_.middleRows(static_cast<Eigen::Index>(kRows) * c, kRows);
  }

  // J^T J of the design, recomputed from its blocks so that no rounding accumulates.
  Eigen::MatrixXd information() const {
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n_, n_);
    for (int c : members_) M.noalias() += block(c).transpose() * block(c);
    return M;
  }

  void add(int c) {
    members_.push_back(c);
    in_[static_cast<size_t>(c)] = 1;
  }

  void remove(int c) {
    members_.erase(std::find(members_.begin(), members_.end(), c));
    in_[static_cast<size_t>(c)] = 0;
  }

  // True when candidate c is at least the minimum joint distance from every member but `skip`.
  bool farEnough(int c, int skip) const {
    if (min_distance_ <= 0.0) return true;
    const Eigen::VectorXd& q = pool_.configurations[static_cast<size_t>(c)];
    for (int m : members_) {
      if (m == skip) continue;
      if (jointDistance(model_, q, pool_.configurations[static_cast<size_t>(m)]) < min_distance_) {
        return false;
      }
    }
    return true;
  }

  // M with the block of pose c added (sign +1) or removed (sign -1).
  Eigen::MatrixXd withPose(const Eigen::MatrixXd& M, int c, double sign) const {
    Eigen::MatrixXd out = M;
    out.noalias() += sign * (block(c).transpose() * block(c));
    return out;
  }

  // The search value of the design with candidate c in the place of member r.
  double swapValue(const Eigen::MatrixXd& M, int c, int r) const {
    return searchValue(withPose(withPose(M, c, 1.0), r, -1.0), size());
  }

  bool eligible(int c, int skip) const {
    return (in_[static_cast<size_t>(c)] == 0 || c == skip) && farEnough(c, skip);
  }

  // D and O1 (the same ranking for a fixed number of poses) and I are scored through the
  // inverse of the information matrix, one 3x3 system per pose; O3 and O4 need eigenvalues.
  static bool usesInverse(PlanCriterion criterion) {
    return criterion == PlanCriterion::kD || criterion == PlanCriterion::kO1 ||
           criterion == PlanCriterion::kI;
  }

  Eigen::MatrixXd regularizedInverse(const Eigen::MatrixXd& M) const {
    Eigen::MatrixXd R = M;
    R.diagonal().array() += ridge_;
    return Eigen::LDLT<Eigen::MatrixXd>(R).solve(Eigen::MatrixXd::Identity(n_, n_));
  }

  // The value the search maximises: log det(M + ridge I) for D and O1, -trace(W (M + ridge I)^-1)
  // for I, the criterion itself for O3 and O4.
  double searchValue(const Eigen::MatrixXd& M, int poses) const {
    if (!usesInverse(criterion_)) return exactCriterion(M, poses, criterion_);
    Eigen::MatrixXd R = M;
    R.diagonal().array() += ridge_;
    const Eigen::LLT<Eigen::MatrixXd> llt(R);
    if (llt.info() != Eigen::Success) return -kInf;
    if (criterion_ == PlanCriterion::kI) return -llt.solve(W_).trace();
    return 2.0 * llt.matrixLLT().diagonal().array().log().sum();
  }

  // The criterion without the ridge; for I, minus the mean prediction variance (so that larger
  // is better for every criterion inside the search).
  double exactCriterion(const Eigen::MatrixXd& M, int poses, PlanCriterion criterion) const {
    eigen_.compute(M, Eigen::EigenvaluesOnly);
    const Eigen::VectorXd& lambda = eigen_.eigenvalues();  // ascending
    const double largest = std::max(lambda[n_ - 1], 0.0);
    const double smallest = std::max(lambda[0], 0.0);
    const bool singular = !(largest > 0.0) || smallest <= 1e-14 * largest;
    switch (criterion) {
      case PlanCriterion::kD:
        return singular ? -kInf : lambda.array().log().sum();
      case PlanCriterion::kO1:
        return singular ? 0.0
                        : std::exp(lambda.array().log().sum() / (2.0 * static_cast<double>(n_))) /
                              std::sqrt(static_cast<double>(std::max(poses, 1)));
      case PlanCriterion::kO3:
        return singular ? 0.0 : std::sqrt(smallest);
      case PlanCriterion::kO4:
        return singular ? 0.0 : smallest / std::sqrt(largest);
      case PlanCriterion::kI:
        return singular ? -kInf : -M.llt().solve(W_).trace();
    }
    return 0.0;
  }

  // Change of the search value when the pose block a is added (sign +1) or removed (sign -1),
  // with B = a (M + ridge I)^-1 and BW = B W. Matrix determinant lemma for D:
  //   det(M + sign a^T a) = det(M) det(I_3 + sign B a^T);
  // Woodbury identity for I:
  //   trace(W (M + sign a^T a)^-1) = trace(W M^-1) - sign trace((I_3 + sign B a^T)^-1 B W B^T).
  double lemmaChange(const Eigen::Ref<const Eigen::MatrixXd>& B,
                     const Eigen::Ref<const Eigen::MatrixXd>& BW, int c, double sign,
                     PlanCriterion criterion) const {
    const Eigen::Matrix3d G = Eigen::Matrix3d::Identity() + sign * B * block(c).transpose();
    const double det = G.determinant();
    if (!(det > 0.0)) return -kInf;  // a removal that leaves the design singular
    if (criterion != PlanCriterion::kI) return std::log(det);
    const Eigen::Matrix3d BWB = BW * B.transpose();
    return sign * G.inverse().cwiseProduct(BWB.transpose()).sum();
  }

  // The eligible candidate whose addition raises the criterion most; -1 when none is eligible.
  int bestAddition(const Eigen::MatrixXd& M, int poses, int skip, PlanCriterion criterion) const {
    if (usesInverse(criterion)) return bestAdditionByLemma(M, skip, criterion);
    return bestAdditionByBound(M, poses, skip, criterion);
  }

  // D, O1 and I: every eligible candidate scored by lemmaChange.
  int bestAdditionByLemma(const Eigen::MatrixXd& M, int skip, PlanCriterion criterion) const {
    int best = -1;
    double best_value = -kInf;
    const Eigen::MatrixXd AM = A_ * regularizedInverse(M);  // every pose's B at once
    const bool mean_variance = criterion == PlanCriterion::kI;
    const Eigen::MatrixXd AMW = mean_variance ? Eigen::MatrixXd(AM * W_) : Eigen::MatrixXd();
    for (int c = 0; c < pool_.size(); ++c) {
      if (!eligible(c, skip)) continue;
      const Eigen::Index row = static_cast<Eigen::Index>(kRows) * c;
      const double value =
          lemmaChange(AM.middleRows(row, kRows),
                      mean_variance ? AMW.middleRows(row, kRows) : AM.middleRows(row, kRows), c,
                      1.0, criterion);
      if (value > best_value || best < 0) {
        best_value = value;
        best = c;
      }
    }
    return best;
  }

  // O3 and O4, by branch and bound. With V the eigenvectors of the k smallest eigenvalues L of
  // M, the smallest eigenvalue of M + a^T a is at most that of the k x k matrix
  // L + (a V)^T (a V) (its Rayleigh quotients restricted to span V), and no eigenvalue drops, so
  // this bound's square root bounds O3 and the bound over lambda_max(M)^(1/2) bounds O4.
  // Candidates are evaluated exactly in decreasing order of their bound until the bound falls
  // below the best value found: the same choice as evaluating every candidate, at a few
  // n x n eigenvalue problems instead of thousands.
  int bestAdditionByBound(const Eigen::MatrixXd& M, int poses, int skip,
                          PlanCriterion criterion) const {
    int best = -1;
    double best_value = -kInf;
    Eigen::MatrixXd trial(n_, n_);
    for (const auto& [bound, c] : additionBounds(M, skip, criterion)) {
      // A little slack on the bound keeps rounding from cutting the search short.
      if (best >= 0 && bound * (1.0 + 1e-12) < best_value) break;
      trial = M;
      trial.noalias() += block(c).transpose() * block(c);
      const double value = exactCriterion(trial, poses + 1, criterion);
      if (value > best_value || best < 0) {
        best_value = value;
        best = c;
      }
    }
    return best;
  }

  // The upper bounds of O3 or O4 (see bestAdditionByBound) of every eligible candidate with it,
  // largest first (ties: the earlier candidate first).
  std::vector<std::pair<double, int>> additionBounds(const Eigen::MatrixXd& M, int skip,
                                                     PlanCriterion criterion) const {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(M);
    const Eigen::Index k = std::min<Eigen::Index>(6, n_);
    const Eigen::MatrixXd V = eigen.eigenvectors().leftCols(k);
    const Eigen::VectorXd L = eigen.eigenvalues().head(k).cwiseMax(0.0);
    const double lambda_max = std::max(eigen.eigenvalues()[n_ - 1], 1e-300);
    std::vector<std::pair<double, int>> bounds;
    bounds.reserve(static_cast<size_t>(pool_.size()));
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> small(k);
    for (int c = 0; c < pool_.size(); ++c) {
      if (!eligible(c, skip)) continue;
      const Eigen::MatrixXd aV = block(c) * V;
      Eigen::MatrixXd restricted = aV.transpose() * aV;
      restricted.diagonal() += L;
      small.compute(restricted, Eigen::EigenvaluesOnly);
      const double raised = std::max(small.eigenvalues()[0], 0.0);
      bounds.emplace_back(
          criterion == PlanCriterion::kO3 ? std::sqrt(raised) : raised / std::sqrt(lambda_max), c);
    }
    std::sort(bounds.begin(), bounds.end(), [](const auto& x, const auto& y) {
      return x.first > y.first || (x.first == y.first && x.second < y.second);
    });
    return bounds;
  }

  // The member of `members` whose removal lowers the criterion least.
  int bestRemoval(const Eigen::MatrixXd& M, int poses, const std::vector<int>& members) const {
    if (usesInverse(criterion_)) return bestRemovalByLemma(M, members);
    int best = members.front();
    double best_value = -kInf;
    Eigen::MatrixXd trial(n_, n_);
    for (int c : members) {
      trial = M;
      trial.noalias() -= block(c).transpose() * block(c);
      const double value = exactCriterion(trial, poses - 1, criterion_);
      if (value > best_value) {
        best_value = value;
        best = c;
      }
    }
    return best;
  }

  // D, O1 and I: every member scored by lemmaChange.
  int bestRemovalByLemma(const Eigen::MatrixXd& M, const std::vector<int>& members) const {
    int best = members.front();
    double best_value = -kInf;
    const Eigen::MatrixXd M_inv = regularizedInverse(M);
    for (int c : members) {
      const Eigen::MatrixXd B = block(c) * M_inv;
      const Eigen::MatrixXd BW = criterion_ == PlanCriterion::kI ? Eigen::MatrixXd(B * W_) : B;
      const double value = lemmaChange(B, BW, c, -1.0, criterion_);
      if (value > best_value) {
        best_value = value;
        best = c;
      }
    }
    return best;
  }

  const KinematicModel& model_;
  const CandidatePool& pool_;
  const Eigen::MatrixXd& A_;
  PlanCriterion criterion_;
  double min_distance_;
  Eigen::Index n_;
  double ridge_ = 0.0;
  std::vector<int> members_;
  std::vector<char> in_;
  Eigen::MatrixXd W_;  // mean information of one pool pose: A^T A / K
  mutable Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen_;
};

// One descent of the exchange from a started design, to a local optimum or the limit.
struct ExchangeRun {
  std::vector<int> members;
  std::vector<PlanIteration> history;
  int exchanges = 0;
  bool converged = false;
  double value = -kInf;  // larger is better, for every criterion
};

ExchangeRun runExchange(Exchange exchange, int max_exchanges, double sign) {
  ExchangeRun run;
  run.history.push_back({0, sign * exchange.exactValue(), -1, -1});
  while (run.exchanges < max_exchanges) {
    int added = -1;
    int removed = -1;
    if (!exchange.improve(&added, &removed)) {
      run.converged = true;
      break;
    }
    ++run.exchanges;
    run.history.push_back({run.exchanges, sign * exchange.exactValue(), added, removed});
  }
  if (!run.converged) {
    // The limit may fall exactly on the optimum: one more look tells.
    int added = -1;
    int removed = -1;
    Exchange probe = exchange;
    run.converged = !probe.improve(&added, &removed);
  }
  run.value = sign * run.history.back().criterion;
  run.members = exchange.members();
  return run;
}

std::string describeConstraints(const PoseConstraints& c) {
  std::vector<std::string> parts;
  if (c.tcp_box) parts.push_back(describeBox(*c.tcp_box));
  if (c.tracker) {
    const TrackerConstraint& t = *c.tracker;
    std::string text = "tracker at (" + formatNumber(t.position_mm.x()) + ", " +
                       formatNumber(t.position_mm.y()) + ", " + formatNumber(t.position_mm.z()) +
                       ") mm";
    if (hasReach(t)) text += ", reach " + formatNumber(t.reach_mm) + " mm";
    if (hasCone(t)) {
      const Eigen::Vector3d axis = t.cone_axis.normalized();
      text += ", cone of half-angle " + formatNumber(t.cone_half_angle_rad * kRadToDeg) +
              " deg about (" + formatNumber(axis.x()) + ", " + formatNumber(axis.y()) + ", " +
              formatNumber(axis.z()) + ")";
    }
    parts.push_back(text);
  }
  if (c.min_joint_distance_rad > 0.0) {
    parts.push_back("joint distance >= " + formatNumber(c.min_joint_distance_rad * kRadToDeg) +
                    " deg");
  }
  std::string out;
  for (size_t i = 0; i < parts.size(); ++i) out += (i > 0 ? "; " : "") + parts[i];
  return out.empty() ? "none" : out;
}

}  // namespace

bool parsePlanCriterion(const std::string& text, PlanCriterion* out) {
  if (text == "d") {
    *out = PlanCriterion::kD;
  } else if (text == "o1") {
    *out = PlanCriterion::kO1;
  } else if (text == "o3") {
    *out = PlanCriterion::kO3;
  } else if (text == "o4") {
    *out = PlanCriterion::kO4;
  } else if (text == "i") {
    *out = PlanCriterion::kI;
  } else {
    return false;
  }
  return true;
}

std::string planCriterionName(PlanCriterion criterion) {
  switch (criterion) {
    case PlanCriterion::kD:
      return "d";
    case PlanCriterion::kO1:
      return "o1";
    case PlanCriterion::kO3:
      return "o3";
    case PlanCriterion::kO4:
      return "o4";
    case PlanCriterion::kI:
      return "i";
  }
  return "?";
}

double criterionValue(const ObservabilityIndices& indices, PlanCriterion criterion) {
  switch (criterion) {
    case PlanCriterion::kD:
      return indices.log_det;
    case PlanCriterion::kO1:
      return indices.o1;
    case PlanCriterion::kO3:
      return indices.o3;
    case PlanCriterion::kO4:
      return indices.o4;
    case PlanCriterion::kI:
      break;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

void PoseConstraints::validate() const {
  if (tcp_box) {
    if (!tcp_box->min_mm.allFinite() || !tcp_box->max_mm.allFinite()) {
      throw InputError("TCP box: the bounds must be finite numbers (mm)");
    }
    const char* axes = "xyz";
    for (int k = 0; k < 3; ++k) {
      if (!(tcp_box->min_mm[k] < tcp_box->max_mm[k])) {
        throw InputError(std::string("TCP box: ") + axes[k] + "min " +
                         formatNumber(tcp_box->min_mm[k]) + " mm is not below " + axes[k] + "max " +
                         formatNumber(tcp_box->max_mm[k]) + " mm");
      }
    }
  }
  if (tracker) {
    if (!tracker->position_mm.allFinite()) {
      throw InputError("tracker: the position must be finite numbers (mm)");
    }
    if (!(tracker->reach_mm > 0.0) || std::isnan(tracker->reach_mm)) {
      throw InputError("tracker: the reach must be positive (got " +
                       formatNumber(tracker->reach_mm) + " mm)");
    }
    if (!(tracker->cone_half_angle_rad > 0.0 && tracker->cone_half_angle_rad <= kPi)) {
      throw InputError("tracker: the cone half-angle must lie in (0, 180] deg (got " +
                       formatNumber(tracker->cone_half_angle_rad * kRadToDeg) + " deg)");
    }
    if (hasCone(*tracker) &&
        (!tracker->cone_axis.allFinite() || !(tracker->cone_axis.norm() > 0.0))) {
      throw InputError("tracker: the cone needs a non-zero axis");
    }
  }
  if (!(min_joint_distance_rad >= 0.0) || !std::isfinite(min_joint_distance_rad)) {
    throw InputError("minimum joint distance must be a finite number, zero or more");
  }
}

bool PoseConstraints::admits(const Eigen::Vector3d& p_world_tcp_mm) const {
  if (tcp_box && !insideBox(*tcp_box, p_world_tcp_mm)) return false;
  if (tracker && !(withinReach(*tracker, p_world_tcp_mm) && insideCone(*tracker, p_world_tcp_mm))) {
    return false;
  }
  return true;
}

double jointDistance(const KinematicModel& model, const Eigen::VectorXd& q_a,
                     const Eigen::VectorXd& q_b) {
  double sum = 0.0;
  for (int j = 0; j < jointCount(model); ++j) {
    if (model.joints[static_cast<size_t>(j)].type != JointType::kRevolute) continue;
    const double d = q_a[j] - q_b[j];
    sum += d * d;
  }
  return std::sqrt(sum);
}

std::vector<int> randomSubset(int pool_size, int count, Random& rng) {
  if (count < 0 || count > pool_size) {
    throw InputError("random subset: " + std::to_string(count) + " of " +
                     std::to_string(pool_size) + " cannot be drawn");
  }
  std::vector<int> order(static_cast<size_t>(pool_size));
  for (int i = 0; i < pool_size; ++i) order[static_cast<size_t>(i)] = i;
  for (int i = 0; i < count; ++i) {  // a partial Fisher-Yates shuffle
    const int j = i + static_cast<int>(rng.next() % static_cast<std::uint64_t>(pool_size - i));
    std::swap(order[static_cast<size_t>(i)], order[static_cast<size_t>(j)]);
  }
  order.resize(static_cast<size_t>(count));
  return order;
}

CandidatePool drawCandidatePool(const KinematicModel& model, const PoseConstraints& constraints,
                                int count, int max_draws, Random& rng) {
  constraints.validate();
  CandidatePool pool;
  pool.configurations.reserve(static_cast<size_t>(std::max(count, 0)));
  pool.p_world_tcp_mm.reserve(static_cast<size_t>(std::max(count, 0)));
  while (pool.size() < count && pool.draws < max_draws) {
    Eigen::VectorXd q = std::move(randomConfigurations(model, 1, rng).front());
    ++pool.draws;
    const Eigen::Vector3d p = forwardKinematics(model, q).translation();
    bool admitted = true;
    if (constraints.tcp_box && !insideBox(*constraints.tcp_box, p)) {
      ++pool.outside_box;
      admitted = false;
    }
    if (constraints.tracker) {
      if (!withinReach(*constraints.tracker, p)) {
        ++pool.beyond_reach;
        admitted = false;
      }
      if (!insideCone(*constraints.tracker, p)) {
        ++pool.outside_cone;
        admitted = false;
      }
    }
    if (!admitted) continue;
    pool.configurations.push_back(std::move(q));
    pool.p_world_tcp_mm.push_back(p);
  }
  if (pool.size() < count) {
    std::ostringstream msg;
    msg << "only " << pool.size() << " of " << pool.draws
        << " configurations drawn within the joint limits satisfy the constraints (" << count
        << " wanted)";
    // Name each constraint with what it lets through on its own, the blocking ones first.
    std::vector<std::pair<int, std::string>> admitted;
    if (constraints.tcp_box) {
      admitted.emplace_back(pool.draws - pool.outside_box, describeBox(*constraints.tcp_box));
    }
    if (constraints.tracker && hasReach(*constraints.tracker)) {
      admitted.emplace_back(
          pool.draws - pool.beyond_reach,
          "the tracker reach of " + formatNumber(constraints.tracker->reach_mm) + " mm");
    }
    if (constraints.tracker && hasCone(*constraints.tracker)) {
      admitted.emplace_back(pool.draws - pool.outside_cone,
                            "the tracker cone of half-angle " +
                                formatNumber(constraints.tracker->cone_half_angle_rad * kRadToDeg) +
                                " deg");
    }
    std::stable_sort(admitted.begin(), admitted.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (size_t i = 0; i < admitted.size(); ++i) {
      msg << (i == 0 ? ": " : "; ") << admitted[i].second;
      if (admitted[i].first == 0) {
        msg << " is never satisfied";
      } else {
        msg << " admits " << admitted[i].first;
      }
    }
    pool.message = msg.str();
  }
  return pool;
}

void PlanOptions::validate() const {
  if (poses < 1) throw InputError("plan: the number of poses must be at least 1");
  if (candidates < poses) {
    throw InputError("plan: the candidate pool (" + std::to_string(candidates) +
                     ") must hold at least the " + std::to_string(poses) + " poses to choose");
  }
  if (max_draws < 0) throw InputError("plan: max_draws must not be negative");
  if (max_exchanges < 0) throw InputError("plan: max_exchanges must not be negative");
  if (random_restarts < 0) throw InputError("plan: random_restarts must not be negative");
  constraints.validate();
  identifiability.validate();
}

std::string planStatusName(PlanStatus status) {
  switch (status) {
    case PlanStatus::kConverged:
      return "converged";
    case PlanStatus::kExchangeLimit:
      return "exchange limit";
    case PlanStatus::kRankDeficient:
      return "rank deficient";
    case PlanStatus::kInfeasible:
      return "infeasible";
    case PlanStatus::kInvalidProblem:
      return "invalid problem";
  }
  return "?";
}

bool PlanResult::usable() const {
  return (status == PlanStatus::kConverged || status == PlanStatus::kExchangeLimit) &&
         indices.full_rank;
}

std::string PlanResult::briefReport() const {
  std::ostringstream out;
  out.precision(5);
  out << "plan: " << planStatusName(status) << ": " << message << "\n";
  if (!usable()) return out.str();
  out << "criterion " << planCriterionName(criterion) << ": " << initial_criterion_value
      << " at the start -> " << criterion_value << " after " << exchanges << " exchanges\n";
  out << "mean prediction variance over the pool " << mean_prediction_variance
      << ": expected RMS validation error about " << std::sqrt(mean_prediction_variance)
      << " x the noise sigma per coordinate\n";
  out << "pool scaling: O1 " << indices.o1 << ", O2 " << indices.o2 << ", O3 " << indices.o3
      << ", O4 " << indices.o4 << ", O5 " << indices.o5 << ", D " << indices.log_det << ", k(J) "
      << indices.condition << "\n";
  out << "own scaling (as kincal analyze): O1 " << indices_own_scaling.o1 << ", O2 "
      << indices_own_scaling.o2 << ", O3 " << indices_own_scaling.o3 << ", O4 "
      << indices_own_scaling.o4 << ", D " << indices_own_scaling.log_det << ", k(J) "
      << indices_own_scaling.condition << "\n";
  return out.str();
}

IdentifiabilityResult analyzePool(const KinematicModel& model, const CandidatePool& pool,
                                  const IdentifiabilityOptions& options) {
  const Eigen::MatrixXd J = identificationJacobian(model, pool.configurations, Rows::kPosition);
  return analyzeIdentifiability(model, J, defaultFreeParameters(model), options, kRows);
}

PlanResult planPoses(const KinematicModel& model, const PlanOptions& options) {
  options.validate();
  Random rng(options.seed);
  const int max_draws = options.max_draws > 0 ? options.max_draws : 200 * options.candidates;
  const CandidatePool pool =
      drawCandidatePool(model, options.constraints, options.candidates, max_draws, rng);
  PlanResult result = planPoses(model, options, pool);
  result.draws = pool.draws;
  return result;
}

namespace {

// Refuses the plan (kInfeasible) when the pool holds fewer candidates than poses to choose.
bool refuseSmallPool(const CandidatePool& pool, int poses, PlanResult* result) {
  if (pool.size() >= poses) return false;
  result->status = PlanStatus::kInfeasible;
  result->message = pool.size() == 0 && !pool.message.empty()
                        ? "no candidate pose: " + pool.message
                        : "only " + std::to_string(pool.size()) +
                              " candidate poses satisfy the constraints, " +
                              std::to_string(poses) + " are to be chosen" +
                              (pool.message.empty() ? "" : ": " + pool.message);
  return true;
}

// The parameters to plan for, with their names: the options', else those the pool identifies.
void settleParameters(const KinematicModel& model, const PlanOptions& options,
                      const CandidatePool& pool, PlanResult* result) {
  result->parameters = options.parameters;
  if (result->parameters.empty()) {
    const IdentifiabilityResult analysis = analyzePool(model, pool, options.identifiability);
    result->parameters = analysis.identifiable;
    result->identifiability_message = analysis.message;
  }
  for (int p : result->parameters) {
    if (p < 0 || p >= parameterCount(model)) {
      throw InputError("plan: parameter index " + std::to_string(p) + " out of range");
    }
  }
  const std::vector<std::string> names = parameterNames(model);
  for (int p : result->parameters) {
    result->parameter_names.push_back(names[static_cast<size_t>(p)]);
  }
}

// Refuses the plan (kInvalidProblem) when there is nothing to plan for or too few equations.
bool refuseProblem(int poses, PlanResult* result) {
  const int n = static_cast<int>(result->parameters.size());
  if (n == 0) {
    result->status = PlanStatus::kInvalidProblem;
    result->message = "no parameters to plan for";
    return true;
  }
  if (kRows * poses >= n) return false;
  result->status = PlanStatus::kInvalidProblem;
  result->message = std::to_string(poses) + " poses give " + std::to_string(kRows * poses) +
                    " equations, fewer than the " + std::to_string(n) +
                    " parameters to identify; plan at least " +
                    std::to_string((n + kRows - 1) / kRows) + " poses";
  return true;
}

// The best of the exchange runs from the greedy or random start and the random restarts. False,
// with the plan refused (kInfeasible), when the first start finds too few candidates far enough
// apart.
bool bestRun(const KinematicModel& model, const PlanOptions& options, const CandidatePool& pool,
             const ScaledPool& scaled, PlanResult* result, ExchangeRun* best) {
  const int N = options.poses;
  const Exchange empty(model, pool, scaled.A, options.criterion,
                       options.constraints.min_joint_distance_rad);
  Random start_rng(options.seed ^ 0x5DEECE66DULL);
  // Inside the search larger is better; I is reported as the variance it minimises.
  const double sign = options.criterion == PlanCriterion::kI ? -1.0 : 1.0;
  for (int run = 0; run <= options.random_restarts; ++run) {
    Exchange exchange = empty;
    const bool started = run == 0 && options.start == PlanStart::kGreedy
                             ? exchange.greedyStart(N)
                             : exchange.randomStart(N, start_rng);
    if (!started) {
      if (run > 0) continue;
      result->status = PlanStatus::kInfeasible;
      result->message = "only " + std::to_string(exchange.members().size()) + " of the " +
                        std::to_string(pool.size()) + " candidates are at least " +
                        formatNumber(options.constraints.min_joint_distance_rad * kRadToDeg) +
                        " deg apart in joint space, " + std::to_string(N) +
                        " are to be chosen: lower the minimum joint distance";
      return false;
    }
    ExchangeRun r = runExchange(std::move(exchange), options.max_exchanges, sign);
    if (run == 0 || r.value > best->value) *best = std::move(r);
  }
  return true;
}

// The chosen poses as measurements to take, and their indices and criterion value.
void evaluateChosen(const KinematicModel& model, const PlanOptions& options,
                    const CandidatePool& pool, const ScaledPool& scaled, PlanResult* result) {
  const int N = options.poses;
  const int n = static_cast<int>(result->parameters.size());
  result->targets.source = "planned for " + model.name + " (" +
                           planCriterionName(options.criterion) + ", seed " +
                           std::to_string(options.seed) + ")";
  Eigen::MatrixXd J_chosen(kRows * N, n);
  for (int i = 0; i < N; ++i) {
    const int c = result->chosen[static_cast<size_t>(i)];
    Measurement m;
    m.q = pool.configurations[static_cast<size_t>(c)];
    m.p_world_tcp_mm = pool.p_world_tcp_mm[static_cast<size_t>(c)];
    result->targets.measurements.push_back(std::move(m));
    J_chosen.middleRows(kRows * i, kRows) = scaled.A.middleRows(kRows * c, kRows);
  }
  result->indices = observabilityIndices(J_chosen, kRows);
  result->indices_own_scaling =
      observabilityOfPoses(model, configurations(result->targets), result->parameters);
  result->mean_prediction_variance = meanPredictionVariance(J_chosen, scaled.A, kRows);
  result->criterion_value = options.criterion == PlanCriterion::kI
                                ? result->mean_prediction_variance
                                : criterionValue(result->indices, options.criterion);
}

// The plan's status and message.
void settleStatus(const PlanOptions& options, int pool_size, bool converged, PlanResult* result) {
  const int N = options.poses;
  const int n = static_cast<int>(result->parameters.size());
  std::ostringstream msg;
  msg.precision(5);
  if (!result->indices.full_rank) {
    result->status = PlanStatus::kRankDeficient;
    msg << "the best " << N << " poses found do not determine all " << n
        << " parameters; plan more poses or widen the constraints";
  } else {
    result->status = converged ? PlanStatus::kConverged : PlanStatus::kExchangeLimit;
    msg << N << " poses from " << pool_size << " candidates for " << n << " parameters, "
        << planCriterionName(options.criterion) << " " << result->initial_criterion_value
        << " -> " << result->criterion_value << " in " << result->exchanges << " exchanges";
    if (!converged) msg << " (stopped at the exchange limit)";
  }
  result->message = msg.str();
}

}  // namespace

PlanResult planPoses(const KinematicModel& model, const PlanOptions& options,
                     const CandidatePool& pool) {
  options.validate();
  PlanResult result;
  result.criterion = options.criterion;
  result.constraints = describeConstraints(options.constraints);
  result.pool_size = pool.size();
  result.draws = pool.draws;
  if (refuseSmallPool(pool, options.poses, &result)) return result;
  settleParameters(model, options, pool, &result);
  if (refuseProblem(options.poses, &result)) return result;

  const ScaledPool scaled = scaledPool(model, pool, result.parameters);
  result.scales = scaled.scales;
  ExchangeRun best;
  if (!bestRun(model, options, pool, scaled, &result, &best)) return result;
  result.history = best.history;
  result.exchanges = best.exchanges;
  result.initial_criterion_value = best.history.front().criterion;
  result.chosen = best.members;
  evaluateChosen(model, options, pool, scaled, &result);
  settleStatus(options, pool.size(), best.converged, &result);
  return result;
}

nlohmann::json toJson(const PlanResult& plan) {
  const auto finiteOrNull = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  nlohmann::json j;
  j["status"] = planStatusName(plan.status);
  j["message"] = plan.message;
  j["usable"] = plan.usable();
  j["criterion"] = planCriterionName(plan.criterion);
  j["criterion_value"] = finiteOrNull(plan.criterion_value);
  j["initial_criterion_value"] = finiteOrNull(plan.initial_criterion_value);
  j["mean_prediction_variance"] = finiteOrNull(plan.mean_prediction_variance);
  j["exchanges"] = plan.exchanges;
  j["pool_size"] = plan.pool_size;
  j["draws"] = plan.draws;
  j["parameters"] = plan.parameter_names;
  j["identifiability"] = plan.identifiability_message;
  j["constraints"] = plan.constraints;
  j["indices_pool_scaling"] = toJson(plan.indices);
  j["indices_own_scaling"] = toJson(plan.indices_own_scaling);
  nlohmann::json history = nlohmann::json::array();
  for (const PlanIteration& it : plan.history) {
    history.push_back({{"exchange", it.exchange},
                       {"criterion", finiteOrNull(it.criterion)},
                       {"added", it.added},
                       {"removed", it.removed}});
  }
  j["history"] = history;
  nlohmann::json targets = nlohmann::json::array();
  for (size_t i = 0; i < plan.targets.measurements.size(); ++i) {
    const Measurement& m = plan.targets.measurements[i];
    targets.push_back(
        {{"pose", i + 1},
         {"pool_index", plan.chosen[i]},
         {"q", std::vector<double>(m.q.data(), m.q.data() + m.q.size())},
         {"p_nominal_mm", {m.p_world_tcp_mm.x(), m.p_world_tcp_mm.y(), m.p_world_tcp_mm.z()}}});
  }
  j["targets"] = targets;
  j["targets_note"] =
      "q in rad (revolute) and mm (prismatic); p_nominal_mm is the model's "
      "prediction, to be replaced by the measured position";
  return j;
}

}  // namespace kincal
