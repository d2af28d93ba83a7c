// Running the `oanet` executable from a test: exit status and everything it printed.
#pragma once
#include <string>

namespace oanet::test {

struct CliResult {
  int exit_code = -1;  // -1 when it did not exit normally
  std::string output;  // stdout and stderr, interleaved
};

// `oanet <arguments>` (the build's executable), run to completion.
CliResult run_cli(const std::string& arguments);

// The same with |output| its stdout alone (what a script parses, e.g. --json), stderr going to
// the test's stderr.
CliResult run_cli_stdout(const std::string& arguments);

// Any shell command line (e.g. `mpirun … oanet …`), with stderr left as the caller redirects it.
CliResult run_shell(const std::string& command);

// The path of the build's `oanet`.
std::string cli_path();

// run_cli with shell variable assignments in front (|environment|: "NAME=value …", may be empty).
CliResult run_cli_with_env(const std::string& environment, const std::string& arguments);

}  // namespace oanet::test
