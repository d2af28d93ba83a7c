// The two pieces of machine-readable (JSON) output that host/eval reports and the `oanet`
// commands' --json all need, so that every writer quotes and prints the same way.
#pragma once
#include <string>

namespace oanet {

// |s| as a JSON string literal: in double quotes, with `"` and `\` escaped and control
// characters (below U+0020, which JSON forbids raw) written as \u00XX.
std::string json_string(const std::string& s);

// |v| printed by |printf_format| (one conversion of a double, e.g. "%.6e"), or `null` when |v| is
// NaN or infinite: JSON has neither.
std::string json_number(double v, const char* printf_format = "%.10g");

}  // namespace oanet
