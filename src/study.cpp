#include "kincal/study.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "kincal/column_scaling.hpp"
#include "kincal/forward_kinematics.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/json_report.hpp"
#include "kincal/jacobian.hpp"
#include "kincal/planning_comparison.hpp"

namespace kincal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Independent generator streams, so that changing one setting (the number of validation poses,
// say) leaves every other draw unchanged.
enum class Stream : std::uint64_t { kTrueError = 1, kPoses = 2, kNoise = 3, kValidation = 4 };

std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// Seed of one calibration: the main one is (seed, 0, 0), sweep trials (seed, points, trial + 1).
std::uint64_t calibrationSeed(std::uint64_t seed, int points, int trial) {
  std::uint64_t h = mix(seed);
  h = mix(h ^ static_cast<std::uint64_t>(points));
  h = mix(h ^ (static_cast<std::uint64_t>(trial) << 20));
  return h;
}

Random streamOf(std::uint64_t calibration_seed, Stream stream) {
  return Random(
      mix(calibration_seed ^ (static_cast<std::uint64_t>(stream) * 0xD1B54A32D192ED03ULL)));
}

// The simulated robot, its measurements and a validation set, for one calibration.
struct Scenario {
  Eigen::VectorXd true_error;
  MeasurementSet data;
  MeasurementSet validation;         // noise-free positions of the true robot
  MeasurementSet validation_offset;  // the same shifted by the noise mean
};

Scenario makeScenario(const KinematicModel& model, const StudyOptions& o, int poses,
                      std::uint64_t calibration_seed) {
  Scenario s;
  Random error_rng = streamOf(calibration_seed, Stream::kTrueError);
  Random pose_rng = streamOf(calibration_seed, Stream::kPoses);
  Random noise_rng = streamOf(calibration_seed, Stream::kNoise);
  Random validation_rng = streamOf(calibration_seed, Stream::kValidation);
  s.true_error = drawParameterErrors(model, o.errors, error_rng);
  s.data = simulateMeasurements(model, s.true_error, randomConfigurations(model, poses, pose_rng),
                                o.noise, noise_rng);
  s.validation = simulateMeasurements(
      model, s.true_error, randomConfigurations(model, o.validation_poses, validation_rng),
      NoiseModel::none(), validation_rng);
  s.validation.source = "validation: " + s.validation.source;
  s.validation_offset = s.validation;
  const double offset = noiseMean(o.noise);
  for (Measurement& m : s.validation_offset.measurements) {
    m.p_world_tcp_mm += Eigen::Vector3d::Constant(offset);
  }
  return s;
}

IdentifiabilityResult identify(const KinematicModel& model, const StudyOptions& o,
                               const MeasurementSet& data,
                               std::vector<NegligibleParameter>* negligible = nullptr) {
  // The analysis sees only what a real campaign would: the nominal model at the chosen poses.
  const Eigen::MatrixXd J = identificationJacobian(model, configurations(data), Rows::kPosition);
  if (negligible != nullptr) {
    // Parameters without effect (j6.theta of a TCP on the flange axis): their columns are zero
    // but for rounding, which the column scaling treats as zero. Listed for the reports.
    const Eigen::VectorXd norms = J.colwise().norm().transpose();
    const double limit = negligibleColumnNorm(norms);
    for (Eigen::Index c = 0; c < norms.size(); ++c) {
      if (!(norms[c] <= limit)) continue;
      negligible->push_back(
          {static_cast<int>(c), model.chain[static_cast<size_t>(c)].parameter_name, norms[c]});
    }
  }
  return analyzeIdentifiability(model, J, defaultFreeParameters(model), o.identifiability,
                                rowsPerPose(Rows::kPosition));
}

OverTrials overTrials(const std::vector<double>& values) {
  OverTrials t;
  t.count = static_cast<int>(values.size());
  if (values.empty()) {
    t.mean = t.std = t.min = t.max = kNaN;
    return t;
  }
  double sum = 0.0;
  t.min = values.front();
  t.max = values.front();
  for (double v : values) {
    sum += v;
    t.min = std::min(t.min, v);
    t.max = std::max(t.max, v);
  }
  t.mean = sum / static_cast<double>(values.size());
  double deviation = 0.0;
  for (double v : values) deviation += (v - t.mean) * (v - t.mean);
  t.std = std::sqrt(deviation / static_cast<double>(values.size()));
  return t;
}

SweepTrial runTrial(const KinematicModel& model, const StudyOptions& o, int points, int trial) {
  SweepTrial t;
  t.points = points;
  t.trial = trial;
  t.seed = calibrationSeed(o.seed, points, trial + 1);
  const Scenario s = makeScenario(model, o, points, t.seed);
  const IdentifiabilityResult ident = identify(model, o, s.data);
  t.parameters_kept = static_cast<int>(ident.identifiable.size());
  t.condition_final = ident.condition_final;
  const CalibrationResult c = calibrate(model, s.data, ident.identifiable, o.solver);
  t.status = c.status;
  t.usable = c.usable();
  t.message = c.message;
  t.iterations = c.iterations;
  t.fit = c.final;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(model));
  t.validation_nominal = positionErrors(model, zero, s.validation);
  if (t.usable) {
    t.validation = positionErrors(model, c.error, s.validation);
    t.validation_offset_removed = positionErrors(model, c.error, s.validation_offset);
  }
  return t;
}

