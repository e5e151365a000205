// Monte Carlo studies: the same bits whatever the number of threads, each trial its own
// reproducible simulation, and calibrations that do what they should.
#include "kincal/campaign/monte_carlo.hpp"

#include <gtest/gtest.h>

#include <set>

#include "kincal/io/builtin_models.hpp"
#include "kincal/input_error.hpp"

namespace kincal {
namespace {

void expectSameBits(const ErrorStatistics& a, const ErrorStatistics& b) {
  EXPECT_EQ(a.count, b.count);
  EXPECT_EQ(a.mean_mm, b.mean_mm);
  EXPECT_EQ(a.std_mm, b.std_mm);
  EXPECT_EQ(a.max_mm, b.max_mm);
  EXPECT_EQ(a.rms_mm, b.rms_mm);
  EXPECT_EQ(a.p95_mm, b.p95_mm);
}

void expectSameBits(const TrialOutcome& a, const TrialOutcome& b) {
  EXPECT_EQ(a.trial, b.trial);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.identified, b.identified);
  EXPECT_EQ(a.condition, b.condition);
  expectSameBits(a.fit, b.fit);
  expectSameBits(a.before, b.before);
  expectSameBits(a.after, b.after);
}

MonteCarloOptions smallStudy(int trials) {
  MonteCarloOptions options;
  options.trials = trials;
  options.validation_poses = 50;
  options.seed = 42;
  return options;
}

TEST(MonteCarlo, ResultsAreTheSameBitsOnOneTwoOrThreeThreads) {
  const KinematicModel model = builtinModel("irb140-paper");
  MonteCarloOptions options = smallStudy(25);
  options.threads = 1;
  const MonteCarloResult one = runMonteCarlo(model, options);
  EXPECT_EQ(one.threads, 1);
  for (int threads : {2, 3}) {
    SCOPED_TRACE(std::to_string(threads) + " threads");
    options.threads = threads;
    const MonteCarloResult many = runMonteCarlo(model, options);
    EXPECT_EQ(many.threads, threads);
    ASSERT_EQ(many.trials.size(), one.trials.size());
    for (size_t i = 0; i < one.trials.size(); ++i) expectSameBits(many.trials[i], one.trials[i]);
    expectSameBits(many.accuracy_before, one.accuracy_before);
    expectSameBits(many.accuracy_after, one.accuracy_after);
    EXPECT_EQ(many.usable, one.usable);
    EXPECT_EQ(many.mean_iterations, one.mean_iterations);
  }
}

TEST(MonteCarlo, EachTrialIsReproducibleOnItsOwn) {
  const KinematicModel model = builtinModel("iiwa14");
  MonteCarloOptions options = smallStudy(6);
  options.threads = 2;
  const MonteCarloResult study = runMonteCarlo(model, options);
  for (int trial : {0, 3, 5}) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    expectSameBits(runTrial(model, options, trial), study.trials[static_cast<size_t>(trial)]);
  }
}

TEST(MonteCarlo, TrialSeedsAreDistinctAndDependOnTheStudySeed) {
  std::set<std::uint64_t> seeds;
  for (int trial = 0; trial < 10000; ++trial) seeds.insert(trialSeed(1, trial));
  EXPECT_EQ(seeds.size(), 10000u);
  EXPECT_NE(trialSeed(1, 0), trialSeed(2, 0));
}

TEST(MonteCarlo, CalibrationRemovesMostOfTheErrorOfEveryTrial) {
  const KinematicModel model = builtinModel("irb140");
  MonteCarloOptions options = smallStudy(12);
  options.noise = NoiseModel::gaussian(0.02);
  const MonteCarloResult study = runMonteCarlo(model, options);
  EXPECT_EQ(study.usable, 12);
  for (const TrialOutcome& t : study.trials) {
    EXPECT_EQ(t.status, SolverStatus::kConverged);
    EXPECT_LT(t.condition, 100.0);
    EXPECT_LT(t.after.mean_mm, 0.2 * t.before.mean_mm) << "trial " << t.trial;
  }
  EXPECT_LT(study.accuracy_after.max_mm, 0.1);
  EXPECT_NE(study.briefReport().find("12 usable"), std::string::npos) << study.briefReport();
}

TEST(MonteCarlo, WithoutNoiseTheTrueRobotIsRecovered) {
  const KinematicModel model = builtinModel("irb140");
  MonteCarloOptions options = smallStudy(5);
  options.noise = NoiseModel::none();
  const MonteCarloResult study = runMonteCarlo(model, options);
  for (const TrialOutcome& t : study.trials) {
    EXPECT_LT(t.fit.max_mm, 1e-6) << "trial " << t.trial;
    EXPECT_LT(t.after.max_mm, 1e-5) << "trial " << t.trial;
  }
}

TEST(MonteCarlo, GivenParametersSkipTheAnalysis) {
  const KinematicModel model = builtinModel("irb140-paper");
  MonteCarloOptions analysed = smallStudy(1);
  const TrialOutcome first = runTrial(model, analysed, 0);
  MonteCarloOptions given = analysed;
  const MonteCarloResult reference = runMonteCarlo(model, analysed);
  given.parameters = {0, 1, 2, 7, 8, 9};
  const TrialOutcome fixed = runTrial(model, given, 0);
  EXPECT_EQ(fixed.identified, 6);
  EXPECT_EQ(fixed.condition, 0.0);
  EXPECT_GT(first.identified, 6);
  expectSameBits(reference.trials[0], first);
}

TEST(MonteCarlo, ProgressIsReportedOncePerTrial) {
  const KinematicModel model = builtinModel("irb140-paper");
  MonteCarloOptions options = smallStudy(7);
  options.threads = 2;
  int calls = 0;
  int last = 0;
  options.progress = [&](int done, int total) {
    ++calls;
    EXPECT_EQ(total, 7);
    EXPECT_EQ(done, last + 1);
    last = done;
  };
  runMonteCarlo(model, options);
  EXPECT_EQ(calls, 7);
  EXPECT_EQ(last, 7);
}

TEST(MonteCarlo, BadOptionsAreRejected) {
  MonteCarloOptions options;
  options.trials = 0;
  EXPECT_THROW(options.validate(), InputError);
  options = {};
  options.threads = -1;
  EXPECT_THROW(options.validate(), InputError);
  options = {};
  options.poses = 0;
  EXPECT_THROW(runMonteCarlo(builtinModel("irb140"), options), InputError);
}

}  // namespace
}  // namespace kincal
