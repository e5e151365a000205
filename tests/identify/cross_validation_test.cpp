// Cross-validation: folds, held-out errors of a full calibration and of a frames-only baseline,
// failed folds, determinism.
#include "kincal/identify/cross_validation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "kincal/io/builtin_models.hpp"
#include "kincal/measure/error_statistics.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/input_error.hpp"
#include "kincal/campaign/simulation.hpp"

namespace kincal {
namespace {

struct Cell {
  KinematicModel model = builtinModel("irb140");
  Eigen::VectorXd truth;
  MeasurementSet data;
  std::vector<Eigen::VectorXd> validation_poses;

  Cell(std::uint64_t seed, int poses, double sigma_mm) {
    Random rng(seed);
    truth = drawParameterErrors(model, {}, rng);
    data = simulateMeasurements(
        model, truth, randomConfigurations(model, poses, rng),
        sigma_mm > 0.0 ? NoiseModel::gaussian(sigma_mm) : NoiseModel::none(), rng);
    validation_poses = randomConfigurations(model, 1000, rng);
  }

  FitFunction calibrationFit() const {
    return makeCalibrationFit(model, defaultFreeParameters(model), {}, {});
  }
  FittedModel nominal() const {
    return {true, "nominal", model, Eigen::VectorXd::Zero(parameterCount(model))};
  }
};

CrossValidationOptions kFold(int k, std::uint64_t seed = 1) {
  CrossValidationOptions options;
  options.scheme = CrossValidationScheme::kKFold;
  options.folds = k;
  options.seed = seed;
  return options;
}

TEST(CrossValidationFolds, KFoldPartitionsThePosesEvenly) {
  const std::vector<std::vector<int>> folds = crossValidationFolds(23, kFold(5, 9));
  ASSERT_EQ(folds.size(), 5u);
  std::vector<int> seen(23, 0);
  for (const std::vector<int>& fold : folds) {
    EXPECT_TRUE(fold.size() == 4u || fold.size() == 5u);
    EXPECT_TRUE(std::is_sorted(fold.begin(), fold.end()));
    for (int i : fold) ++seen[static_cast<size_t>(i)];
  }
  for (int count : seen) EXPECT_EQ(count, 1);
  EXPECT_EQ(folds, crossValidationFolds(23, kFold(5, 9)));
  EXPECT_NE(folds, crossValidationFolds(23, kFold(5, 10)));
}

TEST(CrossValidationFolds, LeaveOneOutAndHoldOut) {
  CrossValidationOptions loo;
  loo.scheme = CrossValidationScheme::kLeaveOneOut;
  const std::vector<std::vector<int>> folds = crossValidationFolds(7, loo);
  ASSERT_EQ(folds.size(), 7u);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(folds[static_cast<size_t>(i)], std::vector<int>{i});

  CrossValidationOptions holdout;
  holdout.scheme = CrossValidationScheme::kHoldOut;
  holdout.holdout_fraction = 0.25;
  EXPECT_EQ(crossValidationFolds(40, holdout).at(0).size(), 10u);
  holdout.holdout_fraction = 0.01;
  EXPECT_EQ(crossValidationFolds(40, holdout).at(0).size(), 1u);
  holdout.holdout_fraction = 0.99;
  EXPECT_EQ(crossValidationFolds(40, holdout).at(0).size(), 39u);

  EXPECT_THROW(crossValidationFolds(4, kFold(5)), InputError);
  EXPECT_THROW(crossValidationFolds(1, loo), InputError);
  EXPECT_THROW(kFold(1).validate(), InputError);
  holdout.holdout_fraction = 1.0;
  EXPECT_THROW(holdout.validate(), InputError);
  CrossValidationScheme scheme;
  EXPECT_TRUE(parseCrossValidationScheme("loo", &scheme));
  EXPECT_EQ(scheme, CrossValidationScheme::kLeaveOneOut);
  EXPECT_FALSE(parseCrossValidationScheme("jackknife", &scheme));
}

TEST(CrossValidation, ZeroNoiseHeldOutErrorsVanish) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Cell cell(seed, 40, 0.0);
    const CrossValidationResult cv =
        crossValidate(cell.data, kFold(5), cell.calibrationFit(), {}, cell.nominal());
    ASSERT_EQ(cv.status, CrossValidationStatus::kOk) << cv.briefReport();
    EXPECT_EQ(cv.fold_count, 5);
    EXPECT_EQ(cv.failed_folds, 0);
    ASSERT_EQ(cv.poses.size(), 40u);
    EXPECT_LT(cv.after.max_mm, 1e-6) << "seed " << seed;
    EXPECT_LT(cv.training.max_mm, 1e-6);
    EXPECT_GT(cv.before.mean_mm, 0.5);
    EXPECT_TRUE(cv.has_before);
    for (size_t i = 0; i < cv.poses.size(); ++i) {
      const HeldOutPose& h = cv.poses[i];
      EXPECT_EQ(h.pose, static_cast<int>(i));
      const FoldResult& fold = cv.folds[static_cast<size_t>(h.fold)];
      EXPECT_TRUE(std::binary_search(fold.held_out.begin(), fold.held_out.end(), h.pose));
      EXPECT_FALSE(std::binary_search(fold.training.begin(), fold.training.end(), h.pose));
      EXPECT_NEAR(h.error_mm, h.residual_mm.norm(), 1e-15);
    }
  }
}