SweepRow summarize(int points, const std::vector<SweepTrial>& trials) {
  SweepRow row;
  row.points = points;
  std::vector<double> kept, condition, fit_mean, fit_max, val_mean, val_max, off_mean, off_max,
      nominal;
  for (const SweepTrial& t : trials) {
    if (t.points != points) continue;
    ++row.trials;
    if (!t.usable) {
      ++row.unusable;
      row.failures.push_back("trial " + std::to_string(t.trial) + ": " + statusName(t.status) +
                             ": " + t.message);
      continue;
    }
    ++row.usable;
    if (t.status == SolverStatus::kConverged) ++row.converged;
    if (t.status == SolverStatus::kIterationLimit) ++row.iteration_limit;
    kept.push_back(t.parameters_kept);
    condition.push_back(t.condition_final);
    fit_mean.push_back(t.fit.mean_mm);
    fit_max.push_back(t.fit.max_mm);
    val_mean.push_back(t.validation.mean_mm);
    val_max.push_back(t.validation.max_mm);
    off_mean.push_back(t.validation_offset_removed.mean_mm);
    off_max.push_back(t.validation_offset_removed.max_mm);
    nominal.push_back(t.validation_nominal.mean_mm);
  }
  row.parameters_kept = overTrials(kept);
  row.condition_final = overTrials(condition);
  row.fit_mean_mm = overTrials(fit_mean);
  row.fit_max_mm = overTrials(fit_max);
  row.validation_mean_mm = overTrials(val_mean);
  row.validation_max_mm = overTrials(val_max);
  row.validation_offset_removed_mean_mm = overTrials(off_mean);
  row.validation_offset_removed_max_mm = overTrials(off_max);
  row.nominal_validation_mean_mm = overTrials(nominal);
  return row;
}

// Errors after every iteration of the main calibration. The solver keeps statistics against
// the measurements only; the parameters after iteration k are those of the same, deterministic
// solve stopped after k iterations, which gives the errors against the true robot too.
std::vector<IterationErrors> iterationErrors(const KinematicModel& model, const StudyOptions& o,
                                             const Scenario& s, const CalibrationResult& c) {
  std::vector<IterationErrors> out;
  Eigen::VectorXd error = Eigen::VectorXd::Zero(parameterCount(model));
  for (const IterationRecord& record : c.history) {
    if (record.iteration > 0 && record.accepted) {
      SolverOptions stopped = o.solver;
      stopped.max_iterations = record.iteration;
      error = calibrate(model, s.data, c.parameters, stopped).error;
    }
    IterationErrors e;
    e.iteration = record.iteration;
    e.accepted = record.accepted;
    e.mu = record.mu;
    e.vs_measured = record.errors;
    e.validation = positionErrors(model, error, s.validation);
    e.validation_offset_removed = positionErrors(model, error, s.validation_offset);
    out.push_back(e);
  }
  return out;
}

nlohmann::json number(double x) {
  if (std::isfinite(x)) return x;
  return nullptr;
}

nlohmann::json toJson(const OverTrials& t) {
  return {{"mean", number(t.mean)},
          {"std", number(t.std)},
          {"min", number(t.min)},
          {"max", number(t.max)},
          {"count", t.count}};
}

std::string fixed(double x, int digits) {
  if (std::isnan(x)) return "n/a";
  if (std::isinf(x)) return "inf";
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << x;
  return out.str();
}

std::string general(double x, int digits = 3) {
  if (std::isnan(x)) return "n/a";
  if (std::isinf(x)) return "inf";
  std::ostringstream out;
  out << std::setprecision(digits) << x;
  return out.str();
}

// "uniform [0, 1] mm", "gaussian sigma 0.1 mm", "none": short enough for a figure's subtitle.
std::string shortNoise(const NoiseModel& noise) {
  switch (noise.kind) {
    case NoiseModel::Kind::kNone:
      return "none";
    case NoiseModel::Kind::kUniform:
      return "uniform [" + general(noise.a) + ", " + general(noise.b) + "] mm";
    case NoiseModel::Kind::kGaussian:
      return "gaussian sigma " + general(noise.a) + " mm";
  }
  return noise.describe();
}

// Upper bound of a linear y axis leaving room above the data (and error bars) for the legend.
double headroom(const Figure& f, double factor) {
  double largest = 0.0;
  for (const FigureSeries& s : f.series) {
    for (size_t i = 0; i < s.y.size(); ++i) {
      const double top = s.y[i] + (s.y_error.empty() ? 0.0 : s.y_error[i]);
      if (std::isfinite(top)) largest = std::max(largest, top);
    }
  }
  if (!(largest > 0.0)) return 1.0;
  const double raw = largest * factor;
  const double step = std::pow(10.0, std::floor(std::log10(raw))) / 2.0;
  return std::ceil(raw / step) * step;
}

}  // namespace

double noiseMean(const NoiseModel& noise) {
  return noise.kind == NoiseModel::Kind::kUniform ? 0.5 * (noise.a + noise.b) : 0.0;
}

NoiseModel centeredNoise(const NoiseModel& noise) {
  if (noise.kind != NoiseModel::Kind::kUniform) return noise;
  const double mean = noiseMean(noise);
  return NoiseModel::uniform(noise.a - mean, noise.b - mean);
}

PlanningComparisonOptions planningComparisonOptions(const StudyOptions& o) {
  PlanningComparisonOptions c;
  c.pose_counts = o.planning.pose_counts;
  c.trials = o.planning.trials;
  c.seed = o.seed;
  c.plan.criterion = o.planning.criterion;
  c.plan.candidates = o.planning.candidates;
  c.plan.random_restarts = o.planning.random_restarts;
  c.plan.identifiability = o.identifiability;
  c.errors = o.errors;
  c.noise = centeredNoise(o.noise);
  c.validation_poses = o.validation_poses;
  c.solver = o.solver;
  return c;
}

