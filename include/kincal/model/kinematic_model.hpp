// kincal: a serial robot as a chain of elementary transforms from the world frame to the TCP.
//
// Example:
//   KinematicModel model = builtinModel("irb140-paper");
//   int n = parameterCount(model);                    // 30: one error parameter per transform
//   Eigen::VectorXd error_mm_rad = Eigen::VectorXd::Zero(n);
//   KinematicModel calibrated = withCorrections(model, error_mm_rad);
//
// The model is a value: nominal geometry, joint definitions and the chain. Parameter errors are
// kept apart, as a vector indexed like `chain`, so that the solvers never copy a model.
#pragma once

#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "kincal/model/elementary_transform.hpp"
#include "kincal/model/joint_error_term.hpp"
#include "kincal/model/units.hpp"

namespace kincal {

/// Joint variable kind: a revolute joint adds its angle (rad) to a rotation, a prismatic one its
/// travel (mm) to a translation.
enum class JointType { kRevolute, kPrismatic };

/// One actuated joint with its travel limits (rad for revolute, mm for prismatic).
struct Joint {
  std::string name;
  JointType type = JointType::kRevolute;
  double lower = -1e300;  ///< rad or mm; -1e300: none
  double upper = 1e300;   ///< rad or mm; 1e300: none

};

/// How a group of transforms was written in the model file: kept so that writers and the lint
/// can speak the user's language ("the DH row of j2").
enum class RowConvention { kElementary, kDenavitHartenberg, kModifiedDenavitHartenberg, kHayati };

/// A named run of consecutive transforms in `KinematicModel::chain` (a DH row, the base frame).
struct ChainRow {
  std::string name;  ///< "base", "j1", "tool"...
  RowConvention convention = RowConvention::kElementary;
  int first = 0;  ///< index of the row's first transform in the chain
  int count = 0;  ///< number of transforms in the row
};

/// A serial robot: world -> base -> joints -> flange -> TCP, as one chain of elementary
/// transforms. The TCP pose is the product of the chain, in the world frame.
struct KinematicModel {
  std::string name;
  std::string description;
  std::vector<Joint> joints;
  std::vector<ElementaryTransform> chain;
  std::vector<ChainRow> rows;  ///< optional grouping of `chain`, for reports and writers
  /// Names of the targets fixed to the flange beyond the TCP (SMRs on a nest), each reached
  /// through the transforms whose `target` is its index. Empty for a single-target model.
  std::vector<std::string> targets;
  /// Pose-dependent joint errors (joint_errors.hpp): empty for a rigid model.
  JointErrorModel joint_errors;
};

/// Number of error parameters: one per elementary transform.
inline int parameterCount(const KinematicModel& model) {
  return static_cast<int>(model.chain.size());
}

/// Number of joint variables.
inline int jointCount(const KinematicModel& model) { return static_cast<int>(model.joints.size()); }

/// The parameter names, indexed like `chain`.
std::vector<std::string> parameterNames(const KinematicModel& model);

/// Index of the parameter called `name`, or -1.
int findParameter(const KinematicModel& model, const std::string& name);

/// Whether parameter `k` places a frame rather than the robot's geometry: it belongs to the
/// base row, a tool row ("tool", "tool_rotation") or a target ("target.<name>"). Such values
/// are set by where the instrument and the tool are, not by manufacturing tolerances.
bool isFrameParameter(const KinematicModel& model, int k);

/// The parameters of `candidates` (chain indices, kept in their order) that place a frame.
std::vector<int> frameParameters(const KinematicModel& model, const std::vector<int>& candidates);

/// Indices of the parameters marked `identify` in the model (the default free set).
std::vector<int> defaultFreeParameters(const KinematicModel& model);

/// The model whose nominal values are nominal + `error` (mm, rad; size parameterCount). This is
/// how an identified parameter set becomes a calibrated model.
KinematicModel withCorrections(const KinematicModel& model, const Eigen::VectorXd& error);

/// Index of the target called `name` in `model.targets`, or -1.
int findTarget(const KinematicModel& model, const std::string& name);

/// The model with a target `name` added: a row `target.<name>` of three translations
/// (x, y, z, mm, in the TCP frame, starting at `offset_tcp_mm`), free to identify. Throws
/// InputError when the name is taken.
KinematicModel withTarget(const KinematicModel& model, const std::string& name,
                          const Eigen::Vector3d& offset_tcp_mm = Eigen::Vector3d::Zero());

/// Throws InputError when the model is inconsistent: a joint used by no transform or by two, a
/// joint index out of range, a revolute joint on a translation (or prismatic on a rotation),
/// duplicate or empty parameter names, empty chain, bad limits, a target transform that is
/// not after every transform of the common chain or that carries a joint.
void validateModel(const KinematicModel& model);

/// True when every value of `q` lies within the joint limits.
bool withinLimits(const KinematicModel& model, const Eigen::VectorXd& q);

/// The model's parameters: [{"index", "name", "transform", "unit", "nominal", "joint",
/// "free_by_default"}].
nlohmann::json parametersToJson(const KinematicModel& model);

/// The model's default free parameters (chain indices), plus those named in `free`, minus those
/// in `fixed`. An unknown name is an InputError that lists the model's parameters.
std::vector<int> candidateParameters(const KinematicModel& model,
                                     const std::vector<std::string>& free,
                                     const std::vector<std::string>& fixed,
                                     const std::string& free_option,
                                     const std::string& fix_option);

}  // namespace kincal
