// Robot program files: joint and Cartesian targets, units from the header or the options, an
// error with file and line for every kind of bad input, and the commanded program written back.
#include "kincal/io/program_csv.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "kincal/io/builtin_models.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/input_error.hpp"
#include "kincal/deploy/inverse_kinematics.hpp"
#include "kincal/campaign/simulation.hpp"
#include "kincal/model/units.hpp"
#include "test_support.hpp"

namespace kincal {
namespace {

constexpr double kDeg = kPi / 180.0;

const KinematicModel& irb140() {
  static const KinematicModel model = builtinModel("irb140");
  return model;
}

RobotProgram parse(const std::string& text, const CsvUnits& units = {},
                   std::vector<InputWarning>* warnings = nullptr) {
  return parseProgramCsv(text, "weld.csv", irb140(), units, warnings);
}

void expectProgramError(const std::string& text, int line, const std::string& fragment,
                        const CsvUnits& units = {}) {
  SCOPED_TRACE(text);
  try {
    parse(text, units);
    ADD_FAILURE() << "no error; expected weld.csv:" << line << ": ..." << fragment;
  } catch (const InputError& e) {
    const std::string what = e.what();
    const std::string prefix = "weld.csv:" + std::to_string(line) + ": ";
    EXPECT_EQ(what.rfind(prefix, 0), 0u) << "expected prefix '" << prefix << "', got: " << what;
    EXPECT_NE(what.find(fragment), std::string::npos)
        << "expected '" << fragment << "' in: " << what;
    EXPECT_EQ(e.file(), "weld.csv");
    EXPECT_EQ(e.line(), line);
  }
}

const char* const kJointHeader = "target,j1_deg,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg\n";

TEST(ProgramCsv, ReadsJointTargetsInInternalUnits) {
  const RobotProgram p = parse(std::string("# spot welds\n") + kJointHeader +
                               "approach, 10, -20, 30, 0, 45, 90\n"
                               "weld 1,0,0,0,0,0,0\n");
  ASSERT_EQ(p.size(), 2);
  EXPECT_TRUE(p.has_joints);
  EXPECT_FALSE(p.cartesian());
  EXPECT_EQ(p.targets[0].label, "approach");
  EXPECT_EQ(p.targets[0].source_line, 3);
  EXPECT_EQ(p.targets[1].label, "weld 1");
  EXPECT_DOUBLE_EQ(p.targets[0].q[1], -20 * kDeg);
  EXPECT_DOUBLE_EQ(p.targets[0].q[5], 90 * kDeg);
  EXPECT_EQ(p.joint_units, std::vector<std::string>(6, "deg"));
  EXPECT_EQ(jointTargets(p).size(), 2u);
  EXPECT_THROW(cartesianTargets(p), InputError);
}

TEST(ProgramCsv, ReadsCartesianTargetsWithOrientationAndSeeds) {
  const RobotProgram p = parse(
      "x_m,y_m,z_m,roll_deg,pitch_deg,yaw_rad,q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad\n"
      "0.5,-0.25,0.75,180,0,1.5,0.1,0.2,-0.3,0,0.5,0\n");
  ASSERT_EQ(p.size(), 1);
  EXPECT_TRUE(p.cartesian());
  EXPECT_TRUE(p.has_orientation);
  EXPECT_TRUE(p.has_joints);
  EXPECT_EQ(p.targets[0].label, "1");
  EXPECT_DOUBLE_EQ(p.targets[0].position_mm.x(), 500.0);
  EXPECT_DOUBLE_EQ(p.targets[0].position_mm.y(), -250.0);
  ASSERT_TRUE(p.targets[0].roll_pitch_yaw_rad.has_value());
  EXPECT_DOUBLE_EQ((*p.targets[0].roll_pitch_yaw_rad)[0], 180 * kDeg);
  EXPECT_DOUBLE_EQ((*p.targets[0].roll_pitch_yaw_rad)[2], 1.5);
  const std::vector<CartesianTarget> targets = cartesianTargets(p);
  ASSERT_EQ(targets.size(), 1u);
  EXPECT_DOUBLE_EQ(targets[0].seed[2], -0.3);
  ASSERT_TRUE(targets[0].orientation.has_value());
  EXPECT_LT((*targets[0].orientation - rotationFromRollPitchYaw(kPi, 0, 1.5)).norm(), 1e-15);
}

TEST(ProgramCsv, PositionsWithoutOrientationOrSeeds) {
  const RobotProgram p = parse("x_mm,y_mm,z_mm\n500,0,600\n");
  EXPECT_TRUE(p.cartesian());
  EXPECT_FALSE(p.has_orientation);
  EXPECT_FALSE(p.has_joints);
  EXPECT_EQ(p.targets[0].q.size(), 0);
  EXPECT_FALSE(cartesianTargets(p)[0].orientation.has_value());
  EXPECT_THROW(jointTargets(p), InputError);
}

TEST(ProgramCsv, UnitsFromOptionsAndCrLfAndByteOrderMark) {
  const RobotProgram p = parse(
      "\xEF\xBB\xBFtarget,j1,j2,j3,j4,j5,j6,x,y,z,roll,pitch,yaw\r\n"
      "a,1,2,3,4,5,6,0.5,0,0.6,0,90,0\r\n",
      CsvUnits{AngleUnit::kDegree, LengthUnit::kMetre});
  EXPECT_DOUBLE_EQ(p.targets[0].q[0], 1 * kDeg);
  EXPECT_DOUBLE_EQ(p.targets[0].position_mm.z(), 600.0);
  EXPECT_DOUBLE_EQ((*p.targets[0].roll_pitch_yaw_rad)[1], 90 * kDeg);
  EXPECT_EQ(p.joint_units, std::vector<std::string>(6, "deg"));
  EXPECT_EQ(p.targets[0].label, "a");
}

TEST(ProgramCsv, BadInputNamesFileAndLine) {
  const std::string h = kJointHeader;
  expectProgramError("", 1, "no header line");
  expectProgramError("# only a comment\n\n", 1, "no header line");
  expectProgramError(h, 1, "no targets");
  expectProgramError("# c\n" + h + "\n", 2, "no targets");
  expectProgramError("target,j1_deg,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg,speed\n", 1,
                     "unknown column 'speed'");
  expectProgramError("target,j1_deg,j2_deg,j3_deg,j4_deg,j5_deg\n", 1, "missing joint column 'j6'");
  expectProgramError("j1_deg,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg,j6_rad\n", 1,
                     "column 'j6_rad' duplicates column 'j6_deg'");
  expectProgramError("j1_deg,j1_deg,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg\n", 1,
                     "duplicate column 'j1_deg'");
  expectProgramError("x_mm,y_mm\n1,2\n", 1, "missing position column(s) 'z' (z_mm or z_m)");
  expectProgramError("x_mm,y_mm,z_mm,roll_deg\n1,2,3,4\n", 1,
                     "missing orientation column(s) 'pitch' (pitch_deg or pitch_rad), 'yaw'");
  expectProgramError("roll_deg,pitch_deg,yaw_deg\n1,2,3\n", 1, "need the position columns");
  expectProgramError("target\na\n", 1, "neither joint columns nor a position");
  expectProgramError("x_mm,y_mm,z_deg\n", 1, "'deg' is not a unit for it");
  expectProgramError("j1_mm,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg\n", 1, "'mm' is not a unit");
  expectProgramError("x,y,z\n1,2,3\n", 1, "column 'x' states no unit");
  expectProgramError("x_mm,y_mm,z_mm\n1,2,3\n", 1, "contradictory units",
                     CsvUnits{std::nullopt, LengthUnit::kMetre});
  expectProgramError("x_mm,,z_mm\n", 1, "column 2 of the header has no name");
  expectProgramError(h + "a,1,2,3,4,5\n", 2, "the row has 6 fields, the header has 7 columns");
  expectProgramError(h + "a,1,2,3,4,5,6,7\n", 2, "the row has 8 fields");
  expectProgramError(h + "a,1,2,abc,4,5,6\n", 2, "column 'j3_deg': 'abc' is not a number");
  expectProgramError(h + "a,1,2,0x10,4,5,6\n", 2, "'0x10' is not a number");
  expectProgramError(h + "a,1,2,,4,5,6\n", 2, "column 'j3_deg' is empty");
  expectProgramError(h + "a,1,2,3,4,5,6\r\nb,1,2,nan,4,5,6\r\n", 3, "'nan' is not a finite number");
  expectProgramError(h + "a,1,2,3,4,5,inf\n", 2, "'inf' is not a finite number");
  expectProgramError(h + "a,1,2,3,4,5,1e999\n", 2, "not a finite number");
  expectProgramError("x_mm,y_mm,z_mm\n1,2,3\n\n# note\n4,5,x\n", 5, "'x' is not a number");
}

TEST(ProgramCsv, WarnsAboutJointsBeyondLimitsAndDuplicateLabels) {
  std::vector<InputWarning> warnings;
  parse(std::string(kJointHeader) + "a,0,120,0,0,0,0\na,0,0,0,0,0,0\n", {}, &warnings);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_EQ(warnings[0].line, 2);
  EXPECT_NE(warnings[0].message.find("j2 = 120 deg is beyond its limits [-90, 110] deg"),
            std::string::npos)
      << warnings[0].message;
  EXPECT_NE(warnings[1].message.find("target 'a' was already named on line 2"), std::string::npos);
  warnings.clear();
  parse(std::string(kJointHeader) + "a,0.1,0.2,0.3,0.1,0.2,0.3\n", {}, &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].message.find("were they written in radians"), std::string::npos);
}

TEST(ProgramCsv, ReadsFromAFileAndNamesIt) {
  const std::string dir = testing::makeTempDir("kincal-program");
  const std::string path = dir + "/p.csv";
  std::ofstream(path) << kJointHeader << "a,1,2,3,4,5\n";
  try {
    readProgramCsv(path, irb140());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ":2: ", 0), 0u) << e.what();
  }
  EXPECT_THROW(readProgramCsv(dir + "/missing.csv", irb140()), InputError);
}

