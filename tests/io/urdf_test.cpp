// URDF import and export: the chain and its parameters, the UR10e against its DH kinematics,
// round trips model -> URDF -> model for every built-in model and random robots, and an error
// with the file name (and line) for every kind of bad file.
#include "kincal/io/urdf.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "kincal/io/builtin_models.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/atomic_file.hpp"
#include "kincal/io/model_yaml.hpp"
#include "kincal/campaign/simulation.hpp"
#include "kincal/model/units.hpp"
#include "test_support.hpp"

namespace kincal {
namespace {

std::string urdfPath(const std::string& name) {
  return testing::sourcePath("tests/data/urdf/" + name);
}

Eigen::Isometry3d rotZ(double angle_rad) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitZ()));
}
Eigen::Isometry3d rotX(double angle_rad) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitX()));
}
Eigen::Isometry3d trans(double x_mm, double y_mm, double z_mm) {
  return Eigen::Isometry3d(Eigen::Translation3d(x_mm, y_mm, z_mm));
}

/// Angle (rad) of the rotation between two poses.
double angleBetween(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

/// Largest differences of position (mm) and orientation (rad) between two poses.
struct PoseDifference {
  double position_mm = 0.0;
  double angle_rad = 0.0;

  void add(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
    position_mm = std::max(position_mm, (a.translation() - b.translation()).norm());
    angle_rad = std::max(angle_rad, angleBetween(a, b));
  }
};

/// `q` of `from` rearranged for the joints of `to`, matched by name.
Eigen::VectorXd jointsByName(const KinematicModel& from, const Eigen::VectorXd& q,
                             const KinematicModel& to) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(jointCount(to));
  for (int j = 0; j < jointCount(to); ++j) {
    bool found = false;
    for (int i = 0; i < jointCount(from); ++i) {
      if (from.joints[static_cast<size_t>(i)].name == to.joints[static_cast<size_t>(j)].name) {
        out[j] = q[i];
        found = true;
      }
    }
    EXPECT_TRUE(found) << to.joints[static_cast<size_t>(j)].name;
  }
  return out;
}

/// FK differences of two models of the same robot over `count` random configurations.
PoseDifference compareKinematics(const KinematicModel& a, const KinematicModel& b, int count,
                                 Random& rng) {
  EXPECT_EQ(jointCount(a), jointCount(b));
  PoseDifference difference;
  for (const Eigen::VectorXd& q : randomConfigurations(a, count, rng)) {
    difference.add(forwardKinematics(a, q), forwardKinematics(b, jointsByName(a, q, b)));
  }
  return difference;
}

