// Fuzzes the URDF reader: any input either throws InputError or gives a valid model, which the
// URDF export writes and the reader reads back with the same joints and, where the numbers are
// of a robot's size, the same forward kinematics.
#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "kincal/model/forward_kinematics.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/urdf.hpp"
#include "kincal/model/model_lint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  kincal::KinematicModel model;
  try {
    model = kincal::parseUrdf(text, "fuzz.urdf", {});
  } catch (const kincal::InputError&) {
    return 0;
  }
  kincal::lintModel(model);
  kincal::KinematicModel back;
  try {
    back = kincal::parseUrdf(kincal::modelToUrdf(model), "round-trip.urdf", {});
  } catch (const kincal::InputError&) {
    __builtin_trap();  // kincal wrote a URDF it cannot read
  }
  if (back.joints.size() != model.joints.size()) __builtin_trap();
  for (size_t j = 0; j < model.joints.size(); ++j) {
    if (back.joints[j].name != model.joints[j].name || back.joints[j].type != model.joints[j].type) {
      __builtin_trap();
    }
  }
  // Forward kinematics at zero: compared only for a robot of ordinary size, where rounding is
  // far below the tolerance (with lengths of 1e300 m the comparison would say nothing).
  for (const kincal::ElementaryTransform& t : model.chain) {
    if (std::abs(t.nominal) > (t.isRotation() ? 1e3 : 1e7)) return 0;
  }
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(kincal::jointCount(model));
  const Eigen::Vector3d p = kincal::forwardKinematics(model, q).translation();
  const Eigen::Vector3d p_back = kincal::forwardKinematics(back, q).translation();
  if ((p - p_back).norm() > 1e-6 * (1.0 + p.norm())) __builtin_trap();
  return 0;
}
