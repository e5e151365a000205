// kincal benchmarks: the kinematics kernels, the identifiability analysis, whole calibrations
// against the Ceres comparator, calibrations of 100 to 10,000 poses, a 7-axis robot and a Monte
// Carlo study of 1,000 simulated calibrations, and the ball-in-socket (constraint) calibration
// with its parameter choice.
//
//   build/bench/kincal_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
//
// Names read <what>/<model>/<poses>/<solver>; scripts/run-benchmarks.sh pairs each kincal
// benchmark with its ceres twins for the ratios: "ceres" is the comparator (each residual block
// calls poseJacobian), "ceres-shared" Ceres given kincal's own chain kernel. Every problem is the
// paper's simulation: the nominal model plus errors of +-1 mm and +-0.0005 rad, positions measured
// with noise uniform in [0, 1] mm per coordinate, parameters from the identifiability analysis at
// the nominal geometry, Levenberg-Marquardt from the nominal model with the paper's settings.
#include <benchmark/benchmark.h>
#include <lapacke.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "allocation_counter.hpp"
#include "identify/detail/lapack_singular_values.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/identify/calibration_pipeline.hpp"
#include "kincal/identify/ceres_calibration.hpp"
#include "kincal/identify/cross_validation.hpp"
#include "kincal/identify/model_selection.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/identify/identifiability.hpp"
#include "kincal/model/jacobian.hpp"
#include "kincal/identify/levenberg_marquardt.hpp"
#include "kincal/campaign/monte_carlo.hpp"
#include "kincal/campaign/simulation.hpp"
#include "kincal/campaign/constraint_simulation.hpp"
#include "kincal/identify/constraint_pipeline.hpp"
#include "kincal/identify/calibration_workflow.hpp"
#include "kincal/model/joint_errors.hpp"

namespace kincal::bench {
namespace {

// kCeres: the comparator, each residual block calling poseJacobian; kCeresShared: Ceres with
// kincal's own chain kernel shared by all blocks through an evaluation callback.
enum class Solver { kKincal, kCeres, kCeresShared };

struct Problem {
  KinematicModel model;
  std::vector<Eigen::VectorXd> configurations;
  MeasurementSet data;
  std::vector<int> identifiable;  // from the analysis of these poses at the nominal geometry
};

// The paper's simulated calibration problem for `model_name` at `poses` poses (cached).
const Problem& problem(const std::string& model_name, int poses) {
  static std::map<std::pair<std::string, int>, Problem> cache;
  const auto key = std::make_pair(model_name, poses);
  auto found = cache.find(key);
  if (found != cache.end()) return found->second;
  Problem p;
  p.model = builtinModel(model_name);
  Random rng(20191020 + static_cast<std::uint64_t>(poses));
  const Eigen::VectorXd true_error = drawParameterErrors(p.model, {}, rng);
  p.configurations = randomConfigurations(p.model, poses, rng);
  p.data = simulateMeasurements(p.model, true_error, p.configurations,
                                NoiseModel::uniform(0.0, 1.0), rng);
  p.identifiable =
      analyzeIdentifiability(p.model, identificationJacobian(p.model, p.configurations),
                             defaultFreeParameters(p.model), {})
          .identifiable;
  return cache.emplace(key, std::move(p)).first->second;
}

CalibrationResult solve(Solver solver, const Problem& p, const std::vector<int>& parameters) {
  switch (solver) {
    case Solver::kKincal:
      return calibrate(p.model, p.data, parameters, SolverOptions{});
    case Solver::kCeres:
      return calibrateWithCeres(p.model, p.data, parameters, {}, {}, CeresEvaluation::kPerBlock);
    case Solver::kCeresShared:
      return calibrateWithCeres(p.model, p.data, parameters, {}, {}, CeresEvaluation::kSharedPoint);
  }
  return {};
}

void requireUsable(benchmark::State& state, const CalibrationResult& r) {
  if (!r.usable()) state.SkipWithError(("calibration not usable: " + r.message).c_str());
}

void forwardKinematicsPerPose(benchmark::State& state, const std::string& model_name) {
  const Problem& p = problem(model_name, 30);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(forwardKinematics(p.model, p.configurations[i]));
    i = (i + 1) % p.configurations.size();
  }
}

void poseJacobianPerPose(benchmark::State& state, const std::string& model_name) {
  const Problem& p = problem(model_name, 30);
  Eigen::MatrixXd J(3, parameterCount(p.model));
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(p.model));
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(poseJacobian(p.model, p.configurations[i], zero, Rows::kPosition, J));
    benchmark::ClobberMemory();
    i = (i + 1) % p.configurations.size();
  }
}

