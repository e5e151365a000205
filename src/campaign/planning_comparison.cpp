#include "kincal/campaign/planning_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "kincal/measure/error_statistics.hpp"
#include "kincal/input_error.hpp"

namespace kincal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Per-trial statistics of one kind of pose set at one N.
struct Samples {
  std::vector<double> mean_mm, rms_mm, max_mm, log_det;
  int unusable = 0;

  void add(const ErrorStatistics& validation, double d) {
    mean_mm.push_back(validation.mean_mm);
    rms_mm.push_back(validation.rms_mm);
    max_mm.push_back(validation.max_mm);
    log_det.push_back(d);
  }
};

double meanOf(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double sum = 0.0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

// Sample standard deviation (n - 1); 0 for fewer than two values.
double spreadOf(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double mean = meanOf(v);
  double sum = 0.0;
  for (double x : v) sum += (x - mean) * (x - mean);
  return std::sqrt(sum / static_cast<double>(v.size() - 1));
}

// The seed of stream `kind` for N poses in a trial.
std::uint64_t streamSeed(std::uint64_t trial_seed, int poses, int kind) {
  return trial_seed + 0x100000001B3ULL * (4 * static_cast<std::uint64_t>(poses) +
                                          static_cast<std::uint64_t>(kind) + 1);
}

std::string fixed(double value, int decimals) {
  if (std::isnan(value)) return "nan";
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(decimals);
  out << value;
  return out.str();
}

}  // namespace

void PlanningComparisonOptions::validate() const {
  if (pose_counts.empty()) throw InputError("comparison: no numbers of poses to compare");
  for (int n : pose_counts) {
    if (n < 1) throw InputError("comparison: every number of poses must be at least 1");
    if (n > plan.candidates) {
      throw InputError("comparison: " + std::to_string(n) + " poses exceed the candidate pool of " +
                       std::to_string(plan.candidates));
    }
  }
  if (trials < 1) throw InputError("comparison: trials must be at least 1");
  if (validation_poses < 1) throw InputError("comparison: validation poses must be at least 1");
  if (!(errors.length_mm >= 0.0 && errors.angle_rad >= 0.0)) {
    throw InputError("comparison: parameter error sizes must not be negative");
  }
  PlanOptions probe = plan;
  probe.poses = 1;
  probe.validate();
  solver.validate();
}

int PlanningComparisonResult::plannedPosesMatching(int random_poses) const {
  const auto reference =
      std::find_if(rows.begin(), rows.end(),
                   [&](const PlanningComparisonRow& r) { return r.poses == random_poses; });
  if (reference == rows.end() || std::isnan(reference->random_mean_mm)) return -1;
  int best = -1;
  for (const PlanningComparisonRow& r : rows) {
    if (r.planned_mean_mm <= reference->random_mean_mm && (best < 0 || r.poses < best)) {
      best = r.poses;
    }
  }
  return best;
}

std::string PlanningComparisonResult::briefReport() const {
  std::ostringstream out;
  out << message << "\n";
  out << "validation error against the noise-free true robot, mean over " << trials
      << " trials (mm):\n";
  out << "  poses   random mean   random max   planned mean   planned max\n";
  for (const PlanningComparisonRow& r : rows) {
    out << "  " << std::string(r.poses < 10 ? 4 : (r.poses < 100 ? 3 : 2), ' ') << r.poses
        << "      " << fixed(r.random_mean_mm, 4) << "       " << fixed(r.random_max_mm, 4)
        << "         " << fixed(r.planned_mean_mm, 4) << "        " << fixed(r.planned_max_mm, 4)
        << "\n";
  }
  return out.str();
}

