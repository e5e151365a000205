// The robots built from the makers' data: UR5, UR10e, KUKA KR 6 R900 sixx and Franka Emika Panda.
// Each model is checked against the maker's kinematics written out here on its own (UR's and
// Franka's DH tables as plain products of 4x4 matrices; for KUKA, which publishes no DH table,
// the axis positions and senses of its dimension drawing), at poses worked out by hand, for its
// joint limits and lint, and by a zero-noise simulated calibration.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "kincal/io/builtin_models.hpp"
#include "kincal/measure/error_statistics.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/identify/identifiability.hpp"
#include "kincal/io/model_yaml.hpp"
#include "kincal/model/jacobian.hpp"
#include "kincal/identify/levenberg_marquardt.hpp"
#include "kincal/model/model_lint.hpp"
#include "kincal/campaign/simulation.hpp"

namespace kincal {
namespace {

using Matrix4 = Eigen::Matrix4d;

const double kPiRef = std::acos(-1.0);
const double kRad = kPiRef / 180.0;  // one degree in radians

// ---------------------------------------------------------------------------------------------
// The makers' kinematics, written out independently of kincal's chain machinery.

/// Standard DH, Rz(theta) Tz(d) Tx(a) Rx(alpha), as printed in the textbooks (UR's convention).
Matrix4 dhMatrix(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  Matrix4 T;
  T << ct, -st * ca, st * sa, a * ct,  //
      st, ct * ca, -ct * sa, a * st,   //
      0, sa, ca, d,                    //
      0, 0, 0, 1;
  return T;
}

/// Craig's modified DH, Rx(alpha) Tx(a) Rz(theta) Tz(d) (Franka's convention).
Matrix4 mdhMatrix(double alpha, double a, double theta, double d) {
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  Matrix4 T;
  T << ct, -st, 0, a,                  //
      st * ca, ct * ca, -sa, -d * sa,  //
      st * sa, ct * sa, ca, d * ca,    //
      0, 0, 0, 1;
  return T;
}

Matrix4 translation(double x, double y, double z) {
  Matrix4 T = Matrix4::Identity();
  T(0, 3) = x;
  T(1, 3) = y;
  T(2, 3) = z;
  return T;
}

Matrix4 rotationX(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Matrix4 T = Matrix4::Identity();
  T(1, 1) = c;
  T(1, 2) = -s;
  T(2, 1) = s;
  T(2, 2) = c;
  return T;
}

Matrix4 rotationY(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Matrix4 T = Matrix4::Identity();
  T(0, 0) = c;
  T(0, 2) = s;
  T(2, 0) = -s;
  T(2, 2) = c;
  return T;
}

Matrix4 rotationZ(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Matrix4 T = Matrix4::Identity();
  T(0, 0) = c;
  T(0, 1) = -s;
  T(1, 0) = s;
  T(1, 1) = c;
  return T;
}

/// One row of Universal Robots' DH table: theta is the joint angle, no offsets.
struct UrRow {
  double d_mm, a_mm, alpha_deg;
};

// Universal Robots, "DH parameters for calculations of kinematics and dynamics".
const std::vector<UrRow> kUr10eTable = {{180.7, 0, 90},  {0, -612.7, 0},   {0, -571.55, 0},
                                        {174.15, 0, 90}, {119.85, 0, -90}, {116.55, 0, 0}};
const std::vector<UrRow> kUr5Table = {{89.159, 0, 90}, {0, -425, 0},    {0, -392.25, 0},
                                      {109.15, 0, 90}, {94.65, 0, -90}, {82.3, 0, 0}};

/// Base to flange of a UR: the product of UR's six DH matrices.
Matrix4 urFk(const std::vector<UrRow>& table, const Eigen::VectorXd& q) {
  Matrix4 T = Matrix4::Identity();
  for (size_t i = 0; i < table.size(); ++i) {
    T = T * dhMatrix(q[static_cast<Eigen::Index>(i)], table[i].d_mm, table[i].a_mm,
                     table[i].alpha_deg * kRad);
  }
  return T;
}

/// Base to flange of the Panda: Franka's seven MDH rows and the flange row, a 0, d 107, alpha 0.
Matrix4 pandaFk(const Eigen::VectorXd& q) {
  struct Row {
    double a_mm, d_mm, alpha_deg;
  };
  const Row table[7] = {{0, 333, 0},       {0, 0, -90}, {0, 316, 90}, {82.5, 0, 90},
                        {-82.5, 384, -90}, {0, 0, 90},  {88, 0, 90}};
  Matrix4 T = Matrix4::Identity();
  for (int i = 0; i < 7; ++i) {
    T = T * mdhMatrix(table[i].alpha_deg * kRad, table[i].a_mm, q[i], table[i].d_mm);
  }
  return T * mdhMatrix(0, 0, 0, 107);
}

/// Base to flange of the KR 6 R900 sixx from KUKA's dimension drawing: at A1..A6 = 0 the arm is
/// stretched out along +x; A1 turns about -z, A2, A3, A5 about +y, A4, A6 about -x. Each joint
/// sits where the drawing puts it relative to the previous one. The result is the flange centre
/// with KUKA's zero-position orientation (x out of the flange), not kincal's frame 6.
Matrix4 kukaFk(const Eigen::VectorXd& q) {
  return translation(0, 0, 400) * rotationZ(-q[0]) *  // A1, axis 2 is 400 mm up
         translation(25, 0, 0) * rotationY(q[1]) *    // A2, 25 mm in front of axis 1
         translation(455, 0, 0) * rotationY(q[2]) *   // A3, the 455 mm upper arm
         translation(0, 0, 35) * rotationX(-q[3]) *   // A4, 35 mm above axis 3
         translation(420, 0, 0) * rotationY(q[4]) *   // A5, the wrist centre
         translation(80, 0, 0) * rotationX(-q[5]);    // A6 and the flange, 80 mm out
}

// ---------------------------------------------------------------------------------------------

Eigen::VectorXd degrees(std::initializer_list<double> values_deg) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(values_deg.size()));
  Eigen::Index i = 0;
  for (const double v : values_deg) q[i++] = v * kRad;
  return q;
}

