// The C exporter's names and literals (the generated C compiled and run: cli/test_export.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "export/c_text.hpp"
#include "ncp/error.hpp"
#include "ncp/export.hpp"

namespace {

TEST(ExportText, NamesAndLiterals) {
  EXPECT_EQ(ncp::default_export_name("mountaincar-gym"), "mountaincar_gym");
  EXPECT_EQ(ncp::default_export_name("2d-Task"), "ncp_2d_task");
  EXPECT_EQ(ncp::default_export_name("int"), "int_policy");
  EXPECT_NO_THROW(ncp::check_export_name("tw_policy2"));
  EXPECT_THROW(ncp::check_export_name(""), ncp::Error);
  EXPECT_EQ(ncp::detail::float_literal(3.0, "x"), "3.0f");
  EXPECT_EQ(ncp::detail::float_literal(0.1, "x"), "0.100000001f");
  EXPECT_EQ(ncp::detail::float_literal(-1e-30, "x"), "-1e-30f");
  // Every literal reads back as the float nearest to the value.
  for (const double value :
       {0.0500000007, 1.0 / 3.0, -58.0778008, 2500.0000000000005, 1e-38, 3.4e38, 123456789.0}) {
    const std::string text = ncp::detail::float_literal(value, "x");
    EXPECT_EQ(std::strtof(text.c_str(), nullptr), static_cast<float>(value)) << text;
  }
  EXPECT_THROW(ncp::detail::float_literal(1e300, "x"), ncp::Error);
  EXPECT_THROW(ncp::detail::float_literal(std::nan(""), "x"), ncp::Error);
  EXPECT_EQ(ncp::detail::c_string_literal("a\"b\\\n"), "\"a\\\"b\\\\\\012\"");
  EXPECT_EQ(ncp::detail::comment_text("a*/b/*c"), "a* /b/ *c");
}

}  // namespace
