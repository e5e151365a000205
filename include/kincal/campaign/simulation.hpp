// kincal: the simulated calibration of the paper's Sec. 5.
//
// The "simulated pose model" is the nominal model with random parameter errors (the true robot);
// measuring it adds instrument noise to its exact TCP positions. The "estimated pose model" is
// the calibrated one. Everything is drawn from a seeded generator whose output is the same on
// every platform.
//
// Example:
//   Random rng(42);
//   Eigen::VectorXd true_error = drawParameterErrors(model, {}, rng);
//   auto qs = randomConfigurations(model, 30, rng);
//   MeasurementSet data = simulateMeasurements(model, true_error, qs, NoiseModel::uniform(0, 1), rng);
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "kincal/model/kinematic_model.hpp"
#include "kincal/measure/measurement.hpp"
#include "kincal/random.hpp"

namespace kincal {

/// Size of the true parameter errors: uniform in [-length_mm, length_mm] for translations and
/// [-angle_rad, angle_rad] for rotations (the paper: 1 mm and 0.0005 rad).
struct ParameterErrorSpec {
  double length_mm = 1.0;
  double angle_rad = 0.0005;
};

/// Random errors for every parameter of the model (size parameterCount).
Eigen::VectorXd drawParameterErrors(const KinematicModel& model, const ParameterErrorSpec& spec,
                                    Random& rng);

/// Pose-dependent joint errors of a simulated robot (joint_errors.hpp).
struct SimulatedJointErrors {
  /// Gravity deflection: each joint gives way by up to this much at the largest torque of
  /// random link masses (a compliance per joint; rad, or mm for a prismatic joint).
  double deflection_rad = 0.0;
  /// Joint harmonics of orders 1 and 2: coefficients uniform in +-this (rad).
  double harmonic_rad = 0.0;
  /// Gravity in the robot's base frame (m/s^2).
  Eigen::Vector3d gravity_base_m_s2 = Eigen::Vector3d(0.0, 0.0, -9.80665);

  bool any() const { return deflection_rad > 0.0 || harmonic_rad > 0.0; }
};

/// `model` with the joint errors of `spec` as terms, their true coefficients appended to
/// `true_error` (sized like the model's parameters before; the geometry's kept). Deflection: a
/// mass of 2 to 30 kg on the body after each joint, its centre within 300 mm of the joint's
/// frame, known-mass terms whose coefficients (the deflection at the largest torque) are
/// deflection_rad times 0.5 to 1. Nothing is drawn when `spec` is empty.
KinematicModel withSimulatedJointErrors(const KinematicModel& model,
                                        const SimulatedJointErrors& spec, Random& rng,
                                        Eigen::VectorXd* true_error);

/// `count` joint configurations drawn uniformly within the joint limits (joints without limits:
/// [-pi, pi] or [-1000, 1000] mm).
std::vector<Eigen::VectorXd> randomConfigurations(const KinematicModel& model, int count,
                                                  Random& rng);

/// Instrument noise added to each coordinate of a measured position.
struct NoiseModel {
  enum class Kind { kNone, kUniform, kGaussian };
  Kind kind = Kind::kNone;
  double a = 0.0;  ///< uniform: lower bound (mm); gaussian: sigma (mm)
  double b = 0.0;  ///< uniform: upper bound (mm)

  static NoiseModel none() { return {}; }
  /// Uniform in [lo_mm, hi_mm] per coordinate; the paper's is [0, 1].
  static NoiseModel uniform(double lo_mm, double hi_mm) { return {Kind::kUniform, lo_mm, hi_mm}; }
  /// Zero-mean Gaussian of standard deviation sigma_mm per coordinate.
  static NoiseModel gaussian(double sigma_mm) { return {Kind::kGaussian, sigma_mm, 0.0}; }

  /// Parses "none", "uniform:LO:HI" or "gaussian:SIGMA" (mm). Throws InputError.
  static NoiseModel parse(const std::string& text);
  std::string describe() const;
  double draw(Random& rng) const;
};

/// TCP positions of the true robot (model + true_error) at `configurations`, plus noise.
MeasurementSet simulateMeasurements(const KinematicModel& model,
                                    const Eigen::VectorXd& true_error,
                                    const std::vector<Eigen::VectorXd>& configurations,
                                    const NoiseModel& noise, Random& rng);

/// A simulated instrument beyond the paper's: 6-D measurements, several targets per pose,
/// stated standard deviations and gross outliers.
struct SimulatedInstrument {
  NoiseModel position_noise;          ///< per coordinate, mm
  bool measure_orientation = false;   ///< 6-D: the orientation is measured too
  double orientation_noise_rad = 0.0; ///< Gaussian sigma of each component of a small rotation
  /// Targets measured at every pose (indices into model.targets; -1 the TCP), in order.
  std::vector<int> targets = {-1};
  /// Standard deviations written into the measurements (what the user would state).
  Eigen::Vector3d sigma_position_mm = Eigen::Vector3d::Constant(kDefaultSigmaPosition_mm);
  Eigen::Vector3d sigma_orientation_rad =
      Eigen::Vector3d::Constant(kDefaultSigmaOrientation_rad);
  /// Fraction of measurements given a gross error: a position offset of a length uniform in
  /// [outlier_min_mm, outlier_max_mm], in a random direction.
  double outlier_fraction = 0.0;
  double outlier_min_mm = 10.0;
  double outlier_max_mm = 50.0;
};

/// Measurements of the true robot (model + true_error) by `instrument` at `configurations`:
/// one measurement per target and configuration. `outliers`, when given, receives the indices
/// of the measurements given a gross error.
MeasurementSet simulateInstrument(const KinematicModel& model, const Eigen::VectorXd& true_error,
                                  const std::vector<Eigen::VectorXd>& configurations,
                                  const SimulatedInstrument& instrument, Random& rng,
                                  std::vector<int>* outliers = nullptr);

}  // namespace kincal
