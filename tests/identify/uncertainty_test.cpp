// Parameter covariance sigma^2 (J^T J)^-1, the TCP uncertainty it predicts, and a Monte Carlo
// check: many noise realisations of one true robot measured at the same poses, whose observed
// spread must match the prediction.
#include "kincal/identify/uncertainty.hpp"

#include <gtest/gtest.h>

#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "kincal/io/builtin_models.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/identify/identifiability.hpp"
#include "kincal/input_error.hpp"
#include "kincal/model/jacobian.hpp"
#include "kincal/identify/levenberg_marquardt.hpp"
#include "kincal/campaign/simulation.hpp"

namespace kincal {
namespace {

TcpUncertainty ofDiagonal(double a, double b, double c) {
  return tcpUncertaintyOf(Eigen::Vector3d(a, b, c).asDiagonal().toDenseMatrix(),
                          Eigen::Vector3d::Zero());
}

TEST(TcpRadius, MatchesTheChiSquareQuantilesOfRoundAndFlatGaussians) {
  // sqrt of the 95% quantiles of chi-square with 3, 2 and 1 degrees of freedom.
  EXPECT_NEAR(ofDiagonal(1, 1, 1).radius_95_mm, 2.7954834829, 1e-4);
  EXPECT_NEAR(ofDiagonal(4, 4, 0).radius_95_mm, 2.0 * 2.4477468307, 2e-4);
  EXPECT_NEAR(ofDiagonal(0, 0, 9).radius_95_mm, 3.0 * 1.9599639845, 1e-4);
  EXPECT_DOUBLE_EQ(ofDiagonal(0, 0, 0).radius_95_mm, 0.0);
  const TcpUncertainty t = ofDiagonal(4, 1, 0.25);
  EXPECT_NEAR(t.rms_radius_mm, std::sqrt(5.25), 1e-12);
  EXPECT_NEAR(t.principal_sigma_mm[0], 2.0, 1e-12);
  EXPECT_NEAR(t.sigma_mm[2], 0.5, 1e-12);
  EXPECT_NEAR(std::abs(t.principal_axes.col(0).x()), 1.0, 1e-12);
}

TEST(TcpRadius, AgreesWithSamplingForAnAnisotropicCovariance) {
  Eigen::Matrix3d A;
  A << 1.0, 0.3, -0.2, 0.0, 0.5, 0.4, 0.1, 0.0, 0.2;
  const Eigen::Matrix3d C = A * A.transpose();
  const TcpUncertainty t = tcpUncertaintyOf(C, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(probabilityWithinRadius(C, t.radius_95_mm), 0.95, 1e-6);
  const Eigen::Matrix3d L = C.llt().matrixL();
  Random rng(3);
  const int samples = 200000;
  int inside = 0;
  for (int i = 0; i < samples; ++i) {
    const Eigen::Vector3d z(rng.gaussian(), rng.gaussian(), rng.gaussian());
    if ((L * z).norm() <= t.radius_95_mm) ++inside;
  }
  // Binomial standard error at 200000 samples: 0.0005.
  EXPECT_NEAR(static_cast<double>(inside) / samples, 0.95, 0.002);
  EXPECT_TRUE(t.p_world_tcp_mm.isApprox(Eigen::Vector3d(1, 2, 3)));
}

// One true irb140 with paper-sized errors, measured at fixed poses with Gaussian noise.
struct Scenario {
  KinematicModel model = builtinModel("irb140");
  Eigen::VectorXd truth;
  std::vector<Eigen::VectorXd> poses, validation;
  IdentifiabilityResult analysis;

  Scenario(int pose_count, int validation_count) {
    Random rng(7);
    truth = drawParameterErrors(model, {}, rng);
    poses = randomConfigurations(model, pose_count, rng);
    validation = randomConfigurations(model, validation_count, rng);
    analysis = analyzeIdentifiability(model, identificationJacobian(model, poses),
                                      defaultFreeParameters(model), {});
  }

  MeasurementSet measure(double sigma_mm, std::uint64_t seed) const {
    Random rng(seed);
    return simulateMeasurements(model, truth, poses, NoiseModel::gaussian(sigma_mm), rng);
  }
};

TEST(ParameterUncertainty, IsSigmaSquaredTimesTheInverseNormalMatrix) {
  const Scenario s(40, 0);
  const MeasurementSet data = s.measure(0.05, 1);
  const CalibrationResult fit = calibrate(s.model, data, s.analysis.identifiable, {});
  ASSERT_EQ(fit.status, SolverStatus::kConverged) << fit.message;
  const ParameterUncertainty u = estimateUncertainty(s.model, data, fit);
  ASSERT_TRUE(u.usable()) << u.message;
  const int p = static_cast<int>(fit.parameters.size());
  EXPECT_EQ(u.equations, 120);
  EXPECT_EQ(u.degrees_of_freedom, 120 - p);

  // Residuals and the unscaled normal matrix, directly.
  const Eigen::MatrixXd J_all =
      identificationJacobian(s.model, configurations(data), fit.error, Rows::kPosition);
  Eigen::MatrixXd J(J_all.rows(), p);
  for (int c = 0; c < p; ++c) J.col(c) = J_all.col(fit.parameters[static_cast<size_t>(c)]);
  double rss = 0.0;
  for (const Measurement& m : data.measurements) {
    rss +=
        (m.p_world_tcp_mm - forwardKinematics(s.model, m.q, fit.error).translation()).squaredNorm();
  }
  EXPECT_NEAR(u.residual_sum_squares_mm2, rss, 1e-9 * rss);
  const double sigma2 = rss / (120 - p);
  EXPECT_NEAR(u.sigma_from_residuals_mm, std::sqrt(sigma2), 1e-12);
  EXPECT_FALSE(u.sigma_known);
  const Eigen::MatrixXd expected = sigma2 * (J.transpose() * J).inverse();
  EXPECT_LT((u.covariance - expected).norm(), 1e-6 * expected.norm());
  for (int c = 0; c < p; ++c) {
    EXPECT_NEAR(u.sigmas[static_cast<size_t>(c)].standard_error, std::sqrt(expected(c, c)),
                1e-6 * std::sqrt(expected(c, c)));
    EXPECT_EQ(
        u.sigmas[static_cast<size_t>(c)].unit,
        s.model.chain[static_cast<size_t>(fit.parameters[static_cast<size_t>(c)])].isRotation()
            ? "rad"
            : "mm");
  }

  // Correlations: symmetric, unit diagonal, in [-1, 1]; the pairs listed largest first.
  EXPECT_LT((u.correlation - u.correlation.transpose()).norm(), 1e-12);
  EXPECT_LT((u.correlation.diagonal() - Eigen::VectorXd::Ones(p)).norm(), 1e-12);
  EXPECT_LE(u.correlation.cwiseAbs().maxCoeff(), 1.0 + 1e-12);
  ASSERT_EQ(u.most_correlated.size(), 10u);
  for (size_t i = 1; i < u.most_correlated.size(); ++i) {
    EXPECT_GE(std::abs(u.most_correlated[i - 1].correlation),
              std::abs(u.most_correlated[i].correlation));
  }
  double largest_off_diagonal = 0.0;
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < p; ++j) {
      if (i != j)
        largest_off_diagonal = std::max(largest_off_diagonal, std::abs(u.correlation(i, j)));
    }
  }
  EXPECT_NEAR(std::abs(u.most_correlated[0].correlation), largest_off_diagonal, 1e-12);

