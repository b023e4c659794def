// format_duration: the "... left" of every progress line.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "bdl/orchestrator/progress.hpp"

namespace bdl::orchestrator {
namespace {

TEST(Progress, DurationsReadAsSecondsMinutesOrHours) {
  EXPECT_EQ(format_duration(5.04), "5.0 s");
  EXPECT_EQ(format_duration(125), "2 min 05 s");
  EXPECT_EQ(format_duration(3 * 3600 + 125), "3 h 02 min");
  EXPECT_EQ(format_duration(-1), "?");
  EXPECT_EQ(format_duration(std::nan("")), "?");
  // A rate near zero gives an estimate of ages; it must still read as one
  // (an int overflowed into "-2147483648 h" once).
  EXPECT_EQ(format_duration(3.6e13), "10000000000 h 00 min");
}

}  // namespace
}  // namespace bdl::orchestrator