TEST(CrossValidation, LeaveOneOutHoldsEachPoseOutOnce) {
  const Cell cell(4, 25, 0.0);
  CrossValidationOptions loo;
  loo.scheme = CrossValidationScheme::kLeaveOneOut;
  const CrossValidationResult cv = crossValidate(cell.data, loo, cell.calibrationFit());
  EXPECT_EQ(cv.fold_count, 25);
  ASSERT_EQ(cv.folds.size(), 25u);
  ASSERT_EQ(cv.poses.size(), static_cast<size_t>(25 - cv.failed_folds)) << cv.briefReport();
  EXPECT_EQ(cv.failed_folds, 0) << cv.briefReport();
  for (const FoldResult& fold : cv.folds) {
    EXPECT_EQ(fold.held_out, std::vector<int>{fold.fold});
    EXPECT_EQ(fold.training.size(), 24u);
  }
  std::set<int> held;
  for (const HeldOutPose& h : cv.poses) {
    EXPECT_EQ(h.fold, h.pose);
    EXPECT_TRUE(held.insert(h.pose).second);
    EXPECT_LT(h.error_mm, 1e-6);
  }
  EXPECT_FALSE(cv.has_before);
  EXPECT_TRUE(std::isnan(cv.poses.at(0).before_mm));
}

