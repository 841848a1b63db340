#include "core/numbers.h"

#include <gtest/gtest.h>

#include <cstdint>

namespace rowtrace {
namespace {

TEST(ParseInt, TakesTheWholeTextAndNothingElse) {
  int v = -7;
  EXPECT_TRUE(ParseInt("42", &v));
  EXPECT_EQ(v, 42);
  EXPECT_TRUE(ParseInt("+3", &v));
  EXPECT_EQ(v, 3);
  EXPECT_TRUE(ParseInt("-12", &v));
  EXPECT_EQ(v, -12);
  v = 5;
  for (const char* bad : {"", " 3", "3 ", "3x", "+", "-", "+-3", "--3", "0x10", "1e3", "3.0",
                          "2147483648", "-2147483649"}) {
    EXPECT_FALSE(ParseInt(bad, &v)) << bad;
    EXPECT_EQ(v, 5) << "a refused text changed the value: " << bad;
  }
  int64_t big = 0;
  EXPECT_TRUE(ParseInt("9223372036854775807", &big));
  EXPECT_EQ(big, INT64_MAX);
  EXPECT_FALSE(ParseInt("9223372036854775808", &big));
}

TEST(ParseUint, RefusesNegativeNumbersInsteadOfWrapping) {
  uint64_t v = 1;
  EXPECT_TRUE(ParseUint("18446744073709551615", &v));
  EXPECT_EQ(v, UINT64_MAX);
  EXPECT_FALSE(ParseUint("-1", &v));
  EXPECT_FALSE(ParseUint("18446744073709551616", &v));
}

TEST(ParseDouble, ExponentsYesBlanksAndNonFiniteNo) {
  double d = 0;
  EXPECT_TRUE(ParseDouble("1e-3", &d));
  EXPECT_DOUBLE_EQ(d, 1e-3);
  EXPECT_TRUE(ParseDouble("+.5", &d));
  EXPECT_DOUBLE_EQ(d, 0.5);
  EXPECT_TRUE(ParseDouble("-2.", &d));
  EXPECT_DOUBLE_EQ(d, -2.0);
  for (const char* bad : {"", " 1", "1 ", "nan", "inf", "-inf", "1e999", "1,5", "e3", "."})
    EXPECT_FALSE(ParseDouble(bad, &d)) << bad;
  float f = 0;
  EXPECT_TRUE(ParseFloat("0.1", &f));
  EXPECT_EQ(f, 0.1f);
  EXPECT_FALSE(ParseFloat("1e39", &f)) << "past a float's range";
}

}  // namespace
}  // namespace rowtrace
