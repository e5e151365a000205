// The lint flags DH and MDH rows that join (nearly) parallel joint axes, and nothing else.
#include "kincal/model/model_lint.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "kincal/io/builtin_models.hpp"
#include "kincal/io/model_yaml.hpp"

namespace kincal {
namespace {

/// A three-joint arm whose middle rows are given as YAML chain entries.
KinematicModel arm(const std::string& rows) {
  return parseModelYaml(
      "kincal_model: 1\n"
      "units: {length: mm, angle: deg}\n"
      "joints: [{name: j1, type: revolute}, {name: j2, type: revolute},"
      " {name: j3, type: revolute}]\n"
      "chain:\n"
      "  - row: base\n"
      "    transforms: [{tx: 0}, {ty: 0}, {tz: 0}]\n" +
          rows +
          "  - row: tool\n"
          "    transforms: [{tx: 0}, {ty: 0}, {tz: 100}]\n",
      "arm.yaml");
}

std::vector<std::string> warnedRows(const KinematicModel& model, double tolerance_rad = 0.0175) {
  std::vector<std::string> rows;
  for (const LintWarning& w : lintModel(model, tolerance_rad)) rows.push_back(w.row);
  return rows;
}

TEST(ModelLint, PaperModelGetsAWarningOnTheDhRowOfJoint2) {
  const std::vector<LintWarning> warnings = lintModel(builtinModel("irb140-paper"));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].row, "j2");
  EXPECT_NE(warnings[0].message.find("j2 and j3 are parallel"), std::string::npos)
      << warnings[0].message;
  EXPECT_NE(warnings[0].message.find("Hayati"), std::string::npos) << warnings[0].message;
}

TEST(ModelLint, GeometricIrb140AndIiwaAreClean) {
  EXPECT_TRUE(lintModel(builtinModel("irb140")).empty());
  EXPECT_TRUE(lintModel(builtinModel("iiwa14")).empty());
}

TEST(ModelLint, DhRowWithSmallAlphaBeforeAnotherJointIsFlagged) {
  const std::string tail = "  - dh: {joint: j3, theta: 0, d: 0, a: 100, alpha: 90}\n";
  EXPECT_EQ(warnedRows(arm("  - dh: {joint: j1, theta: 0, d: 300, a: 0, alpha: -90}\n"
                           "  - dh: {joint: j2, theta: 0, d: 0, a: 400, alpha: 0}\n" +
                           tail)),
            std::vector<std::string>{"j2"});
  // Nearly parallel (0.5 deg) is flagged; 2 deg is not, at the default tolerance of 1 deg.
  EXPECT_EQ(warnedRows(arm("  - dh: {joint: j1, theta: 0, d: 300, a: 0, alpha: -90}\n"
                           "  - dh: {joint: j2, theta: 0, d: 0, a: 400, alpha: 0.5}\n" +
                           tail)),
            std::vector<std::string>{"j2"});
  const KinematicModel two_deg =
      arm("  - dh: {joint: j1, theta: 0, d: 300, a: 0, alpha: -90}\n"
          "  - dh: {joint: j2, theta: 0, d: 0, a: 400, alpha: 2}\n" +
          tail);
  EXPECT_TRUE(warnedRows(two_deg).empty());
  EXPECT_EQ(warnedRows(two_deg, 3 * kPi / 180), std::vector<std::string>{"j2"});
  // Antiparallel axes are parallel lines too.
  EXPECT_EQ(warnedRows(arm("  - dh: {joint: j1, theta: 0, d: 300, a: 0, alpha: 180}\n"
                           "  - dh: {joint: j2, theta: 0, d: 0, a: 400, alpha: 90}\n" +
                           tail)),
            std::vector<std::string>{"j1"});
}

TEST(ModelLint, LastDhRowHasNoNextJointAndIsNotFlagged) {
  EXPECT_TRUE(warnedRows(arm("  - dh: {joint: j1, theta: 0, d: 300, a: 0, alpha: -90}\n"
                             "  - dh: {joint: j2, theta: 0, d: 0, a: 400, alpha: 90}\n"
                             "  - dh: {joint: j3, theta: 0, d: 100, a: 0, alpha: 0}\n"))
                  .empty());
}

TEST(ModelLint, HayatiRowsOnParallelAxesAreTheCure) {
  EXPECT_TRUE(warnedRows(arm("  - dh: {joint: j1, theta: 0, d: 300, a: 0, alpha: -90}\n"
                             "  - hayati: {joint: j2, theta: 0, a: 400, alpha: 0, beta: 0}\n"
                             "  - dh: {joint: j3, theta: 0, d: 0, a: 100, alpha: 90}\n"))
                  .empty());
}

TEST(ModelLint, MdhRowIsFlaggedWhenItsAlphaJoinsThePreviousAxisToItsOwn) {
  // MDH: the row's alpha relates the previous joint's axis to this one's.
  EXPECT_EQ(warnedRows(arm("  - mdh: {joint: j1, alpha: 0, a: 0, theta: 0, d: 300}\n"
                           "  - mdh: {joint: j2, alpha: -90, a: 0, theta: 0, d: 0}\n"
                           "  - mdh: {joint: j3, alpha: 0, a: 400, theta: 0, d: 0}\n")),
            std::vector<std::string>{"j3"});
  // The first MDH row (alpha 0 from the base frame) has no previous joint.
  EXPECT_TRUE(warnedRows(arm("  - mdh: {joint: j1, alpha: 0, a: 0, theta: 0, d: 300}\n"
                             "  - mdh: {joint: j2, alpha: -90, a: 0, theta: 0, d: 0}\n"
                             "  - mdh: {joint: j3, alpha: 90, a: 400, theta: 0, d: 0}\n"))
                  .empty());
}

TEST(ModelLint, LooksAtTheActualNextAxisNotOnlyAtAlpha) {
  // alpha 0, but the next joint turns about x: the axes are perpendicular.
  EXPECT_TRUE(warnedRows(arm("  - dh: {joint: j1, theta: 0, d: 300, a: 0, alpha: 0}\n"
                             "  - row: r2\n"
                             "    transforms: [{tx: 100}, {rx: 0, joint: j2}]\n"
                             "  - dh: {joint: j3, theta: 0, d: 0, a: 100, alpha: 90}\n"))
                  .empty());
}

}  // namespace
}  // namespace kincal
