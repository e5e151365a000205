// The prior's width for constraint rows: errors far beyond the tolerance widen it, and the
// wider fit predicts the tool positions it did not see better; errors within the tolerance keep
// it narrow; whole tool positions are the unit of the paired comparison; and the three rules of
// the pipeline do what they say.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "kincal/campaign/constraint_simulation.hpp"
#include "kincal/campaign/simulation.hpp"
#include "kincal/identify/constraint_pipeline.hpp"
#include "kincal/identify/constraint_selection.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/measure/constraint_metrics.hpp"

namespace kincal {
namespace {

struct Campaign {
  KinematicModel model;
  ConstraintSet train, test;
};

/// A robot (the Panda by default) with errors `scale` times the tolerance (1 mm, 1 mrad),
/// recorded in 3 tool positions with `noise_mm` contact noise; trained on the first `trained`.
Campaign campaign(double scale, int trained, std::uint64_t seed, double noise_mm = 0.02,
                  const std::string& robot = "panda") {
  Campaign c{builtinModel(robot), {}, {}};
  Random rng(seed);
  const Eigen::VectorXd truth = drawParameterErrors(c.model, {scale * 1.0, scale * 1e-3}, rng);
  SocketSimulationOptions o;
  o.positions = 3;
  o.configurations_per_socket = 20;
  o.contact_noise_mm = noise_mm;
  const ConstraintSet all = simulateConstraintData(c.model, truth, o, rng);
  std::vector<std::string> names;
  for (int p = 1; p <= trained; ++p) names.push_back("position_" + std::to_string(p));
  c.train = selectPositions(all, names, true);
  c.test = selectPositions(all, names, false);
  return c;
}

ConstraintRunOptions rule(ConstraintRule r) {
  ConstraintRunOptions o;
  o.rule = r;
  return o;
}

double heldOut_mm(const Campaign& c, const ConstraintRun& run) {
  return constraintConsistency(c.model, c.test, run.result.error).mean_mm;
}

/// Mean held-out consistency (mm) over seeds 1..6 of the three rules, trained on one position.
struct HeldOut {
  double cv = 0.0, tolerance = 0.0, paper = 0.0;
  std::vector<double> scales;  ///< the width the default chose, per seed
};

HeldOut heldOutOverSeeds(double error_scale, int seeds = 6, int trained = 1,
                         double noise_mm = 0.02, const std::string& robot = "panda") {
  HeldOut h;
  for (int seed = 1; seed <= seeds; ++seed) {
    const Campaign c =
        campaign(error_scale, trained, static_cast<std::uint64_t>(seed), noise_mm, robot);
    const std::vector<int> candidates = defaultFreeParameters(c.model);
    const ConstraintRun cv =
        runConstraintCalibration(c.model, c.train, candidates, rule(ConstraintRule::kCrossValidatedPrior));
    const ConstraintRun tolerance =
        runConstraintCalibration(c.model, c.train, candidates, rule(ConstraintRule::kTolerancePrior));
    const ConstraintRun paper =
        runConstraintCalibration(c.model, c.train, candidates, rule(ConstraintRule::kConditionNumber));
    EXPECT_TRUE(cv.result.usable() && tolerance.result.usable() && paper.result.usable());
    h.cv += heldOut_mm(c, cv) / seeds;
    h.tolerance += heldOut_mm(c, tolerance) / seeds;
    h.paper += heldOut_mm(c, paper) / seeds;
    h.scales.push_back(cv.prior_scale);
    // Each widening was clearly better than the width before it.
    for (const ConstraintPriorCandidate& k : cv.selection->candidates) {
      if (k.prior_scale > 1.0 && k.prior_scale <= cv.prior_scale) {
        EXPECT_GT(k.improvement_mm, 2.0 * k.standard_error_mm) << cv.selection->description;
      }
    }
  }
  return h;
}

TEST(ConstraintSelection, ErrorsFarBeyondTheToleranceWidenThePrior) {
  // 8 mm and 8 mrad: the tolerance prior holds the real errors back, and the paper's rule
  // leaves what it removes at nominal; the widened prior predicts the unseen positions best.
  const HeldOut h = heldOutOverSeeds(8.0);
  for (double scale : h.scales) EXPECT_GE(scale, 2.0);
  EXPECT_LT(h.cv, 0.6 * h.tolerance) << h.cv << " vs " << h.tolerance;
  EXPECT_LT(h.cv, 0.6 * h.paper) << h.cv << " vs " << h.paper;
}

TEST(ConstraintSelection, ErrorsWithinTheToleranceKeepItNarrow) {
  const HeldOut h = heldOutOverSeeds(1.0);
  for (double scale : h.scales) EXPECT_LE(scale, 2.0);
  EXPECT_LE(h.cv, 1.05 * h.tolerance) << h.cv << " vs " << h.tolerance;
  EXPECT_LT(h.cv, 0.9 * h.paper) << h.cv << " vs " << h.paper;
}

// The table of docs/constraint-calibration.md ("Simulated campaigns"), on demand:
//   constraint_selection_test --gtest_also_run_disabled_tests --gtest_filter='*DISABLED_Table*'
TEST(ConstraintSelection, DISABLED_Table) {
  for (const char* robot : {"panda", "irb140"}) {
    for (double errors : {1.0, 8.0}) {
      for (double noise : {0.02, 0.05}) {
        for (int trained : {1, 2}) {
          const HeldOut h = heldOutOverSeeds(errors, 10, trained, noise, robot);
          std::printf("| %s | %g× | %.2f | %d | %.3f | %.3f | %.3f |\n", robot, errors, noise,
                      trained, h.cv, h.tolerance, h.paper);
        }
      }
    }
  }
}

TEST(ConstraintSelection, WholeToolPositionsAreTheUnitsOfThePairedComparison) {
  const Campaign c = campaign(2.0, 3, 43);
  ConstraintSelectionOptions o;
  o.cv.split = ConstraintSplit::kByToolPosition;
  o.cv.analysis.scaling = ColumnScaling::kUnitNorm;
  o.cv.analysis.condition_threshold = 1e8;
  o.max_scale = 2.0;
  const std::vector<int> candidates = defaultFreeParameters(c.model);
  const ConstraintSelection s = selectConstraintPrior(c.model, c.train, candidates, o);
  ASSERT_EQ(s.candidates.size(), 2u);
  ConstraintCrossValidationOptions cv = o.cv;
  cv.prior_scale = 1.0;
  const ConstraintCrossValidation one = crossValidateConstraints(c.model, c.train, candidates, cv);
  cv.prior_scale = 2.0;
  const ConstraintCrossValidation two = crossValidateConstraints(c.model, c.train, candidates, cv);
  ASSERT_EQ(one.folds.size(), 3u);
  double mean = 0.0, squares = 0.0;
  for (size_t f = 0; f < 3; ++f) mean += (one.folds[f].after_mm - two.folds[f].after_mm) / 3.0;
  for (size_t f = 0; f < 3; ++f) {
    squares += std::pow(one.folds[f].after_mm - two.folds[f].after_mm - mean, 2);
  }
  EXPECT_NEAR(s.candidates[1].improvement_mm, mean, 1e-12);
  EXPECT_NEAR(s.candidates[1].standard_error_mm, std::sqrt(squares / 2.0 / 3.0), 1e-12);
  EXPECT_NEAR(s.candidates[0].cv_mm, one.mean_after_mm, 1e-12);
}

TEST(ConstraintPipeline, TheConditionNumberRuleIsTheLeastSquaresFitOfThePapersSet) {
  const Campaign c = campaign(1.0, 1, 51);
  const std::vector<int> candidates = defaultFreeParameters(c.model);
  const ConstraintRun run =
      runConstraintCalibration(c.model, c.train, candidates, rule(ConstraintRule::kConditionNumber));
  IdentifiabilityOptions io;
  io.scaling = ColumnScaling::kUnitNorm;
  io.condition_threshold = 100.0;
  const Eigen::VectorXd start = constraintClosedFormStart(c.model, c.train);
  const ConstraintIdentifiability a =
      analyzeConstraintIdentifiability(c.model, c.train, candidates, io, start);
  const ConstraintCalibrationResult r =
      calibrateConstraints(c.model, c.train, a.analysis.identifiable, {}, start);
  EXPECT_EQ(run.result.parameters, a.analysis.identifiable);
  EXPECT_EQ(run.result.error, r.error);
  EXPECT_EQ(run.prior_scale, 0.0);
  EXPECT_FALSE(run.selection.has_value());
  EXPECT_LT(run.analysis.analysis.condition_final, 100.0);
}

TEST(ConstraintPipeline, ThePriorRulesKeepEveryParameterButExactRedundancies) {
  const Campaign c = campaign(1.0, 1, 51);
  const std::vector<int> candidates = defaultFreeParameters(c.model);
  const ConstraintRun paper =
      runConstraintCalibration(c.model, c.train, candidates, rule(ConstraintRule::kConditionNumber));
  const ConstraintRun prior =
      runConstraintCalibration(c.model, c.train, candidates, rule(ConstraintRule::kTolerancePrior));
  EXPECT_EQ(prior.prior_scale, 1.0);
  EXPECT_GT(prior.result.parameters.size(), paper.result.parameters.size());
  const std::vector<int>& unobservable = prior.analysis.unobservable;
  for (const EliminationStep& step : prior.analysis.analysis.steps) {
    const bool zero_column = std::find(unobservable.begin(), unobservable.end(), step.parameter) !=
                             unobservable.end();
    EXPECT_TRUE(zero_column || step.condition_before > 1e8) << step.name;
  }
  // Every kept parameter has a finite prior but the frame rows, which have none.
  for (int k : prior.result.parameters) {
    const double sigma = prior.solver.prior_sigma[static_cast<size_t>(k)];
    EXPECT_EQ(std::isinf(sigma), isFrameParameter(c.model, k)) << k;
  }
  EXPECT_THROW(parseConstraintRule("bic", "--select"), InputError);
}

TEST(ConstraintPipeline, GroupsTooSmallToHoldConfigurationsOutKeepTheTolerance) {
  // Three configurations per socket leave 2 to fit on in 3 folds; two leave none.
  const KinematicModel model = builtinModel("panda");
  Random rng(46);
  SocketSimulationOptions o;
  o.positions = 1;
  o.configurations_per_socket = 3;
  o.contact_noise_mm = 0.02;
  const ConstraintSet three =
      simulateConstraintData(model, drawParameterErrors(model, {1.0, 1e-3}, rng), o, rng);
  const ConstraintRun folded = runConstraintCalibration(model, three, defaultFreeParameters(model),
                                                        rule(ConstraintRule::kCrossValidatedPrior));
  ASSERT_TRUE(folded.selection.has_value());
  o.configurations_per_socket = 2;
  const ConstraintSet two =
      simulateConstraintData(model, drawParameterErrors(model, {1.0, 1e-3}, rng), o, rng);
  const ConstraintRun run = runConstraintCalibration(model, two, defaultFreeParameters(model),
                                                     rule(ConstraintRule::kCrossValidatedPrior));
  EXPECT_FALSE(run.selection.has_value());
  EXPECT_EQ(run.prior_scale, 1.0);
  const nlohmann::json j = selectionJson(run, rule(ConstraintRule::kCrossValidatedPrior), model);
  EXPECT_NE(j["description"].get<std::string>().find("too small to hold configurations out"),
            std::string::npos);
}

}  // namespace
}  // namespace kincal