/// A compensated program: the same robot as nominal and calibrated but for an offset of j2.
CompensationResult compensate(const RobotProgram& p) {
  Eigen::VectorXd error = Eigen::VectorXd::Zero(parameterCount(irb140()));
  error[findParameter(irb140(), "j2.theta")] = 0.001;
  const KinematicModel calibrated = withCorrections(irb140(), error);
  if (p.cartesian()) {
    Eigen::VectorXd seed(6);
    seed << 0.1, 0.2, -0.3, 0.4, 0.5, 0.6;
    return compensateCartesianTargets(irb140(), calibrated, cartesianTargets(p), seed, {});
  }
  return compensateJointTargets(irb140(), calibrated, jointTargets(p), {});
}

std::vector<std::vector<std::string>> csvRows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::string field;
    std::istringstream fields_in(line);
    while (std::getline(fields_in, field, ',')) fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

TEST(ProgramCsv, WritesTheCommandedJointsInTheProgramsUnits) {
  const RobotProgram p = parse(
      "target,j1_deg,j2_rad,j3_deg,j4_deg,j5_deg,j6_deg\n"
      "\"weld, first\",10,0.5,-30,20,45,90\n"
      "b,0,0.25,-60,0,30,0\n");
  const CompensationResult r = compensate(p);
  ASSERT_TRUE(r.ok());
  const std::string csv = commandedProgramToCsv(p, r, irb140());
  const auto rows = csvRows(csv);
  ASSERT_EQ(rows.size(), 3u) << csv;
  const std::vector<std::string> header = {"target",
                                           "j1_deg",
                                           "j2_rad",
                                           "j3_deg",
                                           "j4_deg",
                                           "j5_deg",
                                           "j6_deg",
                                           "d_j1_deg",
                                           "d_j2_rad",
                                           "d_j3_deg",
                                           "d_j4_deg",
                                           "d_j5_deg",
                                           "d_j6_deg",
                                           "position_residual_mm",
                                           "orientation_residual_deg",
                                           "status"};
  EXPECT_EQ(rows[0], header);
  EXPECT_NE(csv.find("\n\"weld, first\","), std::string::npos) << csv;  // quoted label
  EXPECT_EQ(rows[2][0], "b");
  EXPECT_EQ(rows[2].back(), "compensated");
  // j2 commanded = programmed - offset, in rad as the program wrote it; the change likewise.
  EXPECT_NEAR(std::stod(rows[2][2]), 0.25 - 0.001, 1e-12);
  EXPECT_NEAR(std::stod(rows[2][8]), -0.001, 1e-12);
  EXPECT_NEAR(std::stod(rows[2][3]), -60.0, 1e-9);
  EXPECT_LT(std::stod(rows[2][13]), 1e-9);
  // Full precision: the text reads back as the double written.
  EXPECT_EQ(std::stod(rows[2][2]), r.targets[1].q_command[1]);
  EXPECT_EQ(std::stod(rows[2][1]) * kDeg, r.targets[1].q_command[0]);
}

