#include "kincal/model/kinematic_model.hpp"

#include <cmath>
#include <set>

#include "kincal/input_error.hpp"
#include "kincal/model/joint_errors.hpp"

namespace kincal {

std::vector<std::string> parameterNames(const KinematicModel& model) {
  std::vector<std::string> names;
  names.reserve(model.chain.size());
  for (const ElementaryTransform& t : model.chain) names.push_back(t.parameter_name);
  return names;
}

int findParameter(const KinematicModel& model, const std::string& name) {
  for (size_t k = 0; k < model.chain.size(); ++k) {
    if (model.chain[k].parameter_name == name) return static_cast<int>(k);
  }
  return -1;
}

bool isFrameParameter(const KinematicModel& model, int k) {
  for (const ChainRow& row : model.rows) {
    const bool frame_row = row.name == "base" || row.name == "tool" ||
                           row.name == "tool_rotation" || row.name.rfind("target.", 0) == 0;
    if (frame_row && k >= row.first && k < row.first + row.count) return true;
  }
  return false;
}

std::vector<int> frameParameters(const KinematicModel& model, const std::vector<int>& candidates) {
  std::vector<int> out;
  for (int k : candidates) {
    if (isFrameParameter(model, k)) out.push_back(k);
  }
  return out;
}

std::vector<int> defaultFreeParameters(const KinematicModel& model) {
  std::vector<int> free;
  for (size_t k = 0; k < model.chain.size(); ++k) {
    if (model.chain[k].identify) free.push_back(static_cast<int>(k));
  }
  return free;
}

KinematicModel withCorrections(const KinematicModel& model, const Eigen::VectorXd& error) {
  if (error.size() != parameterCount(model)) {
    throw InputError("withCorrections: " + std::to_string(error.size()) +
                     " parameter errors given, the model has " +
                     std::to_string(parameterCount(model)));
  }
  KinematicModel corrected = model;
  for (size_t k = 0; k < corrected.chain.size(); ++k) {
    corrected.chain[k].nominal += error[static_cast<Eigen::Index>(k)];
  }
  return corrected;
}

void validateModel(const KinematicModel& model) {
  const std::string where = "model '" + model.name + "'";
  if (model.chain.empty()) throw InputError(where + ": the chain has no transforms");
  std::vector<int> uses(model.joints.size(), 0);
  std::set<std::string> names;
  for (const ElementaryTransform& t : model.chain) {
    if (t.parameter_name.empty()) throw InputError(where + ": a transform has no parameter name");
    if (!names.insert(t.parameter_name).second) {
      throw InputError(where + ": parameter name '" + t.parameter_name + "' is used twice");
    }
    if (!std::isfinite(t.nominal)) {
      throw InputError(where + ": parameter '" + t.parameter_name + "' is not finite");
    }
    if (t.joint < 0) continue;
    if (t.joint >= static_cast<int>(model.joints.size())) {
      throw InputError(where + ": parameter '" + t.parameter_name + "' refers to joint " +
                       std::to_string(t.joint) + ", the model has " +
                       std::to_string(model.joints.size()) + " joints");
    }
    const Joint& joint = model.joints[static_cast<size_t>(t.joint)];
    const bool revolute = joint.type == JointType::kRevolute;
    if (revolute != t.isRotation()) {
      throw InputError(where + ": joint '" + joint.name + "' is " +
                       (revolute ? "revolute" : "prismatic") + " but drives the " +
                       (t.isRotation() ? "rotation" : "translation") + " '" + t.parameter_name +
                       "'");
    }
    if (t.joint_sign != 1.0 && t.joint_sign != -1.0) {
      throw InputError(where + ": joint sign of '" + t.parameter_name + "' must be +1 or -1");
    }
    ++uses[static_cast<size_t>(t.joint)];
  }
  bool in_targets = false;
  for (const ElementaryTransform& t : model.chain) {
    if (t.target >= static_cast<int>(model.targets.size())) {
      throw InputError(where + ": parameter '" + t.parameter_name + "' belongs to target " +
                       std::to_string(t.target) + ", the model has " +
                       std::to_string(model.targets.size()) + " targets");
    }
    if (t.isJointErrorTerm()) continue;  // a coefficient, not a frame of the chain
    if (t.target >= 0) {
      in_targets = true;
      if (t.joint >= 0) {
        throw InputError(where + ": target transform '" + t.parameter_name +
                         "' carries a joint; a target is fixed to the flange");
      }
    } else if (in_targets) {
      throw InputError(where + ": transform '" + t.parameter_name +
                       "' of the common chain comes after a target's transforms; the targets "
                       "must come last");
    }
  }
  std::set<std::string> target_names;
  for (const std::string& name : model.targets) {
    if (name.empty() || !target_names.insert(name).second) {
      throw InputError(where + ": target name '" + name + "' is empty or used twice");
    }
  }
  std::set<std::string> joint_names;
  for (size_t j = 0; j < model.joints.size(); ++j) {
    const Joint& joint = model.joints[j];
    if (!joint_names.insert(joint.name).second) {
      throw InputError(where + ": joint name '" + joint.name + "' is used twice");
    }
    if (uses[j] != 1) {
      throw InputError(where + ": joint '" + joint.name + "' drives " + std::to_string(uses[j]) +
                       " transforms; each joint must drive exactly one");
    }
    if (!(joint.lower < joint.upper)) {
      throw InputError(where + ": joint '" + joint.name +
                       "' has its lower limit not below its upper limit");
    }
  }
  validateJointErrors(model);
}

int findTarget(const KinematicModel& model, const std::string& name) {
  for (size_t k = 0; k < model.targets.size(); ++k) {
    if (model.targets[k] == name) return static_cast<int>(k);
  }
  return -1;
}

KinematicModel withTarget(const KinematicModel& model, const std::string& name,
                          const Eigen::Vector3d& offset_tcp_mm) {
  if (findTarget(model, name) >= 0) {
    throw InputError("model '" + model.name + "': target '" + name + "' exists already");
  }
  KinematicModel out = model;
  const int index = static_cast<int>(out.targets.size());
  out.targets.push_back(name);
  ChainRow row{"target." + name, RowConvention::kElementary, parameterCount(out), 3};
  const char* axes[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    ElementaryTransform t;
    t.motion = Motion::kTranslation;
    t.axis = static_cast<Axis>(a);
    t.nominal = offset_tcp_mm[a];
    t.parameter_name = row.name + "." + axes[a];
    t.target = index;
    out.chain.push_back(t);
  }
  out.rows.push_back(row);
  validateModel(out);
  return out;
}

bool withinLimits(const KinematicModel& model, const Eigen::VectorXd& q) {
  if (q.size() != jointCount(model)) return false;
  for (int j = 0; j < q.size(); ++j) {
    const Joint& joint = model.joints[static_cast<size_t>(j)];
    if (q[j] < joint.lower || q[j] > joint.upper) return false;
  }
  return true;
}

nlohmann::json parametersToJson(const KinematicModel& model) {
  nlohmann::json out = nlohmann::json::array();
  for (size_t k = 0; k < model.chain.size(); ++k) {
    const ElementaryTransform& t = model.chain[k];
    out.push_back({{"index", k},
                   {"name", t.parameter_name},
                   {"transform", transformSymbol(t.motion, t.axis)},
                   {"unit", parameterUnit(t.motion)},
                   {"nominal", t.nominal},
                   {"joint", t.joint >= 0 ? nlohmann::json(model.joints[static_cast<size_t>(
                                                               t.joint)].name)
                                          : nlohmann::json(nullptr)},
                   {"free_by_default", t.identify}});
  }
  return out;
}

std::vector<int> candidateParameters(const KinematicModel& model,
                                     const std::vector<std::string>& free,
                                     const std::vector<std::string>& fixed,
                                     const std::string& free_option,
                                     const std::string& fix_option) {
  std::vector<bool> chosen(model.chain.size(), false);
  for (int k : defaultFreeParameters(model)) chosen[static_cast<size_t>(k)] = true;
  const auto lookup = [&](const std::string& name, const std::string& option) {
    const int k = findParameter(model, name);
    if (k < 0) {
      std::string known;
      for (const std::string& n : parameterNames(model)) known += (known.empty() ? "" : ", ") + n;
      throw InputError(option + ": model '" + model.name + "' has no parameter '" + name +
                       "'; its parameters are: " + known);
    }
    return static_cast<size_t>(k);
  };
  for (const std::string& name : free) chosen[lookup(name, free_option)] = true;
  for (const std::string& name : fixed) chosen[lookup(name, fix_option)] = false;
  std::vector<int> candidates;
  for (size_t k = 0; k < chosen.size(); ++k) {
    if (chosen[k]) candidates.push_back(static_cast<int>(k));
  }
  return candidates;
}

}  // namespace kincal