void identificationJacobianOf(benchmark::State& state, const std::string& model_name, int poses) {
  const Problem& p = problem(model_name, poses);
  for (auto _ : state) {
    benchmark::DoNotOptimize(identificationJacobian(p.model, p.configurations));
  }
}

void identifiabilityOf(benchmark::State& state, const std::string& model_name, int poses) {
  const Problem& p = problem(model_name, poses);
  const Eigen::MatrixXd J = identificationJacobian(p.model, p.configurations);
  int identifiable = 0;
  for (auto _ : state) {
    const IdentifiabilityResult r =
        analyzeIdentifiability(p.model, J, defaultFreeParameters(p.model), {});
    identifiable = static_cast<int>(r.identifiable.size());
    benchmark::DoNotOptimize(identifiable);
  }
  state.counters["identifiable"] = identifiable;
}

// The whole calibration: identification Jacobian, identifiability analysis, then the solver to
// convergence from the nominal model.
void fullCalibration(benchmark::State& state, const std::string& model_name, int poses,
                     Solver solver) {
  const Problem& p = problem(model_name, poses);
  CalibrationResult r;
  for (auto _ : state) {
    const IdentifiabilityResult analysis =
        analyzeIdentifiability(p.model, identificationJacobian(p.model, p.configurations),
                               defaultFreeParameters(p.model), {});
    r = solve(solver, p, analysis.identifiable);
    benchmark::DoNotOptimize(r.error.data());
  }
  requireUsable(state, r);
  state.counters["solver_iterations"] = r.iterations;
  state.counters["parameters"] = static_cast<double>(r.parameters.size());
}

// The solver alone, on the parameters the analysis found.
void solveOnly(benchmark::State& state, const std::string& model_name, int poses, Solver solver) {
  const Problem& p = problem(model_name, poses);
  CalibrationResult r;
  for (auto _ : state) {
    r = solve(solver, p, p.identifiable);
    benchmark::DoNotOptimize(r.error.data());
  }
  requireUsable(state, r);
  state.counters["solver_iterations"] = r.iterations;
  state.counters["poses"] = poses;
  state.SetComplexityN(poses);
}

// The cross-validated choice of the parameter set, as `calibrate` makes it: every prefix of the
// elimination path fitted and scored by block PRESS (no early stop: all candidates down to one
// parameter), and the prior fits of the largest set.
void selection(benchmark::State& state, const std::string& model_name, int poses) {
  const Problem& p = problem(model_name, poses);
  ModelSelectionOptions options = selectionOptions(p.model, CalibrationRunOptions());
  options.stop_ratio = 1e300;
  options.below_paper = 1000;
  ModelSelection s;
  for (auto _ : state) {
    s = selectModel(p.model, p.data, defaultFreeParameters(p.model), options);
    benchmark::DoNotOptimize(s.chosen);
  }
  if (!s.ok) state.SkipWithError(("selection failed: " + s.message).c_str());
  state.counters["candidates"] = static_cast<double>(s.candidates.size());
  state.counters["chosen"] = s.ok ? static_cast<double>(s.candidates[static_cast<size_t>(s.chosen)]
                                                             .parameters.size())
                                  : 0.0;
}

// runCalibration with the paper's rule (analysis, solve, re-analysis at the estimate).
void paperPipeline(benchmark::State& state, const std::string& model_name, int poses) {
  const Problem& p = problem(model_name, poses);
  CalibrationRun run;
  for (auto _ : state) {
    run = runCalibration(p.model, p.data, defaultFreeParameters(p.model), {});
    benchmark::DoNotOptimize(run.result.error.data());
  }
  requireUsable(state, run.result);
}