TEST(ProgramCsv, CartesianProgramsAreWrittenInDegreesOrTheOptionsUnit) {
  Eigen::VectorXd q(6);
  q << 0.1, 0.2, -0.3, 0.4, 0.5, 0.6;
  const Eigen::Vector3d p_mm = forwardKinematics(irb140(), q).translation();
  const RobotProgram p = parse("x_mm,y_mm,z_mm\n" + std::to_string(p_mm.x()) + "," +
                               std::to_string(p_mm.y()) + "," + std::to_string(p_mm.z()) + "\n");
  const CompensationResult r = compensate(p);
  ASSERT_TRUE(r.ok()) << r.targets[0].message;
  EXPECT_EQ(csvRows(commandedProgramToCsv(p, r, irb140()))[0][1], "j1_deg");
  EXPECT_EQ(csvRows(commandedProgramToCsv(p, r, irb140(), CsvUnits{AngleUnit::kRadian, {}}))[0][1],
            "j1_rad");
}

TEST(ProgramCsv, WritesAtomicallyButNeverOverTheProgram) {
  const std::string dir = testing::makeTempDir("kincal-program-out");
  const std::string in = dir + "/program.csv";
  const std::string text = std::string(kJointHeader) + "a,10,20,-30,20,45,90\n";
  std::ofstream(in) << text;
  const RobotProgram p = readProgramCsv(in, irb140());
  const CompensationResult r = compensate(p);
  EXPECT_THROW(writeCommandedProgramCsv(p, r, irb140(), in), InputError);
  EXPECT_EQ(testing::slurp(in), text);
  writeCommandedProgramCsv(p, r, irb140(), dir + "/commanded.csv");
  EXPECT_EQ(testing::slurp(dir + "/commanded.csv"), commandedProgramToCsv(p, r, irb140()));
  CompensationResult wrong = r;
  wrong.targets.clear();
  EXPECT_THROW(commandedProgramToCsv(p, wrong, irb140()), InputError);
}

}  // namespace
}  // namespace kincal
