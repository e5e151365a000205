// Cross-validation of constraint calibrations: on noise-free data of a known robot every fold
// predicts its held-out rows exactly; with contact noise the held-out error is of the noise's
// size, larger than the fitted one.
#include <gtest/gtest.h>

#include "kincal/campaign/constraint_simulation.hpp"
#include "kincal/campaign/simulation.hpp"
#include "kincal/identify/constraint_validation.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/builtin_models.hpp"

namespace kincal {
namespace {

ConstraintSet simulated(const KinematicModel& model, double noise_mm, std::uint64_t seed) {
  Random rng(seed);
  const Eigen::VectorXd truth = drawParameterErrors(model, {1.0, 0.001}, rng);
  SocketSimulationOptions o;
  o.positions = 4;
  o.configurations_per_socket = 12;
  o.contact_noise_mm = noise_mm;
  return simulateConstraintData(model, truth, o, rng);
}

ConstraintCrossValidationOptions options(ConstraintSplit split) {
  ConstraintCrossValidationOptions o;
  o.split = split;
  o.folds = 4;
  o.analysis.scaling = ColumnScaling::kUnitNorm;
  o.analysis.condition_threshold = 1e5;
  return o;
}

TEST(ConstraintCrossValidation, NoiseFreeFoldsPredictTheirHeldOutRows) {
  const KinematicModel model = builtinModel("panda");
  const ConstraintSet set = simulated(model, 0.0, 31);
  for (ConstraintSplit split : {ConstraintSplit::kByToolPosition, ConstraintSplit::kByConfiguration}) {
    const ConstraintCrossValidation cv =
        crossValidateConstraints(model, set, defaultFreeParameters(model), options(split));
    ASSERT_EQ(cv.folds.size(), 4u);
    EXPECT_EQ(cv.unusable_folds, 0);
    EXPECT_GT(cv.mean_before_mm, 0.1);
    EXPECT_LT(cv.mean_after_mm, 1e-6);
  }
}

TEST(ConstraintCrossValidation, HeldOutErrorReflectsTheContactNoise) {
  const KinematicModel model = builtinModel("panda");
  const ConstraintSet set = simulated(model, 0.05, 32);
  const ConstraintCrossValidation cv = crossValidateConstraints(
      model, set, defaultFreeParameters(model), options(ConstraintSplit::kByConfiguration));
  // A 3-D Gaussian of 0.05 mm per axis has a mean length of 0.08 mm.
  EXPECT_GT(cv.mean_after_mm, 0.04);
  EXPECT_LT(cv.mean_after_mm, 0.3);
}

TEST(ConstraintCrossValidation, OneToolPositionCannotBeSplitByPosition) {
  const KinematicModel model = builtinModel("panda");
  const ConstraintSet set = selectPositions(simulated(model, 0.0, 33), {"position_1"}, true);
  EXPECT_THROW(crossValidateConstraints(model, set, defaultFreeParameters(model),
                                        options(ConstraintSplit::kByToolPosition)),
               InputError);
}

}  // namespace
}  // namespace kincal
