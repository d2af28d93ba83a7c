// host/core/json_text.h: what every --json output and eval report relies on to stay valid JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "host/core/json_text.h"

namespace oanet {
namespace {

TEST(JsonText, StringIsQuotedWithQuoteAndBackslashEscaped) {
  EXPECT_EQ(json_string(""), "\"\"");
  EXPECT_EQ(json_string("llvmpipe (LLVM 15.0.6)"), "\"llvmpipe (LLVM 15.0.6)\"");
  EXPECT_EQ(json_string("say \"hi\""), "\"say \\\"hi\\\"\"");
  EXPECT_EQ(json_string("C:\\data\\x.h5"), "\"C:\\\\data\\\\x.h5\"");
  EXPECT_EQ(json_string("\\\""), "\"\\\\\\\"\"");  // a backslash then a quote: each escaped once
}

TEST(JsonText, StringWritesControlCharactersAsUnicodeEscapes) {
  EXPECT_EQ(json_string("a\nb\tc"), "\"a\\u000ab\\u0009c\"");
  EXPECT_EQ(json_string(std::string("x\0y", 3)), "\"x\\u0000y\"");
  EXPECT_EQ(json_string("caf\xc3\xa9"), "\"caf\xc3\xa9\"");  // UTF-8 passes through
}

TEST(JsonText, NonFiniteNumbersAreNull) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(json_number(std::nan("")), "null");
  EXPECT_EQ(json_number(kInf), "null");
  EXPECT_EQ(json_number(-kInf), "null");
  EXPECT_EQ(json_number(std::nan(""), "%.6e"), "null");
}

TEST(JsonText, FiniteNumbersFollowTheFormat) {
  EXPECT_EQ(json_number(0.5), "0.5");
  EXPECT_EQ(json_number(1.0 / 3.0), "0.3333333333");  // default %.10g
  EXPECT_EQ(json_number(-2.5e-7), "-2.5e-07");
  EXPECT_EQ(json_number(1234.5, "%.6e"), "1.234500e+03");
  EXPECT_EQ(json_number(0.0, "%.6e"), "0.000000e+00");
}

}  // namespace
}  // namespace oanet
