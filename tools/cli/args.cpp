#include "tools/cli/args.h"

#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "base/error.h"
#include "base/option_error.h"
#include "base/version.h"

namespace oanet::cli {
namespace {

// |text| as a whole base-10 integer within long long, or nothing.
std::optional<long long> whole_decimal(const std::string& text) {
  std::size_t used = 0;
  long long value = 0;
  try {
    value = std::stoll(text, &used, 10);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used == 0 || used != text.size()) return std::nullopt;
  return value;
}

// CLI11 lists every name of an option in --help; the first is the documented spelling.
class DocumentedNameFormatter : public CLI::Formatter {
 public:
  std::string make_option_name(const CLI::Option* option, bool positional) const override {
    return option->get_name(positional, false);
  }
};

}  // namespace

std::string both_spellings(const std::string& name) {
  std::string other = name;
  for (char& c : other) c = c == '_' ? '-' : c == '-' ? '_' : c;
  return other == name ? "--" + name : "--" + name + ",--" + other;
}

namespace detail {
std::string option_names(const std::string& name, const std::vector<std::string>& aliases) {
  std::string names = both_spellings(name);
  for (const std::string& alias : aliases) names += "," + both_spellings(alias);
  return names;
}
}  // namespace detail

CLI::Validator decimal_integer() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const std::optional<long long> value = whole_decimal(text);
        if (!value) return "expects an integer, got '" + text + "'";
        text = std::to_string(*value);
        return {};
      },
      "", "decimal integer");
}

CLI::Validator at_least(double minimum) {
  return CLI::Validator(
      [minimum](std::string& text) -> std::string {
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0' || value >= minimum) return {};
        std::ostringstream message;
        message << "must be at least " << minimum << ", got " << text;
        return message.str();
      },
      "", "at least");
}

CLI::Validator finite_number(double minimum, bool exclusive) {
  return CLI::Validator(
      [minimum, exclusive](std::string& text) -> std::string {
        if (text.empty()) return "expects a number, got ''";  // CLI11 would read it as 0
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0') return {};  // CLI11's conversion rejects it
        std::ostringstream message;
        if (!std::isfinite(value)) {
          message << "must be a finite number, got " << text;
        } else if (exclusive ? !(value > minimum) : !(value >= minimum)) {
          if (minimum == 0)
            message << "must be " << (exclusive ? "positive" : "non-negative") << ", got " << text;
          else
            message << "must be " << (exclusive ? "above " : "at least ") << minimum << ", got "
                    << text;
        }
        return message.str();
      },
      "", "finite number");
}

CLI::Validator integer_in(long long minimum, long long maximum, const std::string& why) {
  return CLI::Validator(
      [minimum, maximum, why](std::string& text) -> std::string {
        const std::optional<long long> value = whole_decimal(text);
        if (value && *value >= minimum && *value <= maximum) return {};
        std::ostringstream message;
        message << "must be an integer in " << minimum << ".." << maximum << " (" << why
                << "), got " << text;
        return message.str();
      },
      "", "integer in range");
}

std::string flag_of(const std::string& field) {
  static const std::map<std::string, std::string> kFlags = {
      {"device", "--device"},
      {"precision", "--precision"},
      {"threads", "--threads"},
      {"checkpoint", "--checkpoint"},
      {"use_ratio", "--use_ratio"},
      {"use_mutual", "--use_mutual"},
      {"ransac_threshold", "--ransac-threshold"},
      {"ransac_probability", "--ransac-prob"},
      {"ransac_iterations", "--ransac-iterations"}};
  const auto it = kFlags.find(field);
  return it == kFlags.end() ? field : it->second;
}

void check_options(const std::string& command, const std::function<void()>& check) {
  try {
    check();
  } catch (const OptionError& e) {
    throw UsageError(command + ": " + flag_of(e.field()) + ": " + e.what() + " (see --help)");
  } catch (const Error& e) {
    throw UsageError(command + ": " + e.what() + " (see --help)");
  }
}

void configure_command(CLI::App& app) {
  auto formatter = std::make_shared<DocumentedNameFormatter>();
  formatter->column_width(40);
  app.formatter(formatter);
  app.set_help_flag("-h,--help", "print this help and exit");
  app.set_version_flag("--version", version_text(), "print the version and the git commit");
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.footer("Options take '_' or '-' between words alike: --use_ratio is --use-ratio.");
}

CLI::Option* add_flag(CLI::App& app, const std::string& name, bool& value,
                      const std::string& help) {
  return app.add_flag(both_spellings(name), value, help);
}

bool parse_command_line(CLI::App& app, const Args& args) {
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes from the back
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() != static_cast<int>(CLI::ExitCodes::Success))
      throw UsageError(app.get_name() + ": " + e.what() + " (see --help)");
    app.exit(e);  // --help or --version, on stdout
    return false;
  }
  return true;
}

}  // namespace oanet::cli
