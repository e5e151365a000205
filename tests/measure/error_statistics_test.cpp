#include "kincal/measure/error_statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace kincal {
namespace {

TEST(ErrorStatistics, PaperEquations21And22) {
  const ErrorStatistics s = statisticsOf({1.0, 2.0, 3.0, 4.0});
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.mean_mm, 2.5);
  EXPECT_DOUBLE_EQ(s.std_mm, std::sqrt(1.25));  // population form: divided by n
  EXPECT_DOUBLE_EQ(s.max_mm, 4.0);
  EXPECT_DOUBLE_EQ(s.rms_mm, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.p95_mm, 3.85);
}

TEST(ErrorStatistics, EmptyAndSingle) {
  EXPECT_EQ(statisticsOf({}).count, 0);
  const ErrorStatistics s = statisticsOf({0.3});
  EXPECT_DOUBLE_EQ(s.p95_mm, 0.3);
  EXPECT_DOUBLE_EQ(s.std_mm, 0.0);
}

}  // namespace
}  // namespace kincal