/// The message of the InputError that `parse` throws; fails the test when it throws none.
template <typename Function>
InputError expectInputError(Function parse) {
  try {
    parse();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("none");
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// --- The UR10e of the FIGAROH toolbox ---

UrdfImportOptions ur10eArm(const std::string& tip = "tool0") {
  UrdfImportOptions options;
  options.base_link = "base_link";
  options.tip_link = tip;
  return options;
}

TEST(UrdfImport, Ur10eChainRowsAndJoints) {
  const KinematicModel model = readUrdf(urdfPath("ur10e.urdf"), ur10eArm());
  EXPECT_EQ(model.name, "ur10e");
  const std::vector<std::string> joints = {"shoulder_pan_joint", "shoulder_lift_joint",
                                           "elbow_joint",        "wrist_1_joint",
                                           "wrist_2_joint",      "wrist_3_joint"};
  ASSERT_EQ(jointCount(model), 6);
  for (size_t j = 0; j < joints.size(); ++j) {
    EXPECT_EQ(model.joints[j].name, joints[j]);
    EXPECT_EQ(model.joints[j].type, JointType::kRevolute);
  }
  EXPECT_DOUBLE_EQ(model.joints[0].lower, -6.283185307179586);
  EXPECT_DOUBLE_EQ(model.joints[2].upper, 3.141592653589793);

  const std::vector<std::string> rows = {"base",
                                         "base_link-base_link_inertia",
                                         "shoulder_pan_joint",
                                         "shoulder_lift_joint",
                                         "elbow_joint",
                                         "wrist_1_joint",
                                         "wrist_2_joint",
                                         "wrist_3_joint",
                                         "wrist_3-flange",
                                         "flange-tool0",
                                         "tool"};
  ASSERT_EQ(model.rows.size(), rows.size());
  for (size_t r = 0; r < rows.size(); ++r) EXPECT_EQ(model.rows[r].name, rows[r]);
  EXPECT_EQ(model.rows.front().count, 6);
  EXPECT_EQ(model.rows[1].count, 6);  // a fixed joint: its origin only
  EXPECT_EQ(model.rows[2].count, 7);  // origin and joint rotation
  EXPECT_EQ(model.rows.back().count, 3);
  EXPECT_EQ(parameterCount(model), 6 + 6 + 6 * 7 + 6 + 6 + 3);

  // Parameter names and values: metres to millimetres, the rpy as written.
  const int z1 = findParameter(model, "shoulder_pan_joint.z");
  ASSERT_GE(z1, 0);
  EXPECT_DOUBLE_EQ(model.chain[static_cast<size_t>(z1)].nominal, 180.7);
  const int rx2 = findParameter(model, "shoulder_lift_joint.rx");
  ASSERT_GE(rx2, 0);
  EXPECT_EQ(model.chain[static_cast<size_t>(rx2)].nominal, 1.570796327);
  const int theta1 = findParameter(model, "shoulder_pan_joint.theta");
  ASSERT_GE(theta1, 0);
  EXPECT_EQ(model.chain[static_cast<size_t>(theta1)].joint, 0);
  EXPECT_EQ(model.chain[static_cast<size_t>(theta1)].axis, Axis::kZ);
  EXPECT_EQ(model.chain[static_cast<size_t>(theta1)].joint_sign, 1.0);
  for (const std::string name : {"base.x", "base.rz", "tool.x", "tool.z", "wrist_3-flange.ry"}) {
    EXPECT_GE(findParameter(model, name), 0) << name;
  }
  // The origin's transforms come in the order Tx Ty Tz Rz Ry Rx.
  const ChainRow& pan = model.rows[2];
  const std::vector<std::string> symbols = {"tx", "ty", "tz", "rz", "ry", "rx", "rz"};
  for (int k = 0; k < pan.count; ++k) {
    const ElementaryTransform& t = model.chain[static_cast<size_t>(pan.first + k)];
    EXPECT_EQ(transformSymbol(t.motion, t.axis), symbols[static_cast<size_t>(k)]);
  }
}

/// UR10e forward kinematics from its DH parameters, written independently of kincal: frame 0 is
/// the robot's base frame as the controller reports it, frame 6 the tool flange. mm, rad.
Eigen::Isometry3d ur10eDh(const Eigen::VectorXd& q) {
  const double d[6] = {180.7, 0.0, 0.0, 174.15, 119.85, 116.55};
  const double a[6] = {0.0, -612.7, -571.55, 0.0, 0.0, 0.0};
  const double alpha[6] = {kPi / 2, 0.0, 0.0, kPi / 2, -kPi / 2, 0.0};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i)
    T = T * rotZ(q[i]) * trans(0, 0, d[i]) * trans(a[i], 0, 0) * rotX(alpha[i]);
  return T;
}

TEST(UrdfImport, Ur10eMatchesItsDhKinematics) {
  // The file's base_link is not the DH base frame: the DH base is the file's link 'base', which
  // the fixed joint base_link-base_fixed_joint turns by 180 deg about z. Read that frame from
  // the file, check that it is the 180 deg turn, and compare base_link -> tool0 with
  // (base_link -> base) * DH.
  const KinematicModel to_base = readUrdf(urdfPath("ur10e.urdf"), ur10eArm("base"));
  EXPECT_EQ(jointCount(to_base), 0);
  const Eigen::Isometry3d T_base_link_base = forwardKinematics(to_base, Eigen::VectorXd());
  EXPECT_LT(angleBetween(T_base_link_base, rotZ(kPi)), 1e-15);
  EXPECT_LT(T_base_link_base.translation().norm(), 1e-15);

  Random rng(2024);
  for (const std::string tip : {"tool0", "wrist_3_link"}) {
    const KinematicModel arm = readUrdf(urdfPath("ur10e.urdf"), ur10eArm(tip));
    PoseDifference difference;
    PoseDifference without_turn;
    for (const Eigen::VectorXd& q : randomConfigurations(arm, 500, rng)) {
      const Eigen::Isometry3d urdf = forwardKinematics(arm, q);
      difference.add(urdf, T_base_link_base * ur10eDh(q));
      without_turn.add(urdf, ur10eDh(q));
    }
    std::printf("[ measured ] UR10e base_link->%s vs Rz(pi)*DH: %.3g mm, %.3g rad (500 poses)\n",
                tip.c_str(), difference.position_mm, difference.angle_rad);
    // The file rounds pi/2 in three joint origins (1.570796327 and 1.570796326589793, 2e-10 rad
    // off each) where the DH model has pi/2 exactly: measured 6e-10 rad, and over the arm's
    // 1.3 m about 3e-7 mm.
    EXPECT_LT(difference.position_mm, 1e-6) << tip;
    EXPECT_LT(difference.angle_rad, 1e-9) << tip;
    // Without the base turn the poses differ grossly: the turn is real, not a convention.
    EXPECT_GT(without_turn.position_mm, 100.0) << tip;
  }
}

TEST(UrdfImport, Ur10eTreeBranchesSoTheTipMustBeChosen) {
  const InputError e = expectInputError([] { readUrdf(urdfPath("ur10e.urdf")); });
  EXPECT_EQ(e.file(), urdfPath("ur10e.urdf"));
  EXPECT_TRUE(contains(e.message(), "branches below the base link 'world'")) << e.what();
  for (const std::string leaf :
       {"'tool0'", "'ee_link'", "'wall_link'", "'camera_color_optical_frame'"}) {
    EXPECT_TRUE(contains(e.message(), leaf)) << leaf << " in " << e.what();
  }
}

// --- Small files ---

TEST(UrdfImport, DefaultBaseAndTip) {
  // One leaf: the whole tree, root to leaf.
  const KinematicModel mixed = readUrdf(urdfPath("mixed.urdf"));
  EXPECT_EQ(jointCount(mixed), 5);
  EXPECT_TRUE(contains(mixed.description, "'base_link' to 'flange'")) << mixed.description;

  // Two leaves: an error naming both, unless the tip is given.
  const InputError e = expectInputError([] { readUrdf(urdfPath("branched.urdf")); });
  EXPECT_TRUE(contains(e.message(), "'hand'") && contains(e.message(), "'camera'")) << e.what();
  UrdfImportOptions options;
  options.tip_link = "camera";
  const KinematicModel camera = readUrdf(urdfPath("branched.urdf"), options);
  ASSERT_EQ(jointCount(camera), 1);
  EXPECT_EQ(camera.joints[0].name, "shoulder");
  options.tip_link = "hand";
  EXPECT_EQ(jointCount(readUrdf(urdfPath("branched.urdf"), options)), 2);
  // A chain from a link in the middle.
  options.base_link = "arm";
  const KinematicModel wrist = readUrdf(urdfPath("branched.urdf"), options);
  ASSERT_EQ(jointCount(wrist), 1);
  EXPECT_EQ(wrist.joints[0].name, "wrist");
}

/// The URDF semantics of one joint, written with Eigen: Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll),
/// then the motion along the normalised axis. m and rad in, mm out.
Eigen::Isometry3d urdfJoint(const Eigen::Vector3d& xyz_m, const Eigen::Vector3d& rpy,
                            const Eigen::Vector3d& axis, bool prismatic, double q) {
  Eigen::Isometry3d T(Eigen::Translation3d(1000.0 * xyz_m));
  T = T * Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX());
  if (prismatic) return T * Eigen::Translation3d(axis.normalized() * q);
  return T * Eigen::AngleAxisd(q, axis.normalized());
}