PlanningComparisonResult comparePlannedWithRandom(const KinematicModel& model,
                                                  const PlanningComparisonOptions& options,
                                                  const std::function<void(int, int)>& progress) {
  options.validate();
  const size_t counts = options.pose_counts.size();
  std::vector<Samples> random(counts), planned(counts);
  std::vector<double> uncalibrated;
  PlanningComparisonResult result;
  result.trials = options.trials;
  result.criterion = planCriterionName(options.plan.criterion);
  result.noise = options.noise.describe();
  const int max_draws =
      options.plan.max_draws > 0 ? options.plan.max_draws : 200 * options.plan.candidates;
  const int max_validation_draws = 200 * options.validation_poses;

  Random master(options.seed);
  for (int trial = 0; trial < options.trials; ++trial) {
    const std::uint64_t trial_seed = master.next();
    // Separate streams, so that changing one part (say the pool size) leaves the others alone.
    Random robot_rng(trial_seed);
    Random pool_rng(trial_seed ^ 0x9E3779B97F4A7C15ULL);
    Random validation_rng(trial_seed ^ 0xD1B54A32D192ED03ULL);

    const Eigen::VectorXd true_error = drawParameterErrors(model, options.errors, robot_rng);
    const CandidatePool pool = drawCandidatePool(model, options.plan.constraints,
                                                 options.plan.candidates, max_draws, pool_rng);
    if (!pool.message.empty()) throw InputError("comparison: " + pool.message);
    const CandidatePool validation_pool =
        drawCandidatePool(model, options.plan.constraints, options.validation_poses,
                          max_validation_draws, validation_rng);
    if (!validation_pool.message.empty()) {
      throw InputError("comparison: validation poses: " + validation_pool.message);
    }
    const MeasurementSet validation =
        simulateMeasurements(model, true_error, validation_pool.configurations, NoiseModel::none(),
                             validation_rng);  // draws nothing
    uncalibrated.push_back(
        positionErrors(model, Eigen::VectorXd::Zero(parameterCount(model)), validation).mean_mm);

    PlanOptions plan_options = options.plan;
    if (plan_options.parameters.empty()) {
      plan_options.parameters = analyzePool(model, pool, options.plan.identifiability).identifiable;
    }
    if (trial == 0) {
      const std::vector<std::string> names = parameterNames(model);
      for (int p : plan_options.parameters)
        result.parameters.push_back(names[static_cast<size_t>(p)]);
    }

    for (size_t k = 0; k < counts; ++k) {
      const int N = options.pose_counts[k];
      plan_options.poses = N;
      plan_options.seed = streamSeed(trial_seed, N, 0);
      const PlanResult plan = planPoses(model, plan_options, pool);

      // Streams of their own for each N, so that a row does not depend on the other rows: the
      // random sets (and all noise) are the same whatever the list of N or the criterion.
      Random subset_rng(streamSeed(trial_seed, N, 1));
      Random planned_noise_rng(streamSeed(trial_seed, N, 2));
      Random random_noise_rng(streamSeed(trial_seed, N, 3));
      std::vector<Eigen::VectorXd> random_qs;
      for (int c : randomSubset(pool.size(), N, subset_rng)) {
        random_qs.push_back(pool.configurations[static_cast<size_t>(c)]);
      }

      const auto run = [&](const std::vector<Eigen::VectorXd>& qs, double log_det, Random& rng,
                           Samples& samples) {
        const MeasurementSet data = simulateMeasurements(model, true_error, qs, options.noise, rng);
        const CalibrationResult calibration =
            calibrate(model, data, plan_options.parameters, options.solver);
        if (!calibration.usable()) {
          ++samples.unusable;
          return;
        }
        samples.add(positionErrors(model, calibration.error, validation), log_det);
      };
      if (plan.usable()) {
        run(configurations(plan.targets), plan.indices.log_det, planned_noise_rng, planned[k]);
      } else {
        ++planned[k].unusable;
      }
      const double random_log_det =
          plan.scales.size() > 0
              ? observabilityOfPoses(model, random_qs, plan_options.parameters, plan.scales).log_det
              : kNaN;
      run(random_qs, random_log_det, random_noise_rng, random[k]);
    }
    if (progress) progress(trial + 1, options.trials);
  }

  for (size_t k = 0; k < counts; ++k) {
    PlanningComparisonRow row;
    row.poses = options.pose_counts[k];
    row.random_mean_mm = meanOf(random[k].mean_mm);
    row.random_rms_mm = meanOf(random[k].rms_mm);
    row.random_max_mm = meanOf(random[k].max_mm);
    row.random_spread_mm = spreadOf(random[k].mean_mm);
    row.random_log_det = meanOf(random[k].log_det);
    row.random_unusable = random[k].unusable;
    row.planned_mean_mm = meanOf(planned[k].mean_mm);
    row.planned_rms_mm = meanOf(planned[k].rms_mm);
    row.planned_max_mm = meanOf(planned[k].max_mm);
    row.planned_spread_mm = spreadOf(planned[k].mean_mm);
    row.planned_log_det = meanOf(planned[k].log_det);
    row.planned_unusable = planned[k].unusable;
    result.rows.push_back(row);
  }
  result.uncalibrated_mean_mm = meanOf(uncalibrated);
  std::ostringstream msg;
  msg.precision(4);
  msg << model.name << ": " << options.trials << " trials, " << result.parameters.size()
      << " parameters, criterion " << result.criterion << ", " << options.plan.candidates
      << " candidates, noise " << result.noise << "; uncalibrated mean error "
      << result.uncalibrated_mean_mm << " mm";
  result.message = msg.str();
  return result;
}