Eigen::Vector3d tcp(const KinematicModel& model, const Eigen::VectorXd& q) {
  return forwardKinematics(model, q).translation();
}

/// Zero, each joint alone at +0.7 and -2.3 rad, and 100 random configurations in
/// [-2 pi, 2 pi], well beyond the joint limits (the kinematics do not care).
std::vector<Eigen::VectorXd> testConfigurations(int joints, std::uint64_t seed) {
  std::vector<Eigen::VectorXd> qs;
  qs.push_back(Eigen::VectorXd::Zero(joints));
  for (int j = 0; j < joints; ++j) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(joints);
    q[j] = 0.7;
    qs.push_back(q);
    q[j] = -2.3;
    qs.push_back(q);
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-2 * kPiRef, 2 * kPiRef);
  for (int i = 0; i < 100; ++i) {
    Eigen::VectorXd q(joints);
    for (int j = 0; j < joints; ++j) q[j] = angle(rng);
    qs.push_back(q);
  }
  return qs;
}

struct Agreement {
  double position_mm = 0.0;
  double rotation = 0.0;  ///< Frobenius norm of the rotation difference
};

/// Worst difference between the model's TCP pose and `reference` over `qs`. The reference
/// orientation is compared after `frame` (the constant rotation from the reference's last frame
/// to the model's).
template <typename Reference>
Agreement compare(const KinematicModel& model, const std::vector<Eigen::VectorXd>& qs,
                  Reference reference, const Eigen::Matrix3d& frame) {
  Agreement worst;
  for (const Eigen::VectorXd& q : qs) {
    const Eigen::Isometry3d T = forwardKinematics(model, q);
    const Matrix4 R = reference(q);
    worst.position_mm = std::max(worst.position_mm, (T.translation() - R.block<3, 1>(0, 3)).norm());
    worst.rotation = std::max(worst.rotation, (T.linear() - R.block<3, 3>(0, 0) * frame).norm());
  }
  return worst;
}