// Nested leave-one-out: in every fold the parameter set chosen again, then solved.
void nestedLeaveOneOut(benchmark::State& state, const std::string& model_name, int poses) {
  const Problem& p = problem(model_name, poses);
  CalibrationRunOptions options;
  options.selection = ParameterSelection::kCrossValidation;
  const FitFunction fit = makeCalibrationRunFit(p.model, defaultFreeParameters(p.model), options);
  CrossValidationOptions loo;
  loo.scheme = CrossValidationScheme::kLeaveOneOut;
  CrossValidationResult cv;
  for (auto _ : state) {
    cv = crossValidate(p.data, loo, fit);
    benchmark::DoNotOptimize(cv.after.rms_mm);
  }
  if (!cv.usable()) state.SkipWithError(("cross-validation failed: " + cv.message).c_str());
  state.counters["folds"] = cv.fold_count;
}

// A Panda's ball-in-socket campaign: `positions` plate positions of 2 sockets x 30
// configurations, errors of 1 mm and 1 mrad, 0.02 mm contact noise (cached).
const ConstraintSet& socketCampaign(int positions) {
  static std::map<int, ConstraintSet> cache;
  auto found = cache.find(positions);
  if (found != cache.end()) return found->second;
  const KinematicModel model = builtinModel("panda");
  Random rng(20250312 + static_cast<std::uint64_t>(positions));
  SocketSimulationOptions o;
  o.positions = positions;
  o.configurations_per_socket = 30;
  o.contact_noise_mm = 0.02;
  ConstraintSet set =
      simulateConstraintData(model, drawParameterErrors(model, {1.0, 1e-3}, rng), o, rng);
  return cache.emplace(positions, std::move(set)).first->second;
}

// The whole constraint calibration, as `calibrate --sockets` runs it: start, analysis, the
// parameter choice by `rule` (the default: the prior's width by cross-validation), fit.
void constraintRun(benchmark::State& state, int positions, ConstraintRule rule) {
  const KinematicModel model = builtinModel("panda");
  const ConstraintSet& set = socketCampaign(positions);
  ConstraintRunOptions options;
  options.rule = rule;
  ConstraintRun run;
  for (auto _ : state) {
    run = runConstraintCalibration(model, set, defaultFreeParameters(model), options);
    benchmark::DoNotOptimize(run.result.error.data());
  }
  if (!run.result.usable()) state.SkipWithError(run.result.message.c_str());
  state.counters["parameters"] = static_cast<double>(run.result.parameters.size());
  state.counters["prior_scale"] = run.prior_scale;
}

// The cross-validation of the whole run by tool position, the choice nested in each fold.
void constraintNestedCrossValidation(benchmark::State& state, int positions) {
  const KinematicModel model = builtinModel("panda");
  const ConstraintSet& set = socketCampaign(positions);
  ConstraintCrossValidation cv;
  for (auto _ : state) {
    cv = crossValidateRun(model, set, defaultFreeParameters(model), {},
                          ConstraintSplit::kByToolPosition);
    benchmark::DoNotOptimize(cv.mean_after_mm);
  }
  if (cv.unusable_folds > 0) state.SkipWithError("a fold could not be used");
  state.counters["folds"] = static_cast<double>(cv.folds.size());
}

void monteCarlo(benchmark::State& state, const std::string& model_name, int trials, int threads) {
  const KinematicModel model = builtinModel(model_name);
  MonteCarloOptions options;
  options.trials = trials;
  options.threads = threads;
  MonteCarloResult study;
  for (auto _ : state) {
    study = runMonteCarlo(model, options);
    benchmark::DoNotOptimize(study.accuracy_after.mean_mm);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * trials);
  state.counters["usable"] = study.usable;
  state.counters["threads"] = study.threads;
}

// Heap allocations per Levenberg-Marquardt iteration: a calibration of many iterations minus one
// of a single iteration, over the difference in iterations; runToLimit makes both run to their
// iteration limit.
void allocationsPerIteration(benchmark::State& state, const std::string& model_name) {
  const Problem& p = problem(model_name, 30);
  const SolverOptions one = runToLimit(1), many = runToLimit(21);
  double per_iteration = 0.0;
  for (auto _ : state) {
    const long a = allocationCount();
    const CalibrationResult r1 = calibrate(p.model, p.data, p.identifiable, one);
    const long b = allocationCount();
    const CalibrationResult r2 = calibrate(p.model, p.data, p.identifiable, many);
    const long c = allocationCount();
    if (r2.iterations <= r1.iterations) {
      state.SkipWithError("the long calibration stopped early");
      break;
    }
    per_iteration = static_cast<double>((c - b) - (b - a)) / (r2.iterations - r1.iterations);
  }
  state.counters["allocations_per_iteration"] = per_iteration;
}

