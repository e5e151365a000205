#include "kincal/model/elementary_transform.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace kincal {
namespace {

TEST(ElementaryTransform, RotationsMatchAngleAxis) {
  const double angle = 0.7;
  const Eigen::Vector3d axes[] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                  Eigen::Vector3d::UnitZ()};
  for (int a = 0; a < 3; ++a) {
    const Eigen::Matrix3d expected = Eigen::AngleAxisd(angle, axes[a]).toRotationMatrix();
    const Eigen::Isometry3d T = elementaryTransform(Motion::kRotation, static_cast<Axis>(a), angle);
    EXPECT_TRUE(T.linear().isApprox(expected, 1e-15)) << "axis " << a;
    EXPECT_TRUE(T.translation().isZero(0.0));
  }
}

TEST(ElementaryTransform, TranslationsMoveAlongOneAxis) {
  for (int a = 0; a < 3; ++a) {
    const Eigen::Isometry3d T =
        elementaryTransform(Motion::kTranslation, static_cast<Axis>(a), 12.5);
    Eigen::Vector3d expected = Eigen::Vector3d::Zero();
    expected[a] = 12.5;
    EXPECT_EQ(T.translation(), expected);
    EXPECT_TRUE(T.linear().isIdentity(0.0));
  }
}

TEST(ElementaryTransform, SymbolsAndUnits) {
  EXPECT_EQ(transformSymbol(Motion::kTranslation, Axis::kY), "ty");
  EXPECT_EQ(transformSymbol(Motion::kRotation, Axis::kZ), "rz");
  EXPECT_STREQ(parameterUnit(Motion::kRotation), "rad");
  EXPECT_STREQ(parameterUnit(Motion::kTranslation), "mm");
}

}  // namespace
}  // namespace kincal
