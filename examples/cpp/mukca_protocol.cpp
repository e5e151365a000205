// MUKCa's protocol run through the kincal library: their unknowns and their regulariser, to
// compare kincal's default with the published figures on the same data and the same terms.
//
// MUKCa (platonics-delft/kinematics_calibration) fits x y z roll pitch yaw of the origin of
// joints 1-7 and of the ball joint (48 unknowns; no joint offsets, the yaw of an origin acts as
// one; exact redundancies kept), with the cost
//   per tool position: (1/N) sum_i |p_i - c|^2 (m^2) + (|c0 - c1| - 0.05 m)^2
//   + 1e-4 * (number of tool positions) * sum (parameter - nominal)^2 (m, rad).
// In kincal's units (residuals over the contact sigma s = 0.05 mm) that ridge is a Gaussian
// prior of width s / sqrt(1e-4 N) per parameter (mm, mrad): 0.645 for N = 60 configurations.
//
//   mukca_protocol SOCKETS_DIR URDF TRAIN_POSITION [HELD_OUT_POSITION ...]
//   (no held-out positions given: every other one)
#include <fmt/core.h>

#include <cmath>
#include <string>
#include <vector>

#include "kincal/kincal.hpp"

namespace {

using namespace kincal;

/// Their unknowns: the origin rows of the moving joints and of ball_joint.
std::vector<int> mukcaUnknowns(const KinematicModel& model) {
  const std::vector<std::string> names = parameterNames(model);
  std::vector<int> out;
  for (size_t k = 0; k < names.size(); ++k) {
    const std::string& n = names[k];
    const bool joint = n.rfind("panda_joint", 0) == 0 && n.rfind("panda_joint8", 0) != 0;
    const bool ball = n.rfind("ball_joint.", 0) == 0;
    if ((joint || ball) && n.find(".theta") == std::string::npos) out.push_back(static_cast<int>(k));
  }
  return out;
}

void print(const char* label, const KinematicModel& model, const ConstraintSet& train,
           const ConstraintSet& test, const Eigen::VectorXd& error) {
  fmt::print("{:<44} training {:.3f} mm   held out {:.3f} mm\n", label,
             constraintConsistency(model, train, error).mean_mm,
             constraintConsistency(model, test, error).mean_mm);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    fmt::print(stderr, "usage: {} SOCKETS_DIR URDF TRAIN_POSITION [HELD_OUT_POSITION ...]\n", argv[0]);
    return 1;
  }
  try {
    UrdfImportOptions urdf;
    urdf.tip_link = "ball_link";
    const KinematicModel model = readUrdf(argv[2], urdf);
    SocketReadOptions read;
    read.socket_distance_mm = 50.0;
    const ConstraintSet all = readSocketFolder(argv[1], model, read);
    validateConstraintSet(all, model);
    const ConstraintSet train = selectPositions(all, {argv[3]}, true);
    std::vector<std::string> held_out(argv + 4, argv + argc);
    const ConstraintSet test = held_out.empty() ? selectPositions(all, {argv[3]}, false)
                                                : selectPositions(all, held_out, true);
    print("nominal", model, train, test, Eigen::VectorXd::Zero(parameterCount(model)));

    ConstraintCalibrationOptions mukca;
    const double ridge = read.contact_sigma_mm / std::sqrt(1e-4 * configurationCount(train));
    mukca.prior_length_mm = ridge;
    mukca.prior_angle_rad = ridge * 1e-3;
    mukca.max_condition = 1e300;  // their unknowns include exact redundancies: the ridge decides
    const ConstraintCalibrationResult theirs = calibrateConstraints(
        model, train, mukcaUnknowns(model), mukca, constraintClosedFormStart(model, train));
    print(fmt::format("MUKCa's unknowns and ridge ({:.3f} mm, mrad)", ridge).c_str(), model, train,
          test, theirs.error);

    for (ConstraintRule rule : {ConstraintRule::kCrossValidatedPrior, ConstraintRule::kConditionNumber}) {
      ConstraintRunOptions options;
      options.rule = rule;
      const ConstraintRun run =
          runConstraintCalibration(model, train, defaultFreeParameters(model), options);
      const std::string label = rule == ConstraintRule::kCrossValidatedPrior
                                    ? fmt::format("kincal --select cv (prior x{:g})", run.prior_scale)
                                    : std::string("kincal --select paper");
      print(label.c_str(), model, train, test, run.result.error);
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "mukca_protocol: {}\n", e.what());
    return 2;
  }
  return 0;
}
