// Every `oanet` command's command line through the built executable: --version, --help (one
// spelling per option), the other spelling of every option accepted, usage errors exit 2.
#include <gtest/gtest.h>

#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/cli_run.h"

namespace oanet {
namespace {

using test::run_cli;

const std::vector<std::string> kCommands = {
    "devices", "bench matmul", "bench model", "check-parity", "synth",        "stats",
    "dump",    "eval",         "train",       "demo",         "colmap-verify"};

// The names of the options of `oanet <command> --help` that take a value ("  --name TYPE…").
std::vector<std::string> value_options(const std::string& help) {
  std::vector<std::string> names;
  std::istringstream lines(help);
  const std::regex option_line("^  --([A-Za-z0-9_-]+) [A-Z]+");
  std::smatch m;
  for (std::string line; std::getline(lines, line);)
    if (std::regex_search(line, m, option_line)) names.push_back(m[1]);
  return names;
}

std::string other_spelling(std::string name) {
  for (char& c : name) c = c == '_' ? '-' : c == '-' ? '_' : c;
  return name;
}

TEST(CommandLine, VersionOnTheToolAndEveryCommand) {
  const std::regex version(
      "oanet [0-9]+\\.[0-9]+\\.[0-9]+ \\(git ([0-9a-f]+(-dirty)?|unknown)\\)\n");
  const auto r = run_cli("--version");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::regex_match(r.output, version)) << r.output;
  for (const std::string& command : kCommands) {
    const auto c = run_cli(command + " --version");
    EXPECT_EQ(c.exit_code, 0) << command << ": " << c.output;
    EXPECT_EQ(c.output, r.output) << command;
  }
}

// Each option given in its other spelling without a value: a usage error that names the option
// (so it was recognized), not "not expected". --help shows the documented spelling alone.
TEST(CommandLine, EveryOptionTakesBothSpellingsAndHelpShowsOne) {
  std::size_t checked = 0;
  for (const std::string& command : kCommands) {
    const auto help = run_cli(command + " --help");
    ASSERT_EQ(help.exit_code, 0) << command << ": " << help.output;
    for (const std::string& name : value_options(help.output)) {
      const std::string other = other_spelling(name);
      if (other == name) continue;
      ++checked;
      EXPECT_EQ(help.output.find("\n  --" + other + " "), std::string::npos)
          << command << " --help shows --" << other;
      const auto r = run_cli(command + " --" + other);
      EXPECT_EQ(r.exit_code, 2) << command << " --" << other << ": " << r.output;
      EXPECT_NE(r.output.find("--" + name), std::string::npos) << command << ": " << r.output;
      EXPECT_EQ(r.output.find("not expected"), std::string::npos) << command << ": " << r.output;
    }
  }
  EXPECT_GE(checked, 35u);  // train alone has 18 such options
}

TEST(CommandLine, UnknownOptionsAndBadValuesExit2OnEveryCommand) {
  for (const std::string& command : kCommands) {
    const auto r = run_cli(command + " --no-such-option");
    EXPECT_EQ(r.exit_code, 2) << command << ": " << r.output;
    EXPECT_NE(r.output.find("oanet " + command.substr(0, command.find(' '))), std::string::npos)
        << command << ": " << r.output;
  }
  EXPECT_EQ(run_cli("train --data a --val b --out c --net_channels abc").exit_code, 2);
  EXPECT_EQ(run_cli("train --data a --val b --out c --train-lr 1e-3x").exit_code, 2);
  EXPECT_EQ(run_cli("train --data \"\" --val b --out c").exit_code, 2);
  EXPECT_EQ(run_cli("demo --steps ten").exit_code, 2);
  EXPECT_EQ(run_cli("eval x.h5 --use_mutual").exit_code, 2);
  EXPECT_EQ(run_cli("dump pairs.txt out.h5 --features 7").exit_code, 2);
  EXPECT_EQ(run_cli("bench").exit_code, 2);
  EXPECT_EQ(run_cli("").exit_code, 2);
  EXPECT_EQ(run_cli("no-such-command").exit_code, 2);
  EXPECT_EQ(run_cli("--help").exit_code, 0);
}

}  // namespace
}  // namespace oanet