TEST(UrdfImport, JointTypesAxesAndLimits) {
  const KinematicModel model = readUrdf(urdfPath("mixed.urdf"));
  ASSERT_EQ(jointCount(model), 5);
  const std::vector<std::string> names = {"j1", "j2", "slide", "j4", "j5"};
  for (size_t j = 0; j < names.size(); ++j) EXPECT_EQ(model.joints[j].name, names[j]);

  // Limits: rad, m -> mm; continuous: none.
  EXPECT_EQ(model.joints[0].lower, -3.0);
  EXPECT_EQ(model.joints[0].upper, 3.0);
  EXPECT_EQ(model.joints[1].lower, -1e300);
  EXPECT_EQ(model.joints[1].upper, 1e300);
  EXPECT_EQ(model.joints[2].type, JointType::kPrismatic);
  EXPECT_DOUBLE_EQ(model.joints[2].lower, -100.0);
  EXPECT_DOUBLE_EQ(model.joints[2].upper, 250.0);

  // Axes: the coordinate axis and the sign.
  struct Expected {
    const char* parameter;
    Motion motion;
    Axis axis;
    double sign;
  };
  for (const Expected& x : {Expected{"j1.theta", Motion::kRotation, Axis::kZ, 1.0},
                            Expected{"j2.theta", Motion::kRotation, Axis::kY, -1.0},
                            Expected{"slide.d", Motion::kTranslation, Axis::kX, 1.0},
                            Expected{"j4.theta", Motion::kRotation, Axis::kX, -1.0},
                            Expected{"j5.theta", Motion::kRotation, Axis::kZ, -1.0}}) {
    const int k = findParameter(model, x.parameter);
    ASSERT_GE(k, 0) << x.parameter;
    const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
    EXPECT_EQ(t.motion, x.motion) << x.parameter;
    EXPECT_EQ(t.axis, x.axis) << x.parameter;
    EXPECT_EQ(t.joint_sign, x.sign) << x.parameter;
    EXPECT_EQ(t.nominal, 0.0) << x.parameter;
  }
  // The fixed joint: its origin, no joint.
  ASSERT_GE(findParameter(model, "bracket.rx"), 0);
  EXPECT_EQ(findParameter(model, "bracket.theta"), -1);

  // Forward kinematics against the URDF semantics written out.
  Random rng(7);
  PoseDifference difference;
  for (const Eigen::VectorXd& q : randomConfigurations(model, 200, rng)) {
    const Eigen::Isometry3d expected =
        urdfJoint({0.01, -0.02, 0.3}, {0.1, -0.2, 0.3}, {0, 0, 1}, false, q[0]) *
        urdfJoint({0.05, 0, 0}, {kPi / 2, 0, 0}, {0, -1, 0}, false, q[1]) *
        urdfJoint({0.4, 0.001, -0.002}, {0, 0, -0.5}, {1, 0, 0}, true, q[2]) *
        urdfJoint({0, 0, 0.07}, {kPi, 0.4, 2.5}, {1, 0, 0}, false, 0.0) *
        urdfJoint({0, 0.1, 0}, {0, 0, 0}, {-1, 0, 0}, false, q[3]) *
        urdfJoint({0, 0, 0.08}, {0, kPi / 2, 0}, {0, 0, -2}, false, q[4]);
    difference.add(forwardKinematics(model, q), expected);
  }
  EXPECT_LT(difference.position_mm, 1e-9);
  EXPECT_LT(difference.angle_rad, 1e-12);
}