// Measured over seeds 1..10 (irb140, 40 poses, Gaussian noise 0.1 mm, 5-fold): training RMS
// 0.144 mm, held-out RMS 0.200 mm, the calibrated model against 1000 new noisy measurements
// 0.197 mm and against the noise-free true robot 0.092 mm. The held-out error estimates the
// error against new measurements, which includes the instrument's noise; removing it,
// sqrt(rms^2 - 3 sigma^2), estimates the error against the true robot.
TEST(CrossValidation, HeldOutErrorExceedsTrainingErrorAndPredictsValidation) {
  const double sigma = 0.1;
  double sum_cv = 0.0, sum_noisy = 0.0, sum_corrected = 0.0, sum_true = 0.0;
  const int seeds = 10;
  for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
    const Cell cell(seed, 40, sigma);
    const FitFunction fit = cell.calibrationFit();
    const CrossValidationResult cv = crossValidate(cell.data, kFold(5), fit, {}, cell.nominal());
    ASSERT_EQ(cv.status, CrossValidationStatus::kOk) << cv.briefReport();
    EXPECT_GT(cv.after.rms_mm, cv.training.rms_mm) << "seed " << seed;
    EXPECT_GT(cv.after.mean_mm, cv.training.mean_mm) << "seed " << seed;
    EXPECT_LT(cv.after.rms_mm, 0.2 * cv.before.rms_mm);

    const FittedModel all = fit(cell.data);
    ASSERT_TRUE(all.ok) << all.message;
    Random rng(100 + seed);
    const MeasurementSet exact = simulateMeasurements(cell.model, cell.truth, cell.validation_poses,
                                                      NoiseModel::none(), rng);
    const MeasurementSet noisy = simulateMeasurements(cell.model, cell.truth, cell.validation_poses,
                                                      NoiseModel::gaussian(sigma), rng);
    sum_cv += cv.after.rms_mm;
    sum_noisy += positionErrors(cell.model, all.error, noisy).rms_mm;
    sum_true += positionErrors(cell.model, all.error, exact).rms_mm;
    sum_corrected +=
        std::sqrt(std::max(0.0, cv.after.rms_mm * cv.after.rms_mm - 3.0 * sigma * sigma));
  }
  const double cv_rms = sum_cv / seeds, noisy_rms = sum_noisy / seeds;
  const double corrected_rms = sum_corrected / seeds, true_rms = sum_true / seeds;
  RecordProperty("cv_rms_mm", std::to_string(cv_rms));
  RecordProperty("validation_noisy_rms_mm", std::to_string(noisy_rms));
  RecordProperty("cv_noise_removed_rms_mm", std::to_string(corrected_rms));
  RecordProperty("validation_true_rms_mm", std::to_string(true_rms));
  EXPECT_NEAR(cv_rms / noisy_rms, 1.0, 0.08);
  EXPECT_NEAR(corrected_rms / true_rms, 1.0, 0.15);
}

TEST(CrossValidation, FramesOnlyBaselineRunsThroughTheSameCode) {
  const Cell cell(5, 40, 0.05);
  std::vector<int> frames;
  for (int k = 0; k < 6; ++k) frames.push_back(k);
  for (int k = parameterCount(cell.model) - 3; k < parameterCount(cell.model); ++k) {
    frames.push_back(k);
  }
  const FitFunction frames_only = makeCalibrationFit(cell.model, frames, {}, {});
  const CrossValidationResult baseline =
      crossValidate(cell.data, kFold(5), frames_only, {}, cell.nominal());
  const CrossValidationResult full =
      crossValidate(cell.data, kFold(5), cell.calibrationFit(), {}, cell.nominal());
  ASSERT_TRUE(baseline.usable() && full.usable());
  EXPECT_DOUBLE_EQ(baseline.before.rms_mm, full.before.rms_mm);
  EXPECT_LT(baseline.after.rms_mm, baseline.before.rms_mm);
  EXPECT_LT(full.after.rms_mm, 0.2 * baseline.after.rms_mm);
}

TEST(CrossValidation, FailedFoldsAreCountedAndLeftOut) {
  const Cell cell(6, 30, 0.0);
  const FitFunction real = cell.calibrationFit();
  // Fails whenever pose 0 is held out (the training set lacks its measurement).
  const FitFunction flaky = [&](const MeasurementSet& training) {
    for (const Measurement& m : training.measurements) {
      if (m.q.isApprox(cell.data.measurements[0].q)) return real(training);
    }
    return FittedModel{false, "refused", cell.model, Eigen::VectorXd()};
  };
  const CrossValidationResult cv = crossValidate(cell.data, kFold(5), flaky, {}, cell.nominal());
  EXPECT_EQ(cv.status, CrossValidationStatus::kSomeFoldsFailed);
  EXPECT_TRUE(cv.usable());
  EXPECT_EQ(cv.failed_folds, 1);
  int failed_size = 0;
  for (const FoldResult& fold : cv.folds) {
    if (fold.ok) continue;
    EXPECT_EQ(fold.message, "refused");
    EXPECT_TRUE(std::binary_search(fold.held_out.begin(), fold.held_out.end(), 0));
    failed_size = static_cast<int>(fold.held_out.size());
  }
  EXPECT_EQ(failed_size, 6);
  EXPECT_EQ(cv.after.count, 30 - failed_size);
  EXPECT_EQ(cv.before.count, 30 - failed_size);
  EXPECT_EQ(static_cast<int>(cv.poses.size()), 30 - failed_size);
  for (const HeldOutPose& h : cv.poses) EXPECT_NE(h.pose, 0);
  EXPECT_LT(cv.after.max_mm, 1e-6);
  EXPECT_NE(cv.briefReport().find("refused"), std::string::npos);

  const FitFunction never = [&](const MeasurementSet&) {
    return FittedModel{false, "no", cell.model, Eigen::VectorXd()};
  };
  const CrossValidationResult none = crossValidate(cell.data, kFold(3), never);
  EXPECT_EQ(none.status, CrossValidationStatus::kAllFoldsFailed);
  EXPECT_FALSE(none.usable());
  EXPECT_EQ(none.failed_folds, 3);
  EXPECT_TRUE(none.poses.empty());
  EXPECT_EQ(none.after.count, 0);
}

