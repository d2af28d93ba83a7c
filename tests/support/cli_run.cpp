#include "tests/support/cli_run.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>

namespace oanet::test {
namespace {

CliResult run(const std::string& command) {
  CliResult r;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer{};
  while (std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe))
    r.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace

CliResult run_shell(const std::string& command) { return run(command); }

std::string cli_path() { return OANET_CLI_PATH; }

CliResult run_cli(const std::string& arguments) {
  return run(std::string(OANET_CLI_PATH) + " " + arguments + " 2>&1");
}

CliResult run_cli_with_env(const std::string& environment, const std::string& arguments) {
  return run(environment + " " + std::string(OANET_CLI_PATH) + " " + arguments + " 2>&1");
}

CliResult run_cli_stdout(const std::string& arguments) {
  return run(std::string(OANET_CLI_PATH) + " " + arguments);
}

}  // namespace oanet::test