TEST(UrdfImport, TcpOffsetIsTheToolRow) {
  UrdfImportOptions options;
  options.tcp_offset_mm = Eigen::Vector3d(10, -20, 130);
  const KinematicModel with_tcp = readUrdf(urdfPath("mixed.urdf"), options);
  const KinematicModel flange = readUrdf(urdfPath("mixed.urdf"));
  EXPECT_EQ(with_tcp.chain[static_cast<size_t>(findParameter(with_tcp, "tool.z"))].nominal, 130.0);
  Random rng(3);
  for (const Eigen::VectorXd& q : randomConfigurations(flange, 20, rng)) {
    const Eigen::Isometry3d expected = forwardKinematics(flange, q) * trans(10, -20, 130);
    EXPECT_LT((forwardKinematics(with_tcp, q).translation() - expected.translation()).norm(), 1e-9);
  }
}

TEST(UrdfImport, RowNamesDoNotClashWithJointsNamedBaseOrTool) {
  const std::string text =
      "<robot name='r'><link name='a'/><link name='b'/><link name='c'/>"
      "<joint name='base' type='revolute'><parent link='a'/><child link='b'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>"
      "<joint name='tool' type='fixed'><parent link='b'/><child link='c'/></joint></robot>";
  const KinematicModel model = parseUrdf(text, "clash.urdf");
  ASSERT_EQ(model.rows.size(), 4u);
  EXPECT_EQ(model.rows[0].name, "base_frame");
  EXPECT_EQ(model.rows[1].name, "base");
  EXPECT_EQ(model.rows[2].name, "tool");
  EXPECT_EQ(model.rows[3].name, "tool_frame");
  EXPECT_NO_THROW(validateModel(model));
}

// --- Round trips ---

TEST(UrdfRoundTrip, EveryBuiltinModelWithRandomErrors) {
  Random rng(11);
  PoseDifference worst;
  for (const std::string& name : builtinModelNames()) {
    const KinematicModel nominal = builtinModel(name);
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd error =
          trial == 0 ? Eigen::VectorXd::Zero(parameterCount(nominal))
                     : drawParameterErrors(nominal, ParameterErrorSpec{2.0, 0.02}, rng);
      const KinematicModel calibrated = withCorrections(nominal, error);
      const std::string urdf = modelToUrdf(calibrated);
      EXPECT_FALSE(contains(urdf, "<calibration")) << name;
      const KinematicModel imported = parseUrdf(urdf, name + ".urdf");
      ASSERT_EQ(jointCount(imported), jointCount(calibrated)) << name;
      for (int j = 0; j < jointCount(imported); ++j) {
        EXPECT_EQ(imported.joints[static_cast<size_t>(j)].name,
                  calibrated.joints[static_cast<size_t>(j)].name);
        EXPECT_EQ(imported.joints[static_cast<size_t>(j)].lower,
                  calibrated.joints[static_cast<size_t>(j)].lower);
        EXPECT_EQ(imported.joints[static_cast<size_t>(j)].upper,
                  calibrated.joints[static_cast<size_t>(j)].upper);
      }
      const PoseDifference difference = compareKinematics(calibrated, imported, 200, rng);
      EXPECT_LE(difference.position_mm, 1e-9) << name << " trial " << trial;
      EXPECT_LE(difference.angle_rad, 1e-12) << name << " trial " << trial;
      worst.position_mm = std::max(worst.position_mm, difference.position_mm);
      worst.angle_rad = std::max(worst.angle_rad, difference.angle_rad);
    }
  }
  std::printf(
      "[ measured ] built-in models -> URDF -> model: %.3g mm, %.3g rad (worst of %zu "
      "models x 5 error vectors x 200 poses)\n",
      worst.position_mm, worst.angle_rad, builtinModelNames().size());
}

TEST(UrdfRoundTrip, RandomRobotsWithPrismaticJointsAndNegativeAxes) {
  Random rng(12);
  PoseDifference worst;
  for (int trial = 0; trial < 40; ++trial) {
    const KinematicModel model = testing::randomModel(rng, 2 + trial % 6, /*allow_prismatic=*/true);
    const KinematicModel imported = parseUrdf(modelToUrdf(model), "random.urdf");
    for (int j = 0; j < jointCount(model); ++j) {
      EXPECT_EQ(imported.joints[static_cast<size_t>(j)].type,
                model.joints[static_cast<size_t>(j)].type);
      EXPECT_NEAR(imported.joints[static_cast<size_t>(j)].lower,
                  model.joints[static_cast<size_t>(j)].lower, 1e-12);
      EXPECT_NEAR(imported.joints[static_cast<size_t>(j)].upper,
                  model.joints[static_cast<size_t>(j)].upper, 1e-12);
    }
    const PoseDifference difference = compareKinematics(model, imported, 100, rng);
    EXPECT_LE(difference.position_mm, 1e-9) << "trial " << trial;
    EXPECT_LE(difference.angle_rad, 1e-12) << "trial " << trial;
    worst.position_mm = std::max(worst.position_mm, difference.position_mm);
    worst.angle_rad = std::max(worst.angle_rad, difference.angle_rad);
  }
  std::printf(
      "[ measured ] random robots -> URDF -> model: %.3g mm, %.3g rad (40 robots x 100 "
      "poses)\n",
      worst.position_mm, worst.angle_rad);
}

