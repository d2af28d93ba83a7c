// The command line of every `oanet <command>`, parsed by CLI11 straight into the structs that
// configure the command: each option is bound to a struct member, so its default is that member's
// initializer (and --help prints it from there). Every option takes '_' and '-' between words
// alike (--use_ratio and --use-ratio); --help shows the spelling it is declared with. Whatever
// CLI11 rejects (an unknown option, a bad or missing value, a missing argument) is a UsageError.
#pragma once
#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include "tools/cli/commands.h"
#include "tools/cli/exit_codes.h"

namespace oanet::cli {

// "use_ratio" → "--use_ratio,--use-ratio"; "compare-cpu" → "--compare-cpu,--compare_cpu";
// "json" → "--json". The given spelling comes first: it is the one --help shows.
std::string both_spellings(const std::string& name);

// CLI11 reads integers with strtoll in base 0 ("010" is 8, "08" an error); the options of oanet
// have always been decimal. Rewrites a decimal integer so that CLI11 reads it as such, or rejects
// the value.
CLI::Validator decimal_integer();

// Rejects a number below |minimum| ("must be at least 1, got 0"); a value that is no number is
// left to CLI11's conversion to reject.
CLI::Validator at_least(double minimum);

// A finite number at least |minimum|, or above it when |exclusive| ("must be positive, got 0"):
// "inf" and "nan" convert to doubles and would otherwise be taken, and "" as 0.
CLI::Validator finite_number(double minimum, bool exclusive);

// An integer in [minimum, maximum]; |why| says where the limit comes from.
CLI::Validator integer_in(long long minimum, long long maximum, const std::string& why);

// Runs |check| (a validate() of the options) and turns its oanet::Error into a UsageError of
// |command|: a value out of range is a bad command line, exit 2.
void check_options(const std::string& command, const std::function<void()>& check);

// The flag of an option-struct field an OptionError names (base/option_error.h): "precision" is
// --precision, "ransac_probability" --ransac-prob; a field without a flag is its own name.
std::string flag_of(const std::string& field);

// What every command and `bench` subcommand has alike: -h/--help (one spelling per option, with
// its default), --version, and the last of a repeated option winning.
void configure_command(CLI::App& app);

// --name VALUE bound to |value|: what |value| holds now is the default. |aliases| are older names
// that keep working, in both spellings too, without being shown.
template <class T>
CLI::Option* add_option(CLI::App& app, const std::string& name, T& value, const std::string& help,
                        const std::vector<std::string>& aliases = {});

// --name, a switch: |value| becomes true when it is given.
CLI::Option* add_flag(CLI::App& app, const std::string& name, bool& value, const std::string& help);

// Parses |args| (the words after the command's name) into the variables bound to |app|. Returns
// false when --help or --version was asked for (and printed). Throws UsageError.
bool parse_command_line(CLI::App& app, const Args& args);

// ---- implementation of the template

namespace detail {
template <class T>
inline constexpr bool kIsInteger = std::is_integral_v<T> && !std::is_same_v<T, bool>;
template <class T>
inline constexpr bool kIsInteger<std::vector<T>> = kIsInteger<T>;

std::string option_names(const std::string& name, const std::vector<std::string>& aliases);
}  // namespace detail

template <class T>
CLI::Option* add_option(CLI::App& app, const std::string& name, T& value, const std::string& help,
                        const std::vector<std::string>& aliases) {
  CLI::Option* option =
      app.add_option(detail::option_names(name, aliases), value, help)->capture_default_str();
  if constexpr (detail::kIsInteger<T>) option->transform(decimal_integer());
  return option;
}

}  // namespace oanet::cli