TEST(MoreBuiltinModels, AreListedParseAndCiteTheirSources) {
  const std::vector<std::string> names = builtinModelNames();
  for (const char* name : {"ur5", "ur10e", "kr6-r900", "panda"}) {
    SCOPED_TRACE(name);
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end());
    const KinematicModel model = builtinModel(name);
    EXPECT_EQ(model.name, name);
    EXPECT_FALSE(model.description.empty());
    EXPECT_NO_THROW(validateModel(model));
    EXPECT_EQ(builtinModelYaml(name).rfind("# ", 0), 0u) << "starts with a comment citing sources";
  }
  EXPECT_EQ(parameterCount(builtinModel("ur5")), 6 + 6 * 4 + 3);
  EXPECT_EQ(parameterCount(builtinModel("ur10e")), 6 + 6 * 4 + 3);
  EXPECT_EQ(parameterCount(builtinModel("kr6-r900")), 6 + 6 * 4 + 3);
  EXPECT_EQ(parameterCount(builtinModel("panda")), 6 + 7 * 4 + 3);
  EXPECT_EQ(jointCount(builtinModel("panda")), 7);
}

TEST(MoreBuiltinModels, UrModelsAreUrsDhTable) {
  struct Case {
    const char* name;
    const std::vector<UrRow>* table;
  };
  for (const Case c : {Case{"ur5", &kUr5Table}, Case{"ur10e", &kUr10eTable}}) {
    const char* name = c.name;
    const std::vector<UrRow>& table = *c.table;
    const KinematicModel model = builtinModel(name);
    const Agreement a = compare(
        model, testConfigurations(6, 21), [&](const Eigen::VectorXd& q) { return urFk(table, q); },
        Eigen::Matrix3d::Identity());
    std::printf("[ measured ] %s vs UR's DH product: %.3g mm, rotation %.3g (%zu poses)\n", name,
                a.position_mm, a.rotation, testConfigurations(6, 21).size());
    EXPECT_LT(a.position_mm, 1e-9) << name;
    EXPECT_LT(a.rotation, 1e-12) << name;
  }
}

TEST(MoreBuiltinModels, PandaIsFrankasModifiedDhTableWithTheFlange) {
  const KinematicModel model = builtinModel("panda");
  const Agreement a =
      compare(model, testConfigurations(7, 22), pandaFk, Eigen::Matrix3d::Identity());
  std::printf("[ measured ] panda vs Franka's MDH product: %.3g mm, rotation %.3g\n", a.position_mm,
              a.rotation);
  EXPECT_LT(a.position_mm, 1e-9);
  EXPECT_LT(a.rotation, 1e-12);
}