TEST(UrdfRoundTrip, PitchAtNinetyDegrees) {
  // Gimbal lock of roll-pitch-yaw: the origin must still be exact.
  KinematicModel model;
  model.name = "gimbal";
  model.joints.push_back({"j1", JointType::kRevolute, -1.0, 1.0});
  auto add = [&](Motion motion, Axis axis, double nominal, const std::string& name, int joint) {
    ElementaryTransform t;
    t.motion = motion;
    t.axis = axis;
    t.nominal = nominal;
    t.parameter_name = name;
    t.joint = joint;
    model.chain.push_back(t);
  };
  for (const double pitch : {kPi / 2, -kPi / 2, kPi / 2 - 1e-9, kPi / 2 + 1e-7}) {
    model.chain.clear();
    add(Motion::kRotation, Axis::kX, 0.3, "a.rx", -1);
    add(Motion::kRotation, Axis::kY, pitch, "a.ry", -1);
    add(Motion::kRotation, Axis::kZ, 0.7, "a.rz", -1);
    add(Motion::kTranslation, Axis::kX, 100.0, "a.x", -1);
    add(Motion::kRotation, Axis::kZ, 0.0, "a.theta", 0);
    add(Motion::kTranslation, Axis::kZ, 50.0, "b.z", -1);
    const KinematicModel imported = parseUrdf(modelToUrdf(model), "gimbal.urdf");
    Random rng(5);
    const PoseDifference difference = compareKinematics(model, imported, 50, rng);
    EXPECT_LE(difference.position_mm, 1e-9) << pitch;
    EXPECT_LE(difference.angle_rad, 1e-12) << pitch;
  }
}

TEST(UrdfRoundTrip, Ur10eImportExportImport) {
  const KinematicModel first = readUrdf(urdfPath("ur10e.urdf"), ur10eArm());
  Random rng(13);
  const Eigen::VectorXd error = drawParameterErrors(first, ParameterErrorSpec{1.0, 0.001}, rng);
  const KinematicModel calibrated = withCorrections(first, error);
  const KinematicModel second = parseUrdf(modelToUrdf(calibrated), "ur10e-calibrated.urdf");
  const PoseDifference difference = compareKinematics(calibrated, second, 300, rng);
  std::printf("[ measured ] UR10e URDF -> model (+ errors) -> URDF -> model: %.3g mm, %.3g rad\n",
              difference.position_mm, difference.angle_rad);
  EXPECT_LE(difference.position_mm, 1e-9);
  EXPECT_LE(difference.angle_rad, 1e-12);
}

TEST(UrdfRoundTrip, YamlOfAnImportedUrdf) {
  const KinematicModel imported = readUrdf(urdfPath("ur10e.urdf"), ur10eArm());
  const KinematicModel back = parseModelYaml(modelToYaml(imported), "ur10e.yaml");
  EXPECT_EQ(parameterNames(back), parameterNames(imported));
  ASSERT_EQ(back.rows.size(), imported.rows.size());
  for (size_t r = 0; r < back.rows.size(); ++r) EXPECT_EQ(back.rows[r].name, imported.rows[r].name);
  ASSERT_EQ(jointCount(back), jointCount(imported));
  for (int j = 0; j < jointCount(back); ++j) {
    EXPECT_EQ(back.joints[static_cast<size_t>(j)].name,
              imported.joints[static_cast<size_t>(j)].name);
    EXPECT_NEAR(back.joints[static_cast<size_t>(j)].upper,
                imported.joints[static_cast<size_t>(j)].upper, 1e-15);
  }
  for (size_t k = 0; k < back.chain.size(); ++k) {
    EXPECT_NEAR(back.chain[k].nominal, imported.chain[k].nominal, 1e-12)
        << back.chain[k].parameter_name;
    EXPECT_EQ(back.chain[k].joint, imported.chain[k].joint);
    EXPECT_EQ(back.chain[k].joint_sign, imported.chain[k].joint_sign);
  }
  Random rng(14);
  const PoseDifference difference = compareKinematics(imported, back, 200, rng);
  EXPECT_LE(difference.position_mm, 1e-9);
  EXPECT_LE(difference.angle_rad, 1e-12);
}

