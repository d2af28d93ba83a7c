#include "host/core/json_text.h"

#include <cmath>
#include <cstdio>

namespace oanet {

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (static_cast<unsigned char>(c) < 0x20) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", static_cast<unsigned>(c));
      out += escaped;
      continue;
    }
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string json_number(double v, const char* printf_format) {
  if (!std::isfinite(v)) return "null";
  char buffer[64];  // room for "%.40e" of any double
  std::snprintf(buffer, sizeof buffer, printf_format, v);
  return buffer;
}

}  // namespace oanet
