// The README's library example, through the umbrella header alone: a simulated robot is
// written to a measurement file, read back, analysed and calibrated, and the calibrated model
// reproduces the measured positions.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "kincal/kincal.hpp"

namespace kincal {
namespace {

TEST(UmbrellaHeader, TheReadmeExampleCalibratesARobot) {
  KinematicModel model = loadModel("irb140");
  Random rng(3);
  const Eigen::VectorXd true_error = drawParameterErrors(model, {}, rng);
  const MeasurementSet simulated = simulateMeasurements(
      model, true_error, randomConfigurations(model, 30, rng), NoiseModel::none(), rng);
  const std::string path = ::testing::TempDir() + "umbrella_meas.csv";
  writeFileAtomically(path, measurementsToCsv(simulated, model));

  MeasurementSet data = readMeasurementCsv(path, model);
  Eigen::MatrixXd J = identificationJacobian(model, configurations(data));
  IdentifiabilityResult analysis =
      analyzeIdentifiability(model, J, defaultFreeParameters(model), {});
  CalibrationResult result = calibrate(model, data, analysis.identifiable, {});
  ASSERT_TRUE(result.usable()) << result.message;
  const KinematicModel calibrated = withCorrections(model, result.error);
  EXPECT_LT(positionErrors(calibrated, Eigen::VectorXd::Zero(parameterCount(calibrated)), data).max_mm,
            1e-5);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace kincal