TEST(MoreBuiltinModels, KukaIsTheDimensionDrawingWithKukasAxisSenses) {
  const KinematicModel model = builtinModel("kr6-r900");
  // kincal's frame 6 has z out of the flange (KUKA's flange x): a constant turn from KUKA's
  // zero-position orientation, the same in every configuration.
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
  const Eigen::Matrix3d frame =
      kukaFk(zero).block<3, 3>(0, 0).transpose() * forwardKinematics(model, zero).linear();
  EXPECT_LT((frame.col(2) - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  const Agreement a = compare(model, testConfigurations(6, 23), kukaFk, frame);
  std::printf("[ measured ] kr6-r900 vs KUKA's axis geometry: %.3g mm, rotation %.3g\n",
              a.position_mm, a.rotation);
  EXPECT_LT(a.position_mm, 1e-9);
  EXPECT_LT(a.rotation, 1e-12);
}

TEST(MoreBuiltinModels, KnownPoses) {
  // UR10e at q = 0: upper arm and forearm lie along -x (a2, a3 < 0); wrist 1's frame is d4
  // along -y (axis 2's direction), wrist 2 d5 down, the flange d6 further along -y.
  // x = a2 + a3 = -1184.25, y = -(d4 + d6) = -290.7, z = d1 - d5 = 60.85.
  const KinematicModel ur10e = builtinModel("ur10e");
  EXPECT_LT(
      (tcp(ur10e, Eigen::VectorXd::Zero(6)) - Eigen::Vector3d(-1184.25, -290.7, 60.85)).norm(),
      1e-9);
  // Upright, (0, -90, 0, -90, 0, 0): the arm points up, wrist 2 up on top of it.
  // z = d1 - a2 - a3 + d5 = 180.7 + 612.7 + 571.55 + 119.85.
  EXPECT_LT(
      (tcp(ur10e, degrees({0, -90, 0, -90, 0, 0})) - Eigen::Vector3d(0, -290.7, 1484.8)).norm(),
      1e-9);
  const KinematicModel ur5 = builtinModel("ur5");
  EXPECT_LT((tcp(ur5, Eigen::VectorXd::Zero(6)) - Eigen::Vector3d(-817.25, -191.45, -5.491)).norm(),
            1e-9);
  EXPECT_LT(
      (tcp(ur5, degrees({0, -90, 0, -90, 0, 0})) - Eigen::Vector3d(0, -191.45, 1001.059)).norm(),
      1e-9);
  // The base joint turns the UR about the vertical, counterclockwise seen from above.
  EXPECT_LT(
      (tcp(ur5, degrees({90, 0, 0, 0, 0, 0})) - Eigen::Vector3d(191.45, -817.25, -5.491)).norm(),
      1e-9);

  // KR 6 R900 sixx stretched out at zero: 25 + 455 + 420 + 80 forward, 400 + 35 up.
  const KinematicModel kuka = builtinModel("kr6-r900");
  EXPECT_LT((tcp(kuka, Eigen::VectorXd::Zero(6)) - Eigen::Vector3d(980, 0, 435)).norm(), 1e-9);
  // Home (0, -90, 90, 0, 0, 0): upper arm up to 400 + 455, forearm forward 35 mm above it.
  EXPECT_LT((tcp(kuka, degrees({0, -90, 90, 0, 0, 0})) - Eigen::Vector3d(525, 0, 890)).norm(),
            1e-9);
  // A1 positive turns clockwise seen from above: +x goes to -y.
  EXPECT_LT((tcp(kuka, degrees({90, -90, 90, 0, 0, 0})) - Eigen::Vector3d(0, -525, 890)).norm(),
            1e-9);
  // A5 positive tips the flange down about the wrist centre (445, 0, 890).
  EXPECT_LT((tcp(kuka, degrees({0, -90, 90, 0, 90, 0})) - Eigen::Vector3d(445, 0, 810)).norm(),
            1e-9);
  // A2 positive lowers the arm: at A2 = +90 (outside the limits) the upper arm points down.
  EXPECT_LT(
      (tcp(kuka, degrees({0, 90, 0, 0, 0, 0})) - Eigen::Vector3d(25 + 35, 0, 400 - 955)).norm(),
      1e-9);
  // A4 and A6 turn about the forearm axis: at zero they leave the flange centre in place.
  EXPECT_LT((tcp(kuka, degrees({0, 0, 0, 40, 0, -70})) - Eigen::Vector3d(980, 0, 435)).norm(),
            1e-9);

  // Panda at zero: 82.5 - 82.5 + 88 forward, 333 + 316 + 384 up, the flange 107 down.
  const KinematicModel panda = builtinModel("panda");
  EXPECT_LT((tcp(panda, Eigen::VectorXd::Zero(7)) - Eigen::Vector3d(88, 0, 926)).norm(), 1e-9);
  // The flange points straight down at zero.
  EXPECT_LT((forwardKinematics(panda, Eigen::VectorXd::Zero(7)).linear().col(2) +
             Eigen::Vector3d::UnitZ())
                .norm(),
            1e-12);
  EXPECT_LT((tcp(panda, degrees({90, 0, 0, 0, 0, 0, 0})) - Eigen::Vector3d(0, 88, 926)).norm(),
            1e-9);
  // Joint 7 turns about the flange axis.
  EXPECT_LT((tcp(panda, degrees({0, 0, 0, 0, 0, 0, 120})) - Eigen::Vector3d(88, 0, 926)).norm(),
            1e-9);
}

TEST(MoreBuiltinModels, JointLimitsAreTheDataSheets) {
  struct Case {
    const char* name;
    std::vector<std::pair<double, double>> limits_deg;
  };
  const std::vector<Case> cases = {
      {"ur5", {{-360, 360}, {-360, 360}, {-180, 180}, {-360, 360}, {-360, 360}, {-360, 360}}},
      {"ur10e", {{-360, 360}, {-360, 360}, {-180, 180}, {-360, 360}, {-360, 360}, {-360, 360}}},
      {"kr6-r900", {{-170, 170}, {-190, 45}, {-120, 156}, {-185, 185}, {-120, 120}, {-350, 350}}},
      {"panda",
       {{-166, 166}, {-101, 101}, {-166, 166}, {-176, -4}, {-166, 166}, {-1, 215}, {-166, 166}}},
  };
  for (const Case& c : cases) {
    const KinematicModel m = builtinModel(c.name);
    ASSERT_EQ(m.joints.size(), c.limits_deg.size()) << c.name;
    for (size_t j = 0; j < c.limits_deg.size(); ++j) {
      EXPECT_EQ(m.joints[j].type, JointType::kRevolute);
      EXPECT_NEAR(m.joints[j].lower, c.limits_deg[j].first * kRad, 1e-15)
          << c.name << " j" << j + 1;
      EXPECT_NEAR(m.joints[j].upper, c.limits_deg[j].second * kRad, 1e-15)
          << c.name << " j" << j + 1;
    }
  }
  // Franka's FCI gives the Panda's limits in rad; the data sheet's degrees agree within 0.004 deg.
  const std::vector<std::pair<double, double>> fci_rad = {
      {-2.8973, 2.8973}, {-1.7628, 1.7628}, {-2.8973, 2.8973}, {-3.0718, -0.0698},
      {-2.8973, 2.8973}, {-0.0175, 3.7525}, {-2.8973, 2.8973}};
  const KinematicModel panda = builtinModel("panda");
  for (size_t j = 0; j < fci_rad.size(); ++j) {
    EXPECT_NEAR(panda.joints[j].lower, fci_rad[j].first, 0.004 * kRad) << "j" << j + 1;
    EXPECT_NEAR(panda.joints[j].upper, fci_rad[j].second, 0.004 * kRad) << "j" << j + 1;
  }
}

/// The model with every Hayati row written back as the DH row it replaces (d = 0).
KinematicModel withDhInsteadOfHayati(const std::string& name) {
  static const std::regex hayati(
      R"(hayati: \{joint: (j\d), theta: ([-0-9.]+), a: ([-0-9.]+), alpha: 0, beta: 0\})");
  const std::string text = std::regex_replace(builtinModelYaml(name), hayati,
                                              "dh: {joint: $1, theta: $2, d: 0, a: $3, alpha: 0}");
  EXPECT_EQ(text.find("hayati"), std::string::npos);
  return parseModelYaml(text, name + "-dh.yaml");
}

std::vector<std::string> warnedRows(const KinematicModel& model) {
  std::vector<std::string> rows;
  for (const LintWarning& w : lintModel(model)) rows.push_back(w.row);
  return rows;
}

TEST(MoreBuiltinModels, HayatiRowsSitOnTheParallelAxesAndTheLintIsClean) {
  for (const char* name : {"ur5", "ur10e", "kr6-r900", "panda"}) {
    EXPECT_TRUE(lintModel(builtinModel(name)).empty()) << name;
  }
  for (const char* name : {"ur5", "ur10e"}) {
    const KinematicModel m = builtinModel(name);
    ASSERT_EQ(m.rows.size(), 8u);
    EXPECT_EQ(m.rows[2].convention, RowConvention::kHayati) << name;  // j2: axes 2 and 3
    EXPECT_EQ(m.rows[3].convention, RowConvention::kHayati) << name;  // j3: axes 3 and 4
    for (size_t r : {1u, 4u, 5u, 6u}) {
      EXPECT_EQ(m.rows[r].convention, RowConvention::kDenavitHartenberg) << name << " " << r;
    }
  }
  const KinematicModel kuka = builtinModel("kr6-r900");
  EXPECT_EQ(kuka.rows[2].convention, RowConvention::kHayati);  // j2: axes 2 and 3
  const KinematicModel panda = builtinModel("panda");
  for (size_t r = 1; r <= 7; ++r) {
    EXPECT_EQ(panda.rows[r].convention, RowConvention::kModifiedDenavitHartenberg);
  }
  // Written as plain DH, the same robots are flagged on exactly the rows that are Hayati here,
  // and have the same nominal geometry.
  EXPECT_EQ(warnedRows(withDhInsteadOfHayati("ur5")), (std::vector<std::string>{"j2", "j3"}));
  EXPECT_EQ(warnedRows(withDhInsteadOfHayati("ur10e")), (std::vector<std::string>{"j2", "j3"}));
  EXPECT_EQ(warnedRows(withDhInsteadOfHayati("kr6-r900")), (std::vector<std::string>{"j2"}));
  for (const char* name : {"ur5", "ur10e", "kr6-r900"}) {
    const KinematicModel hayati = builtinModel(name);
    const KinematicModel dh = withDhInsteadOfHayati(name);
    EXPECT_EQ(parameterCount(dh), parameterCount(hayati));
    double worst = 0.0;
    for (const Eigen::VectorXd& q : testConfigurations(6, 24)) {
      const Eigen::Isometry3d a = forwardKinematics(hayati, q);
      const Eigen::Isometry3d b = forwardKinematics(dh, q);
      worst = std::max(worst, (a.translation() - b.translation()).norm());
      EXPECT_LT((a.linear() - b.linear()).norm(), 1e-12) << name;
    }
    EXPECT_LT(worst, 1e-9) << name;
  }
}

// ---------------------------------------------------------------------------------------------
// Zero-noise simulated calibration, as in calibration_recovery_test.cpp.

struct Recovery {
  double worst_after_mm = 0.0;     ///< validation max error after calibration, worst seed
  double least_before_mm = 1e300;  ///< validation max error before calibration, least seed
  bool converged = true;
  bool reached_threshold = true;
  size_t identifiable = 0;  ///< of seed 1
  double condition = 0.0;   ///< of seed 1
  std::string report;       ///< of the worst seed
};

/// Seeds 1..3: true errors of the paper's size, 30 fitting poses, 200 fresh validation poses.
Recovery recover(const KinematicModel& model) {
  Recovery r;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Random rng(seed);
    const Eigen::VectorXd true_error = drawParameterErrors(model, {1.0, 0.0005}, rng);
    const MeasurementSet fit = simulateMeasurements(
        model, true_error, randomConfigurations(model, 30, rng), NoiseModel::none(), rng);
    const MeasurementSet validation = simulateMeasurements(
        model, true_error, randomConfigurations(model, 200, rng), NoiseModel::none(), rng);
    const Eigen::MatrixXd J = identificationJacobian(model, configurations(fit), Rows::kPosition);
    const IdentifiabilityResult analysis =
        analyzeIdentifiability(model, J, defaultFreeParameters(model), {});
    const CalibrationResult calibration = calibrate(model, fit, analysis.identifiable, {});
    r.converged = r.converged && calibration.status == SolverStatus::kConverged;
    r.reached_threshold = r.reached_threshold && analysis.reached_threshold;
    const ErrorStatistics before =
        positionErrors(model, Eigen::VectorXd::Zero(parameterCount(model)), validation);
    const ErrorStatistics after = positionErrors(model, calibration.error, validation);
    r.least_before_mm = std::min(r.least_before_mm, before.max_mm);
    if (after.max_mm >= r.worst_after_mm) {
      r.worst_after_mm = after.max_mm;
      r.report = "seed " + std::to_string(seed) + ": " + calibration.message + "\n" +
                 analysis.briefReport();
    }
    if (seed == 1) {
      r.identifiable = analysis.identifiable.size();
      r.condition = analysis.condition_final;
    }
  }
  return r;
}

/// The model measured at a target 50 mm off the flange axis and 120 mm out from the flange.
KinematicModel withOffsetTarget(KinematicModel model) {
  model.chain[static_cast<size_t>(findParameter(model, "tool.x"))].nominal = 50.0;
  model.chain[static_cast<size_t>(findParameter(model, "tool.z"))].nominal = 120.0;
  return model;
}

class MoreBuiltinRecovery : public ::testing::TestWithParam<std::string> {};

// With the TCP on the flange axis the nominal robot is a special point of the position-only
// error model: rotations about the last axis and a few wrist parameters leave an on-axis TCP
// where it is, so the analysis drops them, but the true robot's tool errors take its TCP off the
// axis, where they do act. A calibration target off the flange axis (as a tracker reflector on
// a bracket) avoids this, and the robot itself is then recovered exactly.
TEST_P(MoreBuiltinRecovery, ZeroNoiseRecoversTheTrueRobotMeasuredOffTheFlangeAxis) {
  const KinematicModel model = withOffsetTarget(builtinModel(GetParam()));
  const Recovery r = recover(model);
  std::printf(
      "[ measured ] %s, target off the flange axis: %zu of %d parameters identifiable, "
      "k = %.3g; validation max error %.3g mm before, %.3g mm after (worst of 3 seeds x "
      "200 poses)\n",
      GetParam().c_str(), r.identifiable, parameterCount(model), r.condition, r.least_before_mm,
      r.worst_after_mm);
  EXPECT_TRUE(r.converged) << r.report;
  EXPECT_TRUE(r.reached_threshold) << r.report;
  EXPECT_GT(r.least_before_mm, 0.5);
  EXPECT_LT(r.worst_after_mm, 1e-6) << r.report;
}

TEST_P(MoreBuiltinRecovery, ZeroNoiseCalibrationAtTheFlangeCentreStaysFarBelowMeasurementNoise) {
  const KinematicModel model = builtinModel(GetParam());
  const Recovery r = recover(model);
  std::printf(
      "[ measured ] %s, TCP at the flange centre: %zu of %d parameters identifiable, "
      "k = %.3g; validation max error %.3g mm before, %.3g mm after (worst of 3 seeds x "
      "200 poses)\n",
      GetParam().c_str(), r.identifiable, parameterCount(model), r.condition, r.least_before_mm,
      r.worst_after_mm);
  EXPECT_TRUE(r.converged) << r.report;
  EXPECT_TRUE(r.reached_threshold) << r.report;
  EXPECT_GT(r.least_before_mm, 0.5);
  EXPECT_LT(r.worst_after_mm, 0.1) << r.report;
}

INSTANTIATE_TEST_SUITE_P(Models, MoreBuiltinRecovery,
                         ::testing::Values("ur5", "ur10e", "kr6-r900", "panda"),
                         [](const auto& test_info) {
                           std::string name = test_info.param;
                           for (char& c : name) {
                             if (c == '-') c = '_';
                           }
                           return name;
                         });

}  // namespace
}  // namespace kincal