void StudyOptions::validate() const {
  if (poses < 1)
    throw InputError("study: poses must be at least 1 (got " + std::to_string(poses) + ")");
  if (validation_poses < 1) {
    throw InputError("study: validation poses must be at least 1 (got " +
                     std::to_string(validation_poses) + ")");
  }
  if (trials < 1)
    throw InputError("study: trials must be at least 1 (got " + std::to_string(trials) + ")");
  for (int n : point_counts) {
    if (n < 1)
      throw InputError("study: every point count must be at least 1 (got " + std::to_string(n) +
                       ")");
  }
  for (size_t i = 1; i < point_counts.size(); ++i) {
    if (!(point_counts[i] > point_counts[i - 1])) {
      throw InputError("study: point counts must be strictly increasing");
    }
  }
  if (!(errors.length_mm >= 0.0 && std::isfinite(errors.length_mm)) ||
      !(errors.angle_rad >= 0.0 && std::isfinite(errors.angle_rad))) {
    throw InputError("study: parameter error bounds must be finite and not negative");
  }
  if (!(std::isfinite(noise.a) && std::isfinite(noise.b))) {
    throw InputError("study: the noise model's values must be finite");
  }
  if (noise.kind == NoiseModel::Kind::kUniform && !(noise.a <= noise.b)) {
    throw InputError("study: uniform noise needs lower <= upper bound");
  }
  if (noise.kind == NoiseModel::Kind::kGaussian && !(noise.a >= 0.0)) {
    throw InputError("study: gaussian noise needs sigma >= 0");
  }
  identifiability.validate();
  solver.validate();
  if (planning.run) {
    for (size_t i = 1; i < planning.pose_counts.size(); ++i) {
      if (!(planning.pose_counts[i] > planning.pose_counts[i - 1])) {
        throw InputError("study: the pose counts of the planning comparison must be strictly "
                         "increasing");
      }
    }
    if (planning.random_restarts < 0) {
      throw InputError("study: the planner's random restarts must not be negative");
    }
    planningComparisonOptions(*this).validate();
  }
}

StudyResult runStudy(const KinematicModel& model, const StudyOptions& options,
                     const std::function<void(int done, int total)>& progress,
                     const std::function<void(int done, int total)>& planning_progress) {
  options.validate();
  validateModel(model);
  StudyResult r;
  r.options = options;
  r.model_name = model.name;
  r.noise_mean_mm = noiseMean(options.noise);

  // The main calibration at `poses` points: Figs 2, 4 and 5.
  const Scenario s =
      makeScenario(model, options, options.poses, calibrationSeed(options.seed, 0, 0));
  r.true_error = s.true_error;
  r.measurements = s.data;
  r.identifiability = identify(model, options, s.data, &r.negligible);
  r.calibration = calibrate(model, s.data, r.identifiability.identifiable, options.solver);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(model));
  const Eigen::VectorXd& fitted =
      r.calibration.error.size() == zero.size() ? r.calibration.error : zero;
  r.validation_before = positionErrors(model, zero, s.validation);
  r.validation_after = positionErrors(model, fitted, s.validation);
  r.validation_after_offset_removed = positionErrors(model, fitted, s.validation_offset);
  const Eigen::Vector3d offset = Eigen::Vector3d::Constant(r.noise_mean_mm);
  for (const Measurement& m : s.data.measurements) {
    PointDeviation p;
    p.q = m.q;
    const Eigen::Vector3d nominal = forwardKinematics(model, m.q).translation();
    const Eigen::Vector3d truth = forwardKinematics(model, m.q, s.true_error).translation();
    const Eigen::Vector3d calibrated = forwardKinematics(model, m.q, fitted).translation();
    p.nominal_vs_measured_mm = (m.p_world_tcp_mm - nominal).norm();
    p.vs_measured_mm = (m.p_world_tcp_mm - calibrated).norm();
    p.vs_true_mm = (truth - calibrated).norm();
    p.vs_true_offset_removed_mm = (truth + offset - calibrated).norm();
    r.points.push_back(p);
  }
  r.iterations = iterationErrors(model, options, s, r.calibration);

  // The sweep: Fig. 3.
  const int total = static_cast<int>(options.point_counts.size()) * options.trials;
  int done = 0;
  if (progress && total > 0) progress(0, total);
  for (int points : options.point_counts) {
    for (int trial = 0; trial < options.trials; ++trial) {
      r.trials.push_back(runTrial(model, options, points, trial));
      ++done;
      if (progress) progress(done, total);
    }
    r.sweep.push_back(summarize(points, r.trials));
  }

  // Planned against random poses: Fig. 6.
  if (options.planning.run) {
    if (planning_progress) planning_progress(0, options.planning.trials);
    r.planning = comparePlannedWithRandom(model, planningComparisonOptions(options),
                                          planning_progress);
  }
  return r;
}