  // A known instrument sigma replaces the estimate and scales the covariance.
  UncertaintyOptions known;
  known.instrument_sigma_mm = 0.2;
  const ParameterUncertainty k = estimateUncertainty(s.model, data, fit, known);
  ASSERT_TRUE(k.usable());
  EXPECT_TRUE(k.sigma_known);
  EXPECT_DOUBLE_EQ(k.sigma_mm, 0.2);
  EXPECT_DOUBLE_EQ(k.sigma_from_residuals_mm, u.sigma_from_residuals_mm);
  EXPECT_LT((k.covariance - (0.04 / sigma2) * u.covariance).norm(), 1e-9 * k.covariance.norm());
  EXPECT_LT((k.correlation - u.correlation).norm(), 1e-12);

  const nlohmann::json j = toJson(u);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["parameters"].size(), static_cast<size_t>(p));
  EXPECT_EQ(j["correlation"]["matrix"].size(), static_cast<size_t>(p));
  EXPECT_NE(u.briefReport().find("+-"), std::string::npos);
}

TEST(ParameterUncertainty, SaysWhenItCannotBeComputed) {
  const Scenario s(10, 0);
  const MeasurementSet data = s.measure(0.05, 2);

  // base.rz and j1.theta turn about the same axis: J^T J is singular.
  const std::vector<int> redundant = {findParameter(s.model, "base.rz"),
                                      findParameter(s.model, "j1.theta"),
                                      findParameter(s.model, "j2.theta")};
  // The solver itself refuses such a problem; told to solve it anyway, it returns a result
  // whose uncertainty must then be refused too.
  SolverOptions anyway;
  anyway.max_condition = std::numeric_limits<double>::infinity();
  EXPECT_EQ(calibrate(s.model, data, redundant, {}).status, SolverStatus::kIllConditioned);
  CalibrationResult fit = calibrate(s.model, data, redundant, anyway);
  ASSERT_TRUE(fit.usable()) << fit.message;
  EXPECT_EQ(estimateUncertainty(s.model, data, fit).status, UncertaintyStatus::kRankDeficient);

  // As many equations as parameters (3 poses, 9 parameters): no residual degrees of freedom,
  // unless the instrument's sigma is known.
  const std::vector<int> nine(s.analysis.identifiable.begin(), s.analysis.identifiable.begin() + 9);
  const MeasurementSet three = subset(data, {0, 1, 2});
  fit = calibrate(s.model, three, nine, {});
  ASSERT_TRUE(fit.usable()) << fit.message;
  const ParameterUncertainty none = estimateUncertainty(s.model, three, fit);
  EXPECT_EQ(none.status, UncertaintyStatus::kNoDegreesOfFreedom);
  EXPECT_EQ(none.degrees_of_freedom, 0);
  UncertaintyOptions known;
  known.instrument_sigma_mm = 0.05;
  EXPECT_EQ(estimateUncertainty(s.model, three, fit, known).status, UncertaintyStatus::kOk);

  // A calibration that did not run.
  CalibrationResult failed;
  failed.error = Eigen::VectorXd::Zero(parameterCount(s.model));
  const ParameterUncertainty invalid = estimateUncertainty(s.model, data, failed);
  EXPECT_EQ(invalid.status, UncertaintyStatus::kInvalidProblem);
  EXPECT_THROW(predictTcpUncertainty(s.model, failed.error, invalid, s.poses[0]), InputError);

  UncertaintyOptions bad;
  bad.instrument_sigma_mm = -1.0;
  EXPECT_THROW(bad.validate(), InputError);
  bad = UncertaintyOptions();
  bad.correlated_pairs = -1;
  EXPECT_THROW(bad.validate(), InputError);
  EXPECT_THROW(estimateUncertainty(s.model, data, CalibrationResult()), InputError);
}

