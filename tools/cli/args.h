// A small, strict flag parser shared by every `oanet <command>`: declared options only, typed
// values, generated --help. Unknown flags and bad values are usage errors (exit code 2).
#pragma once
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace oanet::cli {

// Exit codes that mean something (documented in README.md).
enum ExitCode : int {
  kExitOk = 0,
  kExitFailed = 1,      // the command ran and its check failed (parity, compare-cpu, tests)
  kExitUsage = 2,       // bad command line
  kExitBadInput = 3,    // an input file or value was wrong (the message says which)
  kExitNoDevice = 4,    // a Vulkan device was required and none is usable
};

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ArgParser {
 public:
  ArgParser(std::string command, std::string summary);
  // A --name VALUE option with a default shown in --help.
  ArgParser& option(const std::string& name, const std::string& default_value,
                    const std::string& help);
  // A --name switch (false unless given).
  ArgParser& flag(const std::string& name, const std::string& help);
  // A required positional argument.
  ArgParser& positional(const std::string& name, const std::string& help);

  // Returns false when --help was asked (help already printed). Throws UsageError.
  bool parse(const std::vector<std::string>& args);

  std::string get(const std::string& name) const;
  int get_int(const std::string& name) const;
  long long get_int64(const std::string& name) const;
  double get_double(const std::string& name) const;
  bool get_flag(const std::string& name) const;
  // Throws UsageError unless the value is one of |choices|.
  std::string get_choice(const std::string& name, const std::vector<std::string>& choices) const;
  std::string help() const;

 private:
  struct Option {
    std::string default_value, help;
    bool is_flag = false;
  };
  std::string command_, summary_;
  std::vector<std::string> option_order_;
  std::map<std::string, Option> options_;
  std::vector<std::pair<std::string, std::string>> positionals_;
  std::map<std::string, std::string> values_;
};

}  // namespace oanet::cli