nlohmann::json toJson(const StudyResult& r, const KinematicModel& model) {
  const StudyOptions& o = r.options;
  nlohmann::json report;
  report["kincal_study"] = 1;
  report["model"] = r.model_name;
  report["model_description"] = model.description;
  report["units"] = {{"length", "mm"}, {"angle", "rad"}};
  report["options"] = {{"seed", o.seed},
                       {"poses", o.poses},
                       {"validation_poses", o.validation_poses},
                       {"point_counts", o.point_counts},
                       {"trials_per_point_count", o.trials},
                       {"length_error_mm", o.errors.length_mm},
                       {"angle_error_rad", o.errors.angle_rad},
                       {"noise", o.noise.describe()},
                       {"noise_mean_mm_per_axis", r.noise_mean_mm},
                       {"condition_threshold", o.identifiability.condition_threshold},
                       {"column_scaling", columnScalingName(o.identifiability.scaling)},
                       {"solver",
                        {{"mu0", o.solver.mu0},
                         {"lambda", o.solver.lambda},
                         {"max_iterations", o.solver.max_iterations},
                         {"scaling", columnScalingName(o.solver.scaling)}}},
                       {"planning",
                        {{"run", o.planning.run},
                         {"pose_counts", o.planning.pose_counts},
                         {"trials", o.planning.trials},
                         {"candidates", o.planning.candidates},
                         {"criterion", planCriterionName(o.planning.criterion)},
                         {"random_restarts", o.planning.random_restarts},
                         {"noise", centeredNoise(o.noise).describe()}}}};
  report["error_kinds"] = {
      {"vs_measured",
       "|measured - modelled| on the poses used for the fit (includes the measurement noise); "
       "what the paper plots"},
      {"validation",
       "|true robot - modelled| on independent validation poses, noise-free: the accuracy of "
       "the calibrated model"},
      {"validation_offset_removed",
       "|true robot + noise mean - modelled| on the validation poses: the identification error "
       "without the constant offset that noise with a non-zero mean puts into the base "
       "translation"}};

  // Main calibration.
  nlohmann::json parameters = nlohmann::json::array();
  for (int k = 0; k < parameterCount(model); ++k) {
    const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
    const bool kept =
        std::find(r.identifiability.identifiable.begin(), r.identifiability.identifiable.end(),
                  k) != r.identifiability.identifiable.end();
    parameters.push_back(
        {{"name", t.parameter_name},
         {"unit", parameterUnit(t.motion)},
         {"true_error", r.true_error[k]},
         {"identified", kept},
         {"identified_error",
          r.calibration.error.size() > k ? nlohmann::json(r.calibration.error[k]) : nullptr}});
  }
  nlohmann::json curve = nlohmann::json::array();
  for (const EliminationStep& step : r.identifiability.steps) {
    curve.push_back({{"parameters", step.parameters_before},
                     {"condition", number(step.condition_before)},
                     {"removed_next", step.name},
                     {"exactly_redundant", step.exactly_redundant}});
  }
  curve.push_back({{"parameters", r.identifiability.identifiable.size()},
                   {"condition", number(r.identifiability.condition_final)},
                   {"removed_next", nullptr},
                   {"exactly_redundant", false}});
  nlohmann::json points = nlohmann::json::array();
  for (size_t i = 0; i < r.points.size(); ++i) {
    const PointDeviation& p = r.points[i];
    points.push_back({{"point", i + 1},
                      {"q_rad", std::vector<double>(p.q.data(), p.q.data() + p.q.size())},
                      {"nominal_vs_measured_mm", p.nominal_vs_measured_mm},
                      {"vs_measured_mm", p.vs_measured_mm},
                      {"vs_true_mm", p.vs_true_mm},
                      {"vs_true_offset_removed_mm", p.vs_true_offset_removed_mm}});
  }
  nlohmann::json iterations = nlohmann::json::array();
  for (const IterationErrors& e : r.iterations) {
    iterations.push_back({{"iteration", e.iteration},
                          {"accepted", e.accepted},
                          {"mu", e.mu},
                          {"vs_measured", toJson(e.vs_measured)},
                          {"validation", toJson(e.validation)},
                          {"validation_offset_removed", toJson(e.validation_offset_removed)}});
  }
  nlohmann::json negligible = nlohmann::json::array();
  for (const NegligibleParameter& p : r.negligible) {
    negligible.push_back({{"name", p.name}, {"column_norm", p.column_norm}});
  }
  report["calibration"] = {
      {"poses", r.measurements.size()},
      {"negligible_columns", negligible},
      {"negligible_columns_note",
       "parameters whose Jacobian column is zero but for rounding (norm at most "
       "kNegligibleColumnRatio times the largest column's): they have no effect on the measured "
       "positions, and the column scaling leaves them unscaled so that the analysis removes them"},
      {"parameters", parameters},
      {"identifiability", toJson(r.identifiability)},
      {"condition_curve", curve},
      {"solver", toJson(r.calibration, model)},
      {"fit_before", toJson(r.calibration.initial)},
      {"fit_after", toJson(r.calibration.final)},
      {"validation_before", toJson(r.validation_before)},
      {"validation_after", toJson(r.validation_after)},
      {"validation_after_offset_removed", toJson(r.validation_after_offset_removed)},
      {"points", points},
      {"iterations", iterations}};

  // Sweep.
  nlohmann::json rows = nlohmann::json::array();
  for (const SweepRow& row : r.sweep) {
    rows.push_back(
        {{"points", row.points},
         {"trials", row.trials},
         {"usable", row.usable},
         {"converged", row.converged},
         {"iteration_limit", row.iteration_limit},
         {"unusable", row.unusable},
         {"failures", row.failures},
         {"parameters_kept", toJson(row.parameters_kept)},
         {"condition_final", toJson(row.condition_final)},
         {"fit_mean_mm", toJson(row.fit_mean_mm)},
         {"fit_max_mm", toJson(row.fit_max_mm)},
         {"validation_mean_mm", toJson(row.validation_mean_mm)},
         {"validation_max_mm", toJson(row.validation_max_mm)},
         {"validation_offset_removed_mean_mm", toJson(row.validation_offset_removed_mean_mm)},
         {"validation_offset_removed_max_mm", toJson(row.validation_offset_removed_max_mm)},
         {"nominal_validation_mean_mm", toJson(row.nominal_validation_mean_mm)}});
  }
  nlohmann::json trials = nlohmann::json::array();
  for (const SweepTrial& t : r.trials) {
    trials.push_back({{"points", t.points},
                      {"trial", t.trial},
                      {"seed", t.seed},
                      {"status", statusName(t.status)},
                      {"usable", t.usable},
                      {"message", t.message},
                      {"iterations", t.iterations},
                      {"parameters_kept", t.parameters_kept},
                      {"condition_final", number(t.condition_final)},
                      {"fit_mean_mm", t.fit.mean_mm},
                      {"fit_max_mm", t.fit.max_mm},
                      {"validation_mean_mm", t.usable ? number(t.validation.mean_mm) : nullptr},
                      {"validation_max_mm", t.usable ? number(t.validation.max_mm) : nullptr},
                      {"validation_offset_removed_mean_mm",
                       t.usable ? number(t.validation_offset_removed.mean_mm) : nullptr},
                      {"nominal_validation_mean_mm", t.validation_nominal.mean_mm}});
  }
  report["sweep"] = {
      {"note",
       "each trial draws its own true robot, poses, noise and validation poses, analyses "
       "identifiability for its own poses and calibrates; statistics are over usable trials, "
       "std is the population standard deviation over trials"},
      {"rows", rows},
      {"trials", trials}};

  // Planned against random poses (Fig. 6).
  if (r.planning) {
    nlohmann::json planning = toJson(*r.planning);
    planning["note"] =
        "comparePlannedWithRandom: for each trial a true robot, a candidate pool and validation "
        "poses; for each N, N planned poses and N poses drawn at random from the pool are "
        "measured with the noise below, calibrated with the same identifiable parameters and "
        "checked against the noise-free true robot; means over trials, spread = standard "
        "deviation over trials of the mean error";
    planning["noise_note"] =
        "the study's noise less its mean: a constant offset is absorbed by the base translation "
        "whatever the poses";
    planning["reference_random_poses"] = kStudyReferenceRandomPoses;
    report["planning"] = planning;
  } else {
    report["planning"] = nullptr;
  }
  return report;
}