// Singular values alone, as the identifiability analysis needs them, of the column-scaled
// identification Jacobian (columns of unit norm, zero columns left as they are) of `poses` random
// poses: what kincal uses (LAPACK's dgesvd, detail::lapackSingularValues) against LAPACK's
// divide-and-conquer driver dgesdd and Eigen's BDCSVD and JacobiSVD. docs/performance.md has
// the hand-written Golub-Kahan SVD these replaced.
enum class SvdMethod { kKincal, kLapackGesdd, kEigenBdc, kEigenJacobi };

Eigen::MatrixXd scaledJacobian(const std::string& model_name, int poses) {
  const KinematicModel model = builtinModel(model_name);
  Random rng(20191020 + static_cast<std::uint64_t>(poses));
  Eigen::MatrixXd A = identificationJacobian(model, randomConfigurations(model, poses, rng));
  for (Eigen::Index c = 0; c < A.cols(); ++c) {
    const double norm = A.col(c).norm();
    if (norm > 0.0) A.col(c) /= norm;
  }
  return A;
}

Eigen::VectorXd gesddSingularValues(const Eigen::MatrixXd& A) {
  Eigen::MatrixXd work = A;  // overwritten by LAPACK
  const auto m = static_cast<lapack_int>(A.rows());
  const auto n = static_cast<lapack_int>(A.cols());
  Eigen::VectorXd s(std::min(m, n));
  const lapack_int info = LAPACKE_dgesdd(LAPACK_COL_MAJOR, 'N', m, n, work.data(), m, s.data(),
                                         nullptr, 1, nullptr, 1);
  if (info != 0) throw std::runtime_error("LAPACK dgesdd failed");
  return s;
}

Eigen::VectorXd singularValuesBy(SvdMethod method, const Eigen::MatrixXd& A) {
  switch (method) {
    case SvdMethod::kKincal:
      return detail::lapackSingularValues(A);
    case SvdMethod::kLapackGesdd:
      return gesddSingularValues(A);
    case SvdMethod::kEigenBdc:
      return Eigen::BDCSVD<Eigen::MatrixXd>(A).singularValues();
    case SvdMethod::kEigenJacobi:
      return Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues();
  }
  return {};
}