TEST(UrdfRoundTrip, WriteAndReadAFile) {
  const std::string folder = testing::makeTempDir("kincal-urdf");
  const std::string path = folder + "/irb140.urdf";
  const KinematicModel model = builtinModel("irb140");
  writeUrdf(model, path);
  const KinematicModel back = readUrdf(path);
  EXPECT_EQ(back.name, "irb140");
  Random rng(15);
  const PoseDifference difference = compareKinematics(model, back, 100, rng);
  EXPECT_LE(difference.position_mm, 1e-9);
  EXPECT_LE(difference.angle_rad, 1e-12);
  EXPECT_EQ(testing::slurp(path), modelToUrdf(model));
  // Written atomically: nothing but the file is left in the folder.
  int entries = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    EXPECT_EQ(entry.path().filename(), "irb140.urdf");
    ++entries;
  }
  EXPECT_EQ(entries, 1);
}

// --- Export ---

TEST(UrdfExport, CorrectionsAreInTheJointOrigins) {
  const KinematicModel nominal = builtinModel("irb140");
  Eigen::VectorXd error = Eigen::VectorXd::Zero(parameterCount(nominal));
  error[findParameter(nominal, "j1.d")] = 0.5;    // 352 -> 352.5 mm
  error[findParameter(nominal, "j1.a")] = -0.25;  // 70 -> 69.75 mm
  const std::string urdf = modelToUrdf(withCorrections(nominal, error));
  // j1's row Rz(q1) Tz(d) Tx(a) Rx(alpha), then Rz(theta2 + q2): all of it is j2's origin.
  EXPECT_TRUE(contains(urdf, "<origin xyz=\"0.06975 0 0.3525\"")) << urdf;
  EXPECT_FALSE(contains(urdf, "calibration"));
  EXPECT_TRUE(contains(urdf, "<joint name=\"j2\" type=\"revolute\">"));
  EXPECT_TRUE(contains(urdf, "<joint name=\"tcp_joint\" type=\"fixed\">"));
  EXPECT_TRUE(contains(urdf, "<child link=\"tcp\"/>"));
  EXPECT_TRUE(contains(urdf, "<axis xyz=\"0 0 1\"/>"));
}

TEST(UrdfExport, JointKindsAndLimits) {
  KinematicModel model;
  model.name = "kinds";
  model.joints = {{"spin", JointType::kRevolute, -1e300, 1e300},
                  {"half", JointType::kRevolute, -1.5, 1e300},
                  {"rail", JointType::kPrismatic, -1e300, 1e300},
                  {"lift", JointType::kPrismatic, 10.0, 350.0}};
  auto add = [&](Motion motion, Axis axis, double nominal, const std::string& name, int joint,
                 double sign) {
    ElementaryTransform t;
    t.motion = motion;
    t.axis = axis;
    t.nominal = nominal;
    t.parameter_name = name;
    t.joint = joint;
    t.joint_sign = sign;
    model.chain.push_back(t);
  };
  add(Motion::kRotation, Axis::kZ, 0.2, "spin.theta", 0, 1.0);
  add(Motion::kTranslation, Axis::kX, 300.0, "spin.a", -1, 1.0);
  add(Motion::kRotation, Axis::kY, -0.1, "half.theta", 1, -1.0);
  add(Motion::kTranslation, Axis::kY, 5.0, "rail.d", 2, -1.0);
  add(Motion::kTranslation, Axis::kZ, 0.0, "lift.d", 3, 1.0);
  add(Motion::kTranslation, Axis::kZ, 80.0, "flange.z", -1, 1.0);
  const std::string urdf = modelToUrdf(model);
  EXPECT_TRUE(contains(urdf, "<joint name=\"spin\" type=\"continuous\">")) << urdf;
  EXPECT_TRUE(contains(urdf, "<joint name=\"half\" type=\"revolute\">"));
  EXPECT_TRUE(contains(urdf, "<axis xyz=\"0 -1 0\"/>"));
  EXPECT_TRUE(contains(urdf, "<limit lower=\"-1.5\" upper=\"1e300\""));
  EXPECT_TRUE(contains(urdf, "<limit lower=\"-1e300\" upper=\"1e300\""));
  EXPECT_TRUE(contains(urdf, "<limit lower=\"0.01\" upper=\"0.35\""));

  const KinematicModel back = parseUrdf(urdf, "kinds.urdf");
  ASSERT_EQ(jointCount(back), 4);
  for (int j = 0; j < 4; ++j) {
    const Joint& a = model.joints[static_cast<size_t>(j)];
    const Joint& b = back.joints[static_cast<size_t>(j)];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.type, b.type);
    EXPECT_EQ(a.lower, b.lower) << a.name;
    EXPECT_EQ(a.upper, b.upper) << a.name;
  }
  Random rng(16);
  const PoseDifference difference = compareKinematics(model, back, 100, rng);
  EXPECT_LE(difference.position_mm, 1e-9);
  EXPECT_LE(difference.angle_rad, 1e-12);
}