std::string summaryText(const StudyResult& r, const KinematicModel& model) {
  const StudyOptions& o = r.options;
  const IdentifiabilityResult& id = r.identifiability;
  std::ostringstream out;
  out << "kincal study: " << r.model_name
      << (model.description.empty() ? "" : " (" + model.description + ")") << ", seed " << o.seed
      << "\n";
  out << "  true errors uniform in +-" << general(o.errors.length_mm) << " mm / +-"
      << general(o.errors.angle_rad) << " rad; noise " << o.noise.describe();
  if (r.noise_mean_mm != 0.0) out << " (mean " << general(r.noise_mean_mm) << " mm per axis)";
  out << "\n\n";
  out << "Identifiability (" << r.measurements.size() << " poses, " << id.equations
      << " equations, threshold " << general(o.identifiability.condition_threshold) << "):\n";
  out << "  " << id.identifiable.size() << " of " << id.candidates.size()
      << " parameters kept; k(J) scaled " << general(id.condition_initial) << " -> "
      << general(id.condition_final) << " (unscaled " << general(id.condition_unscaled)
      << "); numerical rank " << id.numerical_rank << "\n";
  for (const NegligibleParameter& p : r.negligible) {
    out << "  (" << p.name << ": Jacobian column of norm " << general(p.column_norm)
        << ": zero but for rounding, no effect on the measured positions)\n";
  }
  for (const EliminationStep& step : id.steps) {
    out << "  - " << step.name << (step.exactly_redundant ? " [exact]" : "") << ": k "
        << general(step.condition_before) << " -> " << general(step.condition_after) << "; "
        << step.explanation << "\n";
  }
  out << "\nCalibration (" << r.measurements.size() << " poses, " << id.identifiable.size()
      << " parameters): " << statusName(r.calibration.status) << " after "
      << r.calibration.iterations << " iterations\n";
  out << "  against the measurements:  mean " << fixed(r.calibration.initial.mean_mm, 3) << " -> "
      << fixed(r.calibration.final.mean_mm, 3) << " mm, max "
      << fixed(r.calibration.initial.max_mm, 3) << " -> " << fixed(r.calibration.final.max_mm, 3)
      << " mm\n";
  out << "  against the true robot (" << o.validation_poses << " validation poses): mean "
      << fixed(r.validation_before.mean_mm, 3) << " -> " << fixed(r.validation_after.mean_mm, 3)
      << " mm, max " << fixed(r.validation_before.max_mm, 3) << " -> "
      << fixed(r.validation_after.max_mm, 3) << " mm\n";
  if (r.noise_mean_mm != 0.0) {
    out << "  against the true robot, noise-mean offset removed: mean "
        << fixed(r.validation_after_offset_removed.mean_mm, 3) << " mm, max "
        << fixed(r.validation_after_offset_removed.max_mm, 3) << " mm\n";
  }
  if (!r.calibration.usable()) {
    out << "  WARNING: the calibration is not usable: " << r.calibration.message << "\n";
  }
  if (!r.sweep.empty()) {
    const bool offset = r.noise_mean_mm != 0.0;
    out << "\nAccuracy against the number of points (" << o.trials << " trials each, "
        << o.validation_poses << " validation poses; mean +- std over usable trials, mm):\n";
    out << "  fit = against the measurements; true = against the true robot"
        << (offset ? "; true-offset = against the true robot, noise-mean offset removed" : "")
        << "\n";
    auto cell = [](const std::string& text, int width) {
      std::ostringstream c;
      c << std::left << std::setw(width) << text;
      return c.str();
    };
    auto pm = [&](const OverTrials& t) {
      return cell(fixed(t.mean, 3) + " +- " + fixed(t.std, 3), 16);
    };
    out << "  " << cell("points", 8) << cell("kept", 6) << cell("k(J)", 8) << cell("fit mean", 16)
        << cell("fit max", 16) << cell("true mean", 16) << cell("true max", 16)
        << (offset ? cell("true-offset mean", 18) : "") << "unusable\n";
    for (const SweepRow& row : r.sweep) {
      out << "  " << cell(std::to_string(row.points), 8)
          << cell(fixed(row.parameters_kept.mean, 1), 6)
          << cell(general(row.condition_final.mean, 3), 8) << pm(row.fit_mean_mm)
          << pm(row.fit_max_mm) << pm(row.validation_mean_mm) << pm(row.validation_max_mm)
          << (offset ? cell(fixed(row.validation_offset_removed_mean_mm.mean, 3) + " +- " +
                                fixed(row.validation_offset_removed_mean_mm.std, 3),
                            18)
                     : "")
          << row.unusable << "/" << row.trials << "\n";
      for (const std::string& f : row.failures) out << "      unusable " << f << "\n";
    }
  }
  if (r.planning) {
    const PlanningComparisonResult& p = *r.planning;
    auto cell = [](const std::string& text, int width) {
      std::ostringstream c;
      c << std::left << std::setw(width) << text;
      return c.str();
    };
    out << "\nPlanned against random poses (Fig. 6; " << p.trials << " trials, criterion "
        << p.criterion << ", " << o.planning.candidates << " candidates, " << p.parameters.size()
        << " parameters; noise " << p.noise << ", the study's without its mean; "
        << o.validation_poses << " validation poses):\n";
    out << "  mean error against the true robot +- spread over trials, mm (uncalibrated "
        << fixed(p.uncalibrated_mean_mm, 3) << " mm)\n";
    out << "  " << cell("poses", 8) << cell("random", 18) << cell("planned", 18)
        << cell("planned/random", 16) << "unusable random/planned\n";
    for (const PlanningComparisonRow& row : p.rows) {
      out << "  " << cell(std::to_string(row.poses), 8)
          << cell(fixed(row.random_mean_mm, 3) + " +- " + fixed(row.random_spread_mm, 3), 18)
          << cell(fixed(row.planned_mean_mm, 3) + " +- " + fixed(row.planned_spread_mm, 3), 18)
          << cell(fixed(row.planned_mean_mm / row.random_mean_mm, 2), 16) << row.random_unusable
          << "/" << row.planned_unusable << "\n";
    }
    const auto reference = std::find_if(
        p.rows.begin(), p.rows.end(),
        [](const PlanningComparisonRow& row) { return row.poses == kStudyReferenceRandomPoses; });
    const int matching = p.plannedPosesMatching(kStudyReferenceRandomPoses);
    if (reference == p.rows.end()) {
      out << "  (" << kStudyReferenceRandomPoses << " random poses not compared)\n";
    } else if (matching < 0) {
      out << "  planned poses needed to match " << kStudyReferenceRandomPoses
          << " random poses: more than " << p.rows.back().poses << " (none of those compared)\n";
    } else {
      const auto match = std::find_if(
          p.rows.begin(), p.rows.end(),
          [matching](const PlanningComparisonRow& row) { return row.poses == matching; });
      out << "  planned poses needed to match " << kStudyReferenceRandomPoses
          << " random poses: " << matching << " (" << fixed(match->planned_mean_mm, 3)
          << " mm against " << fixed(reference->random_mean_mm, 3) << " mm)\n";
    }
  }
  return out.str();
}