TEST(CrossValidation, IsDeterministicForASeed) {
  const Cell cell(8, 30, 0.1);
  CrossValidationOptions holdout;
  holdout.scheme = CrossValidationScheme::kHoldOut;
  holdout.holdout_fraction = 0.3;
  holdout.seed = 42;
  const CrossValidationResult a = crossValidate(cell.data, holdout, cell.calibrationFit());
  const CrossValidationResult b = crossValidate(cell.data, holdout, cell.calibrationFit());
  ASSERT_EQ(a.poses.size(), 9u);
  ASSERT_EQ(a.poses.size(), b.poses.size());
  for (size_t i = 0; i < a.poses.size(); ++i) {
    EXPECT_EQ(a.poses[i].pose, b.poses[i].pose);
    EXPECT_EQ(a.poses[i].error_mm, b.poses[i].error_mm);
  }
  EXPECT_EQ(toJson(a).dump(), toJson(b).dump());
  holdout.seed = 43;
  const CrossValidationResult c = crossValidate(cell.data, holdout, cell.calibrationFit());
  EXPECT_NE(a.folds[0].held_out, c.folds[0].held_out);
}

TEST(CrossValidation, UsesTheGivenPredictionAndWritesTheTable) {
  const Cell cell(9, 20, 0.0);
  // A prediction 1 mm off along x: every held-out residual is (-1, 0, 0).
  const PredictFunction shifted = [](const FittedModel& fitted, const Measurement& m) {
    Eigen::Isometry3d T = predictTargetPose(fitted, m);
    T.translation() += Eigen::Vector3d(1, 0, 0);
    return T;
  };
  const CrossValidationResult cv =
      crossValidate(cell.data, kFold(4), cell.calibrationFit(), shifted);
  ASSERT_TRUE(cv.usable());
  // The fit never sees the shift, so the training residuals are -1 mm along x too.
  EXPECT_NEAR(cv.training.mean_mm, 1.0, 1e-6);
  for (const HeldOutPose& h : cv.poses) {
    EXPECT_NEAR(h.residual_mm.x(), -1.0, 1e-6);
    EXPECT_NEAR(h.error_mm, 1.0, 1e-6);
  }
  const std::string csv = heldOutPosesCsv(cv);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 21);
  EXPECT_EQ(csv.rfind("pose,fold,source_line,dx_mm,dy_mm,dz_mm,error_mm,before_mm,orientation_error_deg,"
                     "before_orientation_deg\n", 0), 0u);
  const nlohmann::json j = toJson(cv);
  EXPECT_EQ(j["poses"].size(), 20u);
  EXPECT_EQ(j["scheme"], "kfold");
  EXPECT_TRUE(j["before"].is_null());
  EXPECT_THROW(crossValidate(cell.data, kFold(4), FitFunction()), InputError);
}

}  // namespace
}  // namespace kincal