TEST(UrdfExport, NamesAreEscapedAndLinksUnique) {
  KinematicModel model;
  model.name = "a&b <robot>";
  model.description = "two -- dashes";
  model.joints = {{"tcp", JointType::kRevolute, -1, 1}, {"tcp_link", JointType::kRevolute, -1, 1}};
  for (int j = 0; j < 2; ++j) {
    ElementaryTransform t;
    t.motion = Motion::kRotation;
    t.axis = Axis::kZ;
    t.joint = j;
    t.parameter_name = "p" + std::to_string(j);
    model.chain.push_back(t);
  }
  UrdfExportOptions options;
  options.root_link = "tcp_link";
  const std::string urdf = modelToUrdf(model, options);
  EXPECT_TRUE(contains(urdf, "<robot name=\"a&amp;b &lt;robot&gt;\">")) << urdf;
  EXPECT_FALSE(contains(urdf, "two -- dashes"));
  const KinematicModel back = parseUrdf(urdf, "escaped.urdf");
  EXPECT_EQ(back.name, "a&b <robot>");
  EXPECT_EQ(jointCount(back), 2);
}

TEST(UrdfExport, InvalidModelIsAnInputError) {
  KinematicModel model;
  model.name = "empty";
  EXPECT_THROW(modelToUrdf(model), InputError);
}

// --- Bad files ---

struct BadFile {
  const char* file;
  int line;
  std::vector<std::string> says;
};

TEST(UrdfErrors, BadFilesNameTheFileTheLineAndTheProblem) {
  const std::vector<BadFile> cases = {
      {"missing_link.urdf",
       13,
       {"joint 'elbow'", "child link 'forearm'", "not defined", "'base', 'arm'"}},
      {"cycle.urdf", 6, {"'ab', 'bc', 'ca'", "cycle", "a -> b -> c -> a"}},
      {"two_parents.urdf", 18, {"link 'hand' has two parents", "'wrist' (line 12)", "'shortcut'"}},
      {"bad_axis.urdf", 9, {"joint 'tilted'", "(0 0.6 0.8)", "+-x, +-y or +-z"}},
      {"floating.urdf", 5, {"joint 'free' is floating"}},
      {"no_robot.urdf", 2, {"no <robot> element", "<model>"}},
  };
  for (const BadFile& bad : cases) {
    const std::string path = urdfPath(bad.file);
    const InputError e = expectInputError([&] { readUrdf(path); });
    EXPECT_EQ(e.file(), path) << bad.file;
    EXPECT_EQ(e.line(), bad.line) << e.what();
    EXPECT_TRUE(contains(e.what(), path + ":" + std::to_string(bad.line) + ": ")) << e.what();
    for (const std::string& part : bad.says) {
      EXPECT_TRUE(contains(e.message(), part)) << "'" << part << "' in " << e.what();
    }
  }
}

TEST(UrdfErrors, MalformedXmlGivesTheParserPosition) {
  const std::string path = urdfPath("malformed.urdf");
  const InputError e = expectInputError([&] { readUrdf(path); });
  EXPECT_EQ(e.file(), path);
  EXPECT_GT(e.line(), 0) << e.what();
  EXPECT_TRUE(contains(e.message(), "malformed XML")) << e.what();

  const InputError empty = expectInputError([] { parseUrdf("", "empty.urdf"); });
  EXPECT_TRUE(contains(empty.what(), "empty.urdf")) << empty.what();
  const InputError truncated =
      expectInputError([] { parseUrdf("<robot name='r'>\n<link name='a'/>\n<joint", "cut.urdf"); });
  EXPECT_TRUE(contains(truncated.what(), "cut.urdf:")) << truncated.what();
  EXPECT_TRUE(contains(truncated.message(), "malformed XML")) << truncated.what();
}

TEST(UrdfErrors, MissingFile) {
  const InputError e = expectInputError([] { readUrdf("/nonexistent/robot.urdf"); });
  EXPECT_TRUE(contains(e.what(), "/nonexistent/robot.urdf")) << e.what();
}

/// A one-joint robot whose joint element is `joint` (on line 3).
std::string oneJoint(const std::string& joint) {
  return "<robot name='r'>\n<link name='a'/><link name='b'/><link name='c'/>\n" + joint +
         "\n<joint name='tip' type='fixed'><parent link='b'/><child link='c'/></joint>\n</robot>\n";
}

