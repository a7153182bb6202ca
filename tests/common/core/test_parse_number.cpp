// The strict number parser: whole-text numbers only, no wrap-around, no overflow.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "vigil/core/parse_number.hpp"

namespace vigil {
namespace {

TEST(ParseInt, AcceptsPlainDecimalIntegers) {
  EXPECT_EQ(parse_int<int>("42").value(), 42);
  EXPECT_EQ(parse_int<int>("+42").value(), 42);
  EXPECT_EQ(parse_int<int>("-7").value(), -7);
  EXPECT_EQ(parse_int<std::uint64_t>("18446744073709551615").value(),
            std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(parse_int<std::uint32_t>("-0").value(), 0U);
}

TEST(ParseInt, RejectsOverflowAndWrapAround) {
  EXPECT_EQ(parse_int<std::uint64_t>("99999999999999999999999").error(),
            ParseNumberError::OutOfRange);
  EXPECT_EQ(parse_int<std::uint64_t>("-5").error(), ParseNumberError::OutOfRange);
  EXPECT_EQ(parse_int<std::int32_t>("2147483648").error(), ParseNumberError::OutOfRange);
  EXPECT_EQ(parse_int<std::int32_t>("-2147483649").error(), ParseNumberError::OutOfRange);
  EXPECT_EQ(parse_int<std::uint8_t>("256").error(), ParseNumberError::OutOfRange);
}

TEST(ParseInt, RejectsJunkBlanksAndEmpty) {
  EXPECT_EQ(parse_int<int>("").error(), ParseNumberError::Empty);
  EXPECT_EQ(parse_int<int>("12abc").error(), ParseNumberError::NotANumber);
  EXPECT_EQ(parse_int<int>(" 12").error(), ParseNumberError::NotANumber);
  EXPECT_EQ(parse_int<int>("12 ").error(), ParseNumberError::NotANumber);
  EXPECT_EQ(parse_int<int>("1.5").error(), ParseNumberError::NotANumber);
  EXPECT_EQ(parse_int<int>("0x10").error(), ParseNumberError::NotANumber);
  EXPECT_EQ(parse_int<int>("+").error(), ParseNumberError::NotANumber);
  EXPECT_EQ(parse_int<int>("++1").error(), ParseNumberError::NotANumber);
  EXPECT_EQ(parse_int<unsigned>("-").error(), ParseNumberError::NotANumber);
  EXPECT_EQ(parse_int<unsigned>("-1x").error(), ParseNumberError::NotANumber);
}

TEST(ParseInt, EnforcesTheGivenRange) {
  EXPECT_EQ(parse_int<int>("0", 1, 100).error(), ParseNumberError::OutOfRange);
  EXPECT_EQ(parse_int<int>("101", 1, 100).error(), ParseNumberError::OutOfRange);
  EXPECT_EQ(parse_int<int>("100", 1, 100).value(), 100);
  EXPECT_EQ(parse_int<unsigned>("-0", 1U, 5U).error(), ParseNumberError::OutOfRange);
}

TEST(ParseDouble, AcceptsDecimalAndExponentForms) {
  EXPECT_DOUBLE_EQ(parse_double("1.5").value(), 1.5);
  EXPECT_DOUBLE_EQ(parse_double("+1.5").value(), 1.5);
  EXPECT_DOUBLE_EQ(parse_double("-2e-3").value(), -2e-3);
  EXPECT_DOUBLE_EQ(parse_double(".5").value(), 0.5);
  EXPECT_DOUBLE_EQ(parse_double("3.").value(), 3.0);
}

TEST(ParseDouble, RejectsNonFiniteHexAndJunk) {
  EXPECT_EQ(parse_double("inf").error(), ParseNumberError::NotFinite);
  EXPECT_EQ(parse_double("-Infinity").error(), ParseNumberError::NotFinite);
  EXPECT_EQ(parse_double("nan").error(), ParseNumberError::NotFinite);
  EXPECT_EQ(parse_double("1e400").error(), ParseNumberError::OutOfRange);
  EXPECT_EQ(parse_double("0x1p3").error(), ParseNumberError::NotANumber);
  EXPECT_EQ(parse_double("1.5m").error(), ParseNumberError::NotANumber);
  EXPECT_EQ(parse_double("1.5 ").error(), ParseNumberError::NotANumber);
  EXPECT_EQ(parse_double("").error(), ParseNumberError::Empty);
  EXPECT_EQ(parse_double("1e").error(), ParseNumberError::NotANumber);
  EXPECT_EQ(parse_double("--1").error(), ParseNumberError::NotANumber);
}

TEST(ParseDouble, EnforcesTheGivenRange) {
  EXPECT_EQ(parse_double("1.01", 0.0, 1.0).error(), ParseNumberError::OutOfRange);
  EXPECT_EQ(parse_double("-0.01", 0.0, 1.0).error(), ParseNumberError::OutOfRange);
  EXPECT_DOUBLE_EQ(parse_double("1", 0.0, 1.0).value(), 1.0);
}

TEST(ParseNumber, ErrorTextNamesOptionValueAndExpectation) {
  const auto e = parse_int<std::uint64_t>("-5");
  const std::string m = describe_number_error("--link-seed", "-5", e.error(), "an integer >= 0");
  EXPECT_EQ(m, "--link-seed -5: out of range (expected an integer >= 0)");
}

}  // namespace
}  // namespace vigil