void singularValuesOf(benchmark::State& state, const std::string& model_name, int poses,
                      SvdMethod method) {
  const Eigen::MatrixXd A = scaledJacobian(model_name, poses);
  // Every method must agree with the others before its time means anything.
  const Eigen::VectorXd reference = Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues();
  const Eigen::VectorXd s = singularValuesBy(method, A);
  const double difference = (s - reference).cwiseAbs().maxCoeff() / reference[0];
  if (!(difference <= 1e-12)) {
    state.SkipWithError("the singular values differ from JacobiSVD's");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(singularValuesBy(method, A));
  state.counters["max_difference_to_jacobi"] = difference;
}

// A robot whose joints give way under gravity (up to 2 mrad at the largest torque of random
// link masses) measured at `poses` poses with 0.02 mm of noise per coordinate (cached).
const MeasurementSet& compliantRobot(const std::string& model_name, int poses) {
  static std::map<std::pair<std::string, int>, MeasurementSet> cache;
  const auto key = std::make_pair(model_name, poses);
  auto found = cache.find(key);
  if (found != cache.end()) return found->second;
  const KinematicModel model = builtinModel(model_name);
  Random rng(20261222 + static_cast<std::uint64_t>(poses));
  Eigen::VectorXd truth = drawParameterErrors(model, {}, rng);
  SimulatedJointErrors elastic;
  elastic.deflection_rad = 2e-3;
  const KinematicModel robot = withSimulatedJointErrors(model, elastic, rng, &truth);
  MeasurementSet data = simulateMeasurements(robot, truth, randomConfigurations(model, poses, rng),
                                             NoiseModel::gaussian(0.02), rng);
  return cache.emplace(key, std::move(data)).first->second;
}

// The default calibration with the joint error terms (as `kincal calibrate` runs it, without its
// outer cross-validation): the families chosen by the data, the weights, the uncertainty.
void jointErrorCalibration(benchmark::State& state, const std::string& model_name, int poses,
                           bool nested_cross_validation) {
  const KinematicModel model = builtinModel(model_name);
  const MeasurementSet& data = compliantRobot(model_name, poses);
  CalibrationWorkflowOptions options;
  if (!nested_cross_validation) options.cross_validation.kind = CrossValidationRequest::Kind::kNone;
  CalibrationWorkflowResult r;
  for (auto _ : state) {
    r = runCalibrationWorkflow(model, data, options);
    benchmark::DoNotOptimize(r.run.result.error.data());
  }
  if (!r.usable()) state.SkipWithError(("calibration not usable: " + r.message).c_str());
  state.counters["parameters"] = static_cast<double>(r.run.result.parameters.size());
  state.counters["joint_error_terms"] = static_cast<double>(jointErrorParameters(r.model).size());
}

// `model_name` with the gravity family's terms, scaled on the configurations of `data`.
KinematicModel withGravityTerms(const std::string& model_name, const MeasurementSet& data) {
  JointErrorRequest request;
  request.families = {JointErrorFamily::kGravityRegressor};
  return withJointErrorTerms(builtinModel(model_name), request, configurations(data));
}

// The default calibration run with the joint error terms (runCalibration, select cv): the
// gravity family chosen by the data against the geometry alone, then the set solved.
void jointErrorRun(benchmark::State& state, const std::string& model_name, int poses) {
  const MeasurementSet& data = compliantRobot(model_name, poses);
  const KinematicModel model = withGravityTerms(model_name, data);
  CalibrationRunOptions options;
  options.selection = ParameterSelection::kCrossValidation;
  CalibrationRun run;
  for (auto _ : state) {
    run = runCalibration(model, data, defaultFreeParameters(model), options);
    benchmark::DoNotOptimize(run.result.error.data());
  }
  requireUsable(state, run.result);
  state.counters["parameters"] = static_cast<double>(run.result.parameters.size());
}

// Nested leave-one-configuration-out of the default calibration with joint errors: in every
// fold the families and the parameter set chosen again, then solved.
void jointErrorNestedLeaveOneOut(benchmark::State& state, const std::string& model_name,
                                 int poses) {
  const MeasurementSet& data = compliantRobot(model_name, poses);
  const KinematicModel model = withGravityTerms(model_name, data);
  CalibrationRunOptions options;
  options.selection = ParameterSelection::kCrossValidation;
  const FitFunction fit = makeCalibrationRunFit(model, defaultFreeParameters(model), options);
  CrossValidationOptions loo;
  loo.scheme = CrossValidationScheme::kLeaveOneOut;
  CrossValidationResult cv;
  for (auto _ : state) {
    cv = crossValidate(data, loo, fit);
    benchmark::DoNotOptimize(cv.after.rms_mm);
  }
  if (!cv.usable()) state.SkipWithError(("cross-validation failed: " + cv.message).c_str());
  state.counters["folds"] = cv.fold_count;
}

void registerAll() {
  using benchmark::RegisterBenchmark;
  const std::string paper = "irb140-paper";
  RegisterBenchmark(("forward_kinematics/" + paper).c_str(), forwardKinematicsPerPose, paper);
  RegisterBenchmark(("pose_jacobian/" + paper).c_str(), poseJacobianPerPose, paper);
  RegisterBenchmark(("identification_jacobian/" + paper + "/30").c_str(), identificationJacobianOf,
                    paper, 30)
      ->Unit(benchmark::kMicrosecond);
  RegisterBenchmark(("identifiability/" + paper + "/30").c_str(), identifiabilityOf, paper, 30)
      ->Unit(benchmark::kMicrosecond);
  const std::vector<std::pair<SvdMethod, std::string>> svd_methods = {
      {SvdMethod::kKincal, "kincal-lapack-gesvd"},
      {SvdMethod::kLapackGesdd, "lapack-gesdd"},
      {SvdMethod::kEigenBdc, "eigen-bdcsvd"},
      {SvdMethod::kEigenJacobi, "eigen-jacobisvd"}};
  const std::vector<std::pair<std::string, int>> svd_sizes = {
      {paper, 30}, {"iiwa14", 100}, {paper, 10000}};  // 90 x 30, 300 x 37, 30000 x 30
  for (const auto& [model, poses] : svd_sizes) {
    for (const auto& [method, name] : svd_methods) {
      RegisterBenchmark(
          ("singular_values/" + model + "/" + std::to_string(poses) + "/" + name).c_str(),
          singularValuesOf, model, poses, method)
          ->Unit(benchmark::kMicrosecond);
    }
  }
  const std::vector<std::pair<Solver, std::string>> solvers = {
      {Solver::kKincal, "kincal"},
      {Solver::kCeres, "ceres"},
      {Solver::kCeresShared, "ceres-shared"}};
  for (const auto& [solver, name] : solvers) {
    if (solver != Solver::kKincal && !ceresAvailable()) continue;
    for (const std::string& model : {paper, std::string("iiwa14")}) {
      RegisterBenchmark(("calibration/" + model + "/30/" + name).c_str(), fullCalibration, model,
                        30, solver)
          ->Unit(benchmark::kMicrosecond);
      RegisterBenchmark(("solve/" + model + "/30/" + name).c_str(), solveOnly, model, 30, solver)
          ->Unit(benchmark::kMicrosecond);
    }
    for (int poses : {1000, 10000}) {
      RegisterBenchmark(("solve/" + paper + "/" + std::to_string(poses) + "/" + name).c_str(),
                        solveOnly, paper, poses, solver)
          ->Unit(benchmark::kMillisecond);
    }
  }
  for (const std::string& model : {paper, std::string("iiwa14")}) {
    RegisterBenchmark(("selection/" + model + "/50").c_str(), selection, model, 50)
        ->Unit(benchmark::kMillisecond);
    RegisterBenchmark(("nested_loo/" + model + "/50").c_str(), nestedLeaveOneOut, model, 50)
        ->Unit(benchmark::kMillisecond);
  }
  RegisterBenchmark(("pipeline_paper/" + paper + "/30").c_str(), paperPipeline, paper, 30)
      ->Unit(benchmark::kMicrosecond);
  // Joint errors: the default calibration on 50 poses, its nested leave-one-configuration-out,
  // and the whole default run (nested 5-fold cross-validation included) on 5,000 poses.
  RegisterBenchmark(("joint_errors/calibration/" + paper + "/50").c_str(), jointErrorCalibration,
                    paper, 50, false)
      ->Unit(benchmark::kMillisecond);
  RegisterBenchmark(("joint_errors/run_calibration/" + paper + "/50").c_str(), jointErrorRun,
                    paper, 50)
      ->Unit(benchmark::kMillisecond);
  RegisterBenchmark(("joint_errors/nested_loo/" + paper + "/50").c_str(),
                    jointErrorNestedLeaveOneOut, paper, 50)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(1);
  RegisterBenchmark(("joint_errors/workflow/" + paper + "/5000").c_str(), jointErrorCalibration,
                    paper, 5000, true)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(1);
  for (int positions : {1, 3}) {
    const std::string where = "constraint_run/panda/" + std::to_string(positions) + "-positions/";
    RegisterBenchmark((where + "cv").c_str(), constraintRun, positions,
                      ConstraintRule::kCrossValidatedPrior)
        ->Unit(benchmark::kMillisecond);
    RegisterBenchmark((where + "paper").c_str(), constraintRun, positions,
                      ConstraintRule::kConditionNumber)
        ->Unit(benchmark::kMillisecond);
  }
  RegisterBenchmark("constraint_nested_cv/panda/3-positions", constraintNestedCrossValidation, 3)
      ->Unit(benchmark::kMillisecond);
  // Time against the number of poses, for the linearity of the solver.
  for (int poses : {100, 300, 3000}) {
    RegisterBenchmark(("solve/" + paper + "/" + std::to_string(poses) + "/kincal").c_str(),
                      solveOnly, paper, poses, Solver::kKincal)
        ->Unit(benchmark::kMillisecond);
  }
  for (int threads : {1, 2}) {
    RegisterBenchmark(("monte_carlo/" + paper + "/1000/threads:" + std::to_string(threads)).c_str(),
                      monteCarlo, paper, 1000, threads)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->MeasureProcessCPUTime();
  }
  RegisterBenchmark(("lm_allocations/" + paper).c_str(), allocationsPerIteration, paper)
      ->Unit(benchmark::kMicrosecond)
      ->Iterations(3);
}

}  // namespace
}  // namespace kincal::bench

int main(int argc, char** argv) {
  kincal::bench::registerAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