std::vector<StudyFigure> studyFigures(const StudyResult& r) {
  std::vector<StudyFigure> figures;
  const std::string model = r.model_name;
  const std::string setup = model + ", seed " + std::to_string(r.options.seed) + ", " +
                            std::to_string(r.measurements.size()) + " poses, noise " +
                            shortNoise(r.options.noise);
  const std::string blue = "#1f77b4", red = "#d62728", green = "#2ca02c", grey = "#7f7f7f",
                    orange = "#ff7f0e", purple = "#9467bd";
  const bool offset = r.noise_mean_mm != 0.0;

  {  // Fig. 2
    Figure f;
    f.title = "Fig. 2: condition number of the scaled Jacobian during parameter elimination";
    f.subtitle = setup + "; label: the parameter removed next";
    f.x.label = "number of parameters in the model";
    f.y.label = "condition number k(J) = S_1 / S_r (column-scaled)";
    f.y.log_scale = true;
    f.legend = "right center";
    FigureSeries k;
    k.name = "k(J) of the parameters still in the model";
    k.color = blue;
    k.point_type = 7;
    for (const EliminationStep& step : r.identifiability.steps) {
      k.x.push_back(step.parameters_before);
      k.y.push_back(step.condition_before);
      k.labels.push_back(step.name);
    }
    k.x.push_back(static_cast<double>(r.identifiability.identifiable.size()));
    k.y.push_back(r.identifiability.condition_final);
    k.labels.push_back("k = " + general(r.identifiability.condition_final));
    // An infinite k (a singular value exactly zero, or so small that k exceeds 1e20, far beyond
    // the 1/eps = 4.5e15 that double precision resolves) is drawn at the top edge.
    constexpr double kResolvable = 1e20;
    double largest = r.options.identifiability.condition_threshold;
    for (double y : k.y) {
      if (y < kResolvable) largest = std::max(largest, y);
    }
    const double top = std::pow(10.0, std::ceil(std::log10(largest)) + 2.0);
    FigureSeries infinite;
    infinite.name = "k(J) infinite (S_r = 0 to rounding), drawn at the top";
    infinite.style = SeriesStyle::kPoints;
    infinite.color = purple;
    infinite.point_type = 9;
    for (size_t i = 0; i < k.y.size(); ++i) {
      if (k.y[i] < kResolvable) continue;
      infinite.x.push_back(k.x[i]);
      infinite.y.push_back(top / 10.0);
      infinite.labels.push_back(k.labels[i]);
      k.y[i] = top / 10.0;  // keeps the line continuous
    }
    f.y.min = std::pow(
        10.0, std::floor(std::log10(std::min(r.options.identifiability.condition_threshold,
                                             r.identifiability.condition_final >= 1.0 &&
                                                     r.identifiability.condition_final < kResolvable
                                                 ? r.identifiability.condition_final
                                                 : largest))) -
                  1.0);
    f.y.max = top;
    const double lo = k.x.back() - 0.5, hi = k.x.front() + 0.5;
    f.x.min = lo;
    f.x.max = hi;
    f.x.tick_step = hi - lo <= 21 ? 1.0 : hi - lo <= 50 ? 2.0 : 5.0;
    f.series.push_back(k);
    if (!infinite.x.empty()) f.series.push_back(infinite);
    FigureSeries threshold;
    threshold.name = "threshold " + general(r.options.identifiability.condition_threshold);
    threshold.style = SeriesStyle::kLines;
    threshold.color = red;
    threshold.dashed = true;
    threshold.x = {lo, hi};
    threshold.y = {r.options.identifiability.condition_threshold,
                   r.options.identifiability.condition_threshold};
    f.series.push_back(threshold);
    figures.push_back({"fig2_condition_number", f});
  }

  if (!r.sweep.empty()) {  // Fig. 3
    Figure f;
    f.title = "Fig. 3: position error after calibration against the number of measurement points";
    f.subtitle = model + ", " + std::to_string(r.options.trials) + " trials per count, noise " +
                 shortNoise(r.options.noise) + "; error bars: std over trials; true robot: " +
                 std::to_string(r.options.validation_poses) + " validation poses";
    f.x.label = "number of measurement points";
    f.y.label = "position error (mm)";
    f.x.tick_step = 10.0;
    f.x.min = r.sweep.front().points - 5.0;
    f.x.max = r.sweep.back().points + 5.0;
    f.y.min = 0.0;
    auto series = [&](const std::string& name, const std::string& color, bool dashed, double dx,
                      int point_type, OverTrials SweepRow::*member) {
      FigureSeries s;
      s.name = name;
      s.color = color;
      s.dashed = dashed;
      s.point_type = point_type;
      s.style = SeriesStyle::kErrorLines;
      s.x_shift = dx;
      for (const SweepRow& row : r.sweep) {
        s.x.push_back(row.points);
        s.y.push_back((row.*member).mean);
        s.y_error.push_back((row.*member).std);
      }
      return s;
    };
    f.series.push_back(
        series("max, against the true robot", red, false, 0.4, 9, &SweepRow::validation_max_mm));
    f.series.push_back(
        series("mean, against the true robot", blue, false, 0.4, 7, &SweepRow::validation_mean_mm));
    if (offset) {
      f.series.push_back(series("mean, against the true robot, noise-mean offset removed", grey,
                                false, 0.0, 5, &SweepRow::validation_offset_removed_mean_mm));
    }
    f.series.push_back(series("max, against the measurements (fit residual)", orange, true, -0.4, 8,
                              &SweepRow::fit_max_mm));
    f.series.push_back(series("mean, against the measurements (fit residual)", green, true, -0.4, 4,
                              &SweepRow::fit_mean_mm));
    f.y.max = headroom(f, 1.5);
    figures.push_back({"fig3_accuracy_vs_points", f});
  }

  {  // Fig. 4
    Figure f;
    f.title = "Fig. 4: TCP deviation at each measurement point after calibration";
    f.subtitle = setup + ", " + std::to_string(r.identifiability.identifiable.size()) +
                 " parameters identified";
    f.x.label = "measurement point";
    f.y.label = "TCP position deviation (mm)";
    f.x.min = 0.0;
    f.x.max = static_cast<double>(r.points.size()) + 1.0;
    f.y.min = 0.0;
    f.x.tick_step = r.points.size() > 40 ? 10.0 : 2.0;
    FigureSeries measured, truth, removed;
    measured.style = SeriesStyle::kBoxes;
    measured.color = blue;
    measured.line_width = 1.0;
    truth.color = red;
    truth.point_type = 7;
    removed.color = grey;
    removed.dashed = true;
    removed.point_type = 6;
    double truth_max = 0.0, removed_max = 0.0;
    for (size_t i = 0; i < r.points.size(); ++i) {
      const double x = static_cast<double>(i + 1);
      measured.x.push_back(x);
      measured.y.push_back(r.points[i].vs_measured_mm);
      truth.x.push_back(x);
      truth.y.push_back(r.points[i].vs_true_mm);
      truth_max = std::max(truth_max, r.points[i].vs_true_mm);
      removed.x.push_back(x);
      removed.y.push_back(r.points[i].vs_true_offset_removed_mm);
      removed_max = std::max(removed_max, r.points[i].vs_true_offset_removed_mm);
    }
    measured.name =
        "against the measurements (max " + fixed(r.calibration.final.max_mm, 2) + " mm)";
    truth.name = "against the true robot (max " + fixed(truth_max, 2) + " mm)";
    removed.name =
        "against the true robot, noise-mean offset removed (max " + fixed(removed_max, 2) + " mm)";
    f.series.push_back(measured);
    f.series.push_back(truth);
    if (offset) f.series.push_back(removed);
    f.y.max = headroom(f, 1.45);
    figures.push_back({"fig4_tcp_deviation", f});
  }

  if (!r.iterations.empty()) {  // Fig. 5 (absent when the solver could not start)
    Figure f;
    f.title = "Fig. 5: position error at each Levenberg-Marquardt iteration";
    f.subtitle = setup + "; a rejected step repeats the previous values";
    f.x.label = "iteration (0: the nominal model)";
    f.y.label = "position error (mm)";
    f.y.log_scale = true;
    f.x.min = -0.5;
    f.x.max = r.iterations.empty() ? 1.0 : r.iterations.back().iteration + 0.5;
    f.x.tick_step = f.x.max.value() <= 20 ? 1.0 : 5.0;
    auto series = [&](const std::string& name, const std::string& color, bool dashed, int pt,
                      auto value) {
      FigureSeries s;
      s.name = name;
      s.color = color;
      s.dashed = dashed;
      s.point_type = pt;
      for (const IterationErrors& e : r.iterations) {
        s.x.push_back(e.iteration);
        s.y.push_back(value(e));
      }
      return s;
    };
    f.series.push_back(series("max, against the measurements", red, false, 9,
                              [](const IterationErrors& e) { return e.vs_measured.max_mm; }));
    f.series.push_back(series("mean, against the measurements", blue, false, 7,
                              [](const IterationErrors& e) { return e.vs_measured.mean_mm; }));
    f.series.push_back(series("std, against the measurements", green, false, 5,
                              [](const IterationErrors& e) { return e.vs_measured.std_mm; }));
    f.series.push_back(series("mean, against the true robot (validation poses)", purple, true, 6,
                              [](const IterationErrors& e) { return e.validation.mean_mm; }));
    if (offset) {
      f.series.push_back(
          series("mean, against the true robot, noise-mean offset removed", grey, true, 4,
                 [](const IterationErrors& e) { return e.validation_offset_removed.mean_mm; }));
    }
    // Room above the curves for the legend: 0.6 decades over the largest value.
    double largest = 0.0, smallest = std::numeric_limits<double>::infinity();
    for (const FigureSeries& s : f.series) {
      for (double y : s.y) {
        if (!(y > 0.0) || !std::isfinite(y)) continue;
        largest = std::max(largest, y);
        smallest = std::min(smallest, y);
      }
    }
    if (largest > 0.0) {
      f.y.max = std::pow(10.0, std::log10(largest) + 0.6);
      f.y.min = std::pow(10.0, std::floor(std::log10(smallest)));
    }
    figures.push_back({"fig5_iterations", f});
  }

  if (r.planning && !r.planning->rows.empty()) {  // Fig. 6
    const PlanningComparisonResult& p = *r.planning;
    Figure f = planningComparisonFigure(p);
    f.title = "Fig. 6: position error after calibration against the number of poses, random and "
              "planned";
    f.subtitle = model + ", " + std::to_string(p.trials) + " trials, " +
                 std::to_string(r.options.planning.candidates) + " candidates, criterion " +
                 p.criterion + ", noise " + shortNoise(centeredNoise(r.options.noise)) +
                 "; error bars: std over trials";
    f.x.label = "number of measured poses";
    f.y.label = "mean position error against the true robot (mm)";
    const double lo = p.rows.front().poses, hi = p.rows.back().poses;
    const double margin = std::max(1.0, 0.04 * (hi - lo));
    f.x.min = lo - margin;
    f.x.max = hi + margin;
    f.x.tick_step = hi - lo <= 25 ? 2.0 : hi - lo <= 60 ? 5.0 : 10.0;
    const int matching = p.plannedPosesMatching(kStudyReferenceRandomPoses);
    for (const PlanningComparisonRow& row : p.rows) {
      if (row.poses != matching) continue;
      FigureSeries mark;
      mark.name = "fewest planned poses as accurate as " +
                  std::to_string(kStudyReferenceRandomPoses) + " random: " +
                  std::to_string(matching);
      mark.style = SeriesStyle::kPoints;
      mark.color = green;
      mark.point_type = 6;
      mark.x = {static_cast<double>(row.poses)};
      mark.y = {row.planned_mean_mm};
      f.series.push_back(mark);
    }
    // A linear axis from 0, as in Fig. 3: the curves span less than a decade.
    f.y.log_scale = false;
    f.y.min = 0.0;
    f.y.max = headroom(f, 1.5);
    figures.push_back({"fig6_planned_vs_random", f});
  }
  return figures;
}

}  // namespace kincal