std::string planningComparisonCsv(const PlanningComparisonResult& result) {
  std::ostringstream out;
  out << "# kincal planned against random poses: " << result.message << "\n";
  out << "# validation errors (mm) of the calibrated model against the noise-free true robot,\n";
  out << "# means over the trials of per-trial statistics; spread = standard deviation over\n";
  out << "# trials of the mean; log_det = D of the pose set with the pool's column scales\n";
  out << "poses,random_mean_mm,random_rms_mm,random_max_mm,random_spread_mm,random_log_det,"
         "random_unusable,planned_mean_mm,planned_rms_mm,planned_max_mm,planned_spread_mm,"
         "planned_log_det,planned_unusable\n";
  for (const PlanningComparisonRow& r : result.rows) {
    out << r.poses << "," << fixed(r.random_mean_mm, 6) << "," << fixed(r.random_rms_mm, 6) << ","
        << fixed(r.random_max_mm, 6) << "," << fixed(r.random_spread_mm, 6) << ","
        << fixed(r.random_log_det, 4) << "," << r.random_unusable << ","
        << fixed(r.planned_mean_mm, 6) << "," << fixed(r.planned_rms_mm, 6) << ","
        << fixed(r.planned_max_mm, 6) << "," << fixed(r.planned_spread_mm, 6) << ","
        << fixed(r.planned_log_det, 4) << "," << r.planned_unusable << "\n";
  }
  return out.str();
}


nlohmann::json toJson(const PlanningComparisonResult& result) {
  const auto value = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  nlohmann::json j;
  j["message"] = result.message;
  j["trials"] = result.trials;
  j["criterion"] = result.criterion;
  j["noise"] = result.noise;
  j["parameters"] = result.parameters;
  j["uncalibrated_mean_mm"] = value(result.uncalibrated_mean_mm);
  nlohmann::json rows = nlohmann::json::array();
  for (const PlanningComparisonRow& r : result.rows) {
    rows.push_back({{"poses", r.poses},
                    {"random_mean_mm", value(r.random_mean_mm)},
                    {"random_rms_mm", value(r.random_rms_mm)},
                    {"random_max_mm", value(r.random_max_mm)},
                    {"random_spread_mm", value(r.random_spread_mm)},
                    {"random_log_det", value(r.random_log_det)},
                    {"random_unusable", r.random_unusable},
                    {"planned_mean_mm", value(r.planned_mean_mm)},
                    {"planned_rms_mm", value(r.planned_rms_mm)},
                    {"planned_max_mm", value(r.planned_max_mm)},
                    {"planned_spread_mm", value(r.planned_spread_mm)},
                    {"planned_log_det", value(r.planned_log_det)},
                    {"planned_unusable", r.planned_unusable}});
  }
  j["rows"] = rows;
  const int matching = result.plannedPosesMatching(30);
  j["planned_poses_matching_30_random"] =
      matching > 0 ? nlohmann::json(matching) : nlohmann::json(nullptr);
  return j;
}

}  // namespace kincal
