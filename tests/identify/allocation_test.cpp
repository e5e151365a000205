// Levenberg-Marquardt iterations allocate no memory: every buffer is sized before the loop.
//
// This program is linked with the benchmarks' counting operator new
// (bench/allocation_counter.cpp). A calibration that runs to its iteration limit of 21 must
// allocate exactly as often as one that stops at 11: the setup allocates, the iterations do not.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/identify/identifiability.hpp"
#include "kincal/model/jacobian.hpp"
#include "kincal/identify/levenberg_marquardt.hpp"
#include "kincal/campaign/simulation.hpp"

namespace kincal {
namespace {

struct Problem {
  KinematicModel model;
  MeasurementSet data;
  std::vector<int> identifiable;
};

Problem paperProblem(const std::string& name, int poses, double error_scale, std::uint64_t seed) {
  Problem p;
  p.model = builtinModel(name);
  Random rng(seed);
  const Eigen::VectorXd true_error =
      drawParameterErrors(p.model, {1.0 * error_scale, 0.0005 * error_scale}, rng);
  const auto qs = randomConfigurations(p.model, poses, rng);
  p.data = simulateMeasurements(p.model, true_error, qs, NoiseModel::uniform(0.0, 1.0), rng);
  p.identifiable = analyzeIdentifiability(p.model, identificationJacobian(p.model, qs),
                                          defaultFreeParameters(p.model), {})
                       .identifiable;
  return p;
}

struct Counted {
  CalibrationResult result;
  long allocations = 0;
};

Counted countedCalibration(const Problem& p, const SolverOptions& options) {
  Counted c;
  const long before = bench::allocationCount();
  CalibrationResult r = calibrate(p.model, p.data, p.identifiable, options);
  c.allocations = bench::allocationCount() - before;
  c.result = std::move(r);
  return c;
}

TEST(Allocation, AcceptedIterationsAllocateNothing) {
  for (const auto& [name, poses] : std::vector<std::pair<std::string, int>>{
           {"irb140-paper", 30}, {"iiwa14", 30}, {"irb140-paper", 1000}}) {
    SCOPED_TRACE(name + ", " + std::to_string(poses) + " poses");
    const Problem p = paperProblem(name, poses, 1.0, 5);
    const Counted short_run = countedCalibration(p, bench::runToLimit(11));
    const Counted long_run = countedCalibration(p, bench::runToLimit(21));
    ASSERT_EQ(short_run.result.status, SolverStatus::kIterationLimit) << short_run.result.message;
    ASSERT_EQ(long_run.result.status, SolverStatus::kIterationLimit) << long_run.result.message;
    ASSERT_EQ(long_run.result.iterations, short_run.result.iterations + 10);
    EXPECT_GT(short_run.allocations, 0);
    EXPECT_EQ(long_run.allocations, short_run.allocations);
  }
}

TEST(Allocation, RejectedIterationsAllocateNothing) {
  // From ten times the paper's errors, a tiny mu0 and a huge lambda: full Gauss-Newton steps
  // that overshoot are rejected, then mu jumps and the next is accepted.
  const Problem p = paperProblem("irb140-paper", 30, 10.0, 9);
  SolverOptions options = bench::runToLimit(11);
  options.mu0 = 1e-12;
  options.lambda = 1e3;
  options.max_mu = 1e300;
  const Counted short_run = countedCalibration(p, options);
  options.max_iterations = 21;
  const Counted long_run = countedCalibration(p, options);
  int rejected = 0;
  for (const IterationRecord& h : long_run.result.history) rejected += h.accepted ? 0 : 1;
  ASSERT_GT(rejected, 0);
  ASSERT_EQ(long_run.result.iterations, 21) << long_run.result.message;
  ASSERT_EQ(short_run.result.iterations, 11) << short_run.result.message;
  EXPECT_EQ(long_run.allocations, short_run.allocations);
}

TEST(Allocation, TheCounterSeesAllocations) {
  const long before = bench::allocationCount();
  // Through a volatile pointer, so that the compiler may not elide the pair new/delete.
  static std::vector<double>* volatile held = nullptr;
  held = new std::vector<double>(100);
  delete held;
  EXPECT_EQ(bench::allocationCount() - before, 2);
}

}  // namespace
}  // namespace kincal