// Monte Carlo: 200 noise realisations of the same true robot at the same 50 poses, Gaussian
// sigma 0.1 mm. Measured on this scenario (irb140, seed 7, 27 identifiable parameters): observed
// over predicted standard error of every parameter 0.936..1.088; per-axis TCP sigma at the 20
// validation poses 0.907..1.110, RMS radius 0.950..1.019; 95.7% of the TCP errors inside the
// predicted 95% radius; the residual sigma averages 0.0995 mm and scatters by 0.0062 mm (theory
// 0.0064). With 200 realisations a sample standard deviation itself scatters by 1/sqrt(400) = 5%,
// hence the bounds below.
TEST(ParameterUncertainty, PredictedSpreadMatchesMonteCarlo) {
  const double sigma = 0.1;
  const int realisations = 200;
  const Scenario s(50, 20);
  const std::vector<int>& free = s.analysis.identifiable;
  const int p = static_cast<int>(free.size());
  ASSERT_TRUE(s.analysis.reached_threshold);

  // The prediction, from the first realisation with the instrument's sigma known.
  UncertaintyOptions known;
  known.instrument_sigma_mm = sigma;
  ParameterUncertainty predicted;
  CalibrationResult first;
  std::vector<TcpUncertainty> tcp_predicted;

  std::vector<Eigen::VectorXd> identified;
  std::vector<std::vector<Eigen::Vector3d>> tcp_errors;
  std::vector<double> sigma_estimates;
  for (int r = 0; r < realisations; ++r) {
    const MeasurementSet data = s.measure(sigma, 1000 + static_cast<std::uint64_t>(r));
    const CalibrationResult fit = calibrate(s.model, data, free, {});
    ASSERT_TRUE(fit.usable()) << "realisation " << r << ": " << fit.message;
    const ParameterUncertainty estimated = estimateUncertainty(s.model, data, fit);
    ASSERT_TRUE(estimated.usable()) << estimated.message;
    sigma_estimates.push_back(estimated.sigma_from_residuals_mm);
    if (r == 0) {
      first = fit;
      predicted = estimateUncertainty(s.model, data, fit, known);
      ASSERT_TRUE(predicted.usable());
      for (const Eigen::VectorXd& q : s.validation) {
        tcp_predicted.push_back(predictTcpUncertainty(s.model, fit.error, predicted, q));
      }
    }
    Eigen::VectorXd values(p);
    for (int c = 0; c < p; ++c) values[c] = fit.error[free[static_cast<size_t>(c)]];
    identified.push_back(values);
    std::vector<Eigen::Vector3d> errors;
    for (const Eigen::VectorXd& q : s.validation) {
      errors.push_back(forwardKinematics(s.model, q, fit.error).translation() -
                       forwardKinematics(s.model, q, s.truth).translation());
    }
    tcp_errors.push_back(errors);
  }

  // Parameters: observed standard deviation over realisations against the predicted one.
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(p);
  for (const Eigen::VectorXd& v : identified) mean += v;
  mean /= realisations;
  Eigen::VectorXd observed = Eigen::VectorXd::Zero(p);
  for (const Eigen::VectorXd& v : identified) observed += (v - mean).cwiseAbs2();
  observed = (observed / (realisations - 1)).cwiseSqrt();
  double parameter_ratio_min = 1e300, parameter_ratio_max = 0.0;
  for (int c = 0; c < p; ++c) {
    const ParameterSigma& ps = predicted.sigmas[static_cast<size_t>(c)];
    const double ratio = observed[c] / ps.standard_error;
    parameter_ratio_min = std::min(parameter_ratio_min, ratio);
    parameter_ratio_max = std::max(parameter_ratio_max, ratio);
    EXPECT_GT(ratio, 0.85) << ps.name;
    EXPECT_LT(ratio, 1.15) << ps.name;
  }

  // TCP errors at the validation poses: covariance over realisations against the prediction.
  int inside = 0;
  double axis_ratio_min = 1e300, axis_ratio_max = 0.0, rms_ratio_min = 1e300, rms_ratio_max = 0.0;
  for (size_t i = 0; i < s.validation.size(); ++i) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const auto& e : tcp_errors) m += e[i];
    m /= realisations;
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const auto& e : tcp_errors) {
      C += (e[i] - m) * (e[i] - m).transpose();
      if (e[i].norm() <= tcp_predicted[i].radius_95_mm) ++inside;
    }
    C /= realisations - 1;
    const TcpUncertainty& t = tcp_predicted[i];
    for (int a = 0; a < 3; ++a) {
      const double ratio = std::sqrt(C(a, a)) / t.sigma_mm[a];
      axis_ratio_min = std::min(axis_ratio_min, ratio);
      axis_ratio_max = std::max(axis_ratio_max, ratio);
      EXPECT_GT(ratio, 0.8) << "validation pose " << i << " axis " << a;
      EXPECT_LT(ratio, 1.2) << "validation pose " << i << " axis " << a;
    }
    const double rms_ratio = std::sqrt(C.trace()) / t.rms_radius_mm;
    rms_ratio_min = std::min(rms_ratio_min, rms_ratio);
    rms_ratio_max = std::max(rms_ratio_max, rms_ratio);
    EXPECT_GT(rms_ratio, 0.88) << "validation pose " << i;
    EXPECT_LT(rms_ratio, 1.12) << "validation pose " << i;
    // The identification is unbiased: the mean error is small against its spread.
    EXPECT_LT(m.norm(), 0.3 * t.rms_radius_mm) << "validation pose " << i;
  }
  const double coverage =
      static_cast<double>(inside) / (realisations * static_cast<double>(s.validation.size()));
  RecordProperty("parameter_ratio",
                 std::to_string(parameter_ratio_min) + ".." + std::to_string(parameter_ratio_max));
  RecordProperty("tcp_axis_ratio",
                 std::to_string(axis_ratio_min) + ".." + std::to_string(axis_ratio_max));
  RecordProperty("tcp_rms_ratio",
                 std::to_string(rms_ratio_min) + ".." + std::to_string(rms_ratio_max));
  RecordProperty("coverage_95", std::to_string(coverage));
  EXPECT_GT(coverage, 0.93);
  EXPECT_LT(coverage, 0.97);

  // Sigma from the residuals: unbiased to within 2%, and scattered as a chi distribution with
  // 3 m - p degrees of freedom is, sigma / sqrt(2 (3 m - p)) (0.0064 mm here).
  double sum = 0.0;
  double sum_squares = 0.0;
  for (double e : sigma_estimates) {
    sum += e;
    sum_squares += e * e;
  }
  const double sigma_mean = sum / realisations;
  const double sigma_spread = std::sqrt(sum_squares / realisations - sigma_mean * sigma_mean);
  const double expected_spread = sigma / std::sqrt(2.0 * predicted.degrees_of_freedom);
  EXPECT_NEAR(sigma_mean, sigma, 0.02 * sigma);
  EXPECT_GT(sigma_spread, 0.8 * expected_spread);
  EXPECT_LT(sigma_spread, 1.2 * expected_spread);
  RecordProperty("sigma_mean_mm", std::to_string(sigma_mean));
  RecordProperty("sigma_spread_mm", std::to_string(sigma_spread));
}

}  // namespace
}  // namespace kincal