TEST(UrdfErrors, JointProblemsInline) {
  struct Case {
    std::string joint;
    int line;
    std::string says;
  };
  const std::vector<Case> cases = {
      {"<joint name='j' type='screw'><parent link='a'/><child link='b'/></joint>", 3,
       "unknown type 'screw'"},
      {"<joint name='j'><parent link='a'/><child link='b'/></joint>", 3, "has no type"},
      {"<joint name='j' type='planar'><parent link='a'/><child link='b'/></joint>", 3,
       "joint 'j' is planar"},
      {"<joint name='j' type='fixed'><child link='b'/></joint>", 3, "no <parent link="},
      {"<joint name='j' type='revolute'><parent link='a'/><child link='b'/>"
       "<limit lower='1' upper='-1' effort='1' velocity='1'/></joint>",
       3, "lower limit 1 is above the upper limit -1"},
      {"<joint name='j' type='revolute'><parent link='a'/><child link='b'/>"
       "<limit lower='0.5' upper='0.5' effort='1' velocity='1'/></joint>",
       3, "cannot move"},
      {"<joint name='j' type='prismatic'><parent link='a'/><child link='b'/><axis xyz='0 0 0'/>"
       "<limit lower='0' upper='1' effort='1' velocity='1'/></joint>",
       3, "no direction"},
      {"<joint name='j' type='revolute'><parent link='a'/><child link='b'/>"
       "<mimic joint='other'/><limit lower='0' upper='1' effort='1' velocity='1'/></joint>",
       3, "mimics joint 'other'"},
      // urdfdom's own complaint (a limit without effort), at the line of the joint it names.
      {"<joint name='j' type='revolute'><parent link='a'/><child link='b'/>"
       "<limit lower='0' upper='1'/></joint>",
       3, "urdfdom cannot read the robot"},
      {"<joint name='j' type='fixed'><parent link='a'/><child link='a'/></joint>", 3,
       "joins link 'a' to itself"},
  };
  for (const Case& c : cases) {
    const InputError e = expectInputError([&] { parseUrdf(oneJoint(c.joint), "inline.urdf"); });
    EXPECT_EQ(e.file(), "inline.urdf");
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_TRUE(contains(e.message(), c.says)) << "'" << c.says << "' in " << e.what();
  }
}

TEST(UrdfErrors, LinkAndTreeProblems) {
  const InputError twice = expectInputError([] {
    parseUrdf("<robot name='r'>\n<link name='a'/>\n<link name='a'/>\n</robot>", "twice.urdf");
  });
  EXPECT_EQ(twice.line(), 3);
  EXPECT_TRUE(contains(twice.message(), "link 'a' is defined twice (first at line 2)"))
      << twice.what();

  const InputError forest = expectInputError([] {
    parseUrdf("<robot name='r'>\n<link name='a'/>\n<link name='b'/>\n</robot>", "forest.urdf");
  });
  EXPECT_TRUE(contains(forest.message(), "2 separate trees")) << forest.what();

  const InputError no_links =
      expectInputError([] { parseUrdf("<robot name='r'>\n</robot>", "nolinks.urdf"); });
  EXPECT_TRUE(contains(no_links.message(), "no <link>")) << no_links.what();
}

TEST(UrdfErrors, BaseAndTipLinks) {
  UrdfImportOptions options;
  options.base_link = "nowhere";
  InputError e = expectInputError([&] { readUrdf(urdfPath("branched.urdf"), options); });
  EXPECT_TRUE(contains(e.message(), "base link 'nowhere' is not in the file")) << e.what();
  EXPECT_TRUE(contains(e.message(), "'camera'")) << e.what();

  options.base_link = "hand";
  options.tip_link = "camera";
  e = expectInputError([&] { readUrdf(urdfPath("branched.urdf"), options); });
  EXPECT_TRUE(contains(e.message(),
                       "no chain from the base link 'hand' down to the tip link "
                       "'camera'"))
      << e.what();
  EXPECT_EQ(e.file(), urdfPath("branched.urdf"));

  options.base_link.clear();
  options.tip_link = "elsewhere";
  e = expectInputError([&] { readUrdf(urdfPath("branched.urdf"), options); });
  EXPECT_TRUE(contains(e.message(), "tip link 'elsewhere' is not in the file")) << e.what();
}

TEST(UrdfErrors, UrdfdomPrintsNothing) {
  // urdfdom reports through console_bridge; the reader turns that into the exception and keeps
  // the console quiet.
  ::testing::internal::CaptureStderr();
  ::testing::internal::CaptureStdout();
  EXPECT_THROW(parseUrdf(oneJoint("<joint name='j' type='revolute'><parent link='a'/>"
                                  "<child link='b'/><limit lower='0' upper='1'/></joint>"),
                         "quiet.urdf"),
               InputError);
  EXPECT_NO_THROW(readUrdf(urdfPath("mixed.urdf")));
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

TEST(UrdfExport, TargetsOnTheFlangeBecomeFixedLinksOffTheTcp) {
  // A calibrated model with a nest of SMRs: each target is a branch of the tree, and reading the
  // file back with that target as the tip gives its forward kinematics.
  KinematicModel model = withTarget(builtinModel("irb140"), "smr1", {60.0, 0.0, 20.0});
  model = withTarget(model, "smr2", {-30.0, 52.0, 20.0});
  Random rng(4);
  const KinematicModel calibrated = withCorrections(model, drawParameterErrors(model, {}, rng));
  const std::string text = modelToUrdf(calibrated);
  for (int k = 0; k < 2; ++k) {
    UrdfImportOptions in;
    in.tip_link = calibrated.targets[static_cast<size_t>(k)];
    const KinematicModel back = parseUrdf(text, "nest.urdf", in);
    for (const Eigen::VectorXd& q : randomConfigurations(calibrated, 20, rng)) {
      const Eigen::Vector3d a =
          forwardKinematics(calibrated, q, Eigen::VectorXd(), k).translation();
      const Eigen::Vector3d b = forwardKinematics(back, q).translation();
      EXPECT_LT((a - b).norm(), 1e-9) << in.tip_link;
    }
  }
}

}  // namespace
}  // namespace kincal
