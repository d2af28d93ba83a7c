// tools/bench_pytorch.py (last two tests) and, issue #12, "Why" 9:
// tools/import_pytorch_checkpoint.py and export_pytorch_checkpoint.py check
// their inputs (tools/pytorch_checkpoint_checks.py): an empty, foreign, partial or missing file,
// a config that does not match the tensors, NaN values. Each is one line on stderr and exit 3,
// no traceback. They printed tracebacks, and a 2-tensor dict or a NaN exported with exit 0.
// Needs python3 with torch and h5py (Debian python3-torch python3-h5py); skipped without, the
// suite does not depend on them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "host/core/checkpoint.h"
#include "host/core/parameters.h"
#include "tests/support/cli_run.h"
#include "tests/support/compare.h"
#include "tests/support/hdf5_craft.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

using ToolRun = test::CliResult;

ToolRun shell(const std::string& command) { return test::run_shell(command + " 2>&1"); }

// The first python3 that has torch and h5py, or "".
std::string python_with_torch() {
  for (const char* python : {"/usr/bin/python3", "python3"})
    if (shell(std::string(python) + " -c 'import torch, h5py'").exit_code == 0) return python;
  return "";
}

const std::string kTools = std::string(OANET_TOOLS_DIR) + "/";

class PytorchTools : public ::testing::Test {
 protected:
  void SetUp() override {
    python_ = python_with_torch();
    if (python_.empty()) GTEST_SKIP() << "no python3 with torch and h5py (python3-torch)";
    Checkpoint c;
    c.config.net_channels = 8;
    c.config.clusters = 4;
    c.config.net_depth = 4;
    const ModelTables tables = build_model_tables(c.config);
    c.state.parameters = test::random_vector<float>(tables.parameters.total_size(), 1);
    c.state.buffers.assign(tables.buffers.total_size(), 1.0f);
    c.adam.m.assign(tables.parameters.total_size(), 0.0f);
    c.adam.v.assign(tables.parameters.total_size(), 0.0f);
    save_checkpoint(checkpoint_, c);
    first_parameter_ = tables.parameters.specs().front().name;
  }
  ToolRun tool(const std::string& script, const std::string& arguments) {
    return shell(python_ + " " + kTools + script + " " + arguments);
  }
  ToolRun python(const std::string& code) {
    return shell(python_ + " -c \"import torch\n" + code + "\"");
  }
  void expect_one_line_error(const ToolRun& r, const std::string& names) {
    EXPECT_EQ(r.exit_code, 3) << r.output;
    EXPECT_EQ(r.output.find("Traceback"), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_NE(r.output.find(names), std::string::npos) << r.output;
  }
  std::string python_, first_parameter_;
  const std::string checkpoint_ = test::TempPath(".h5").str(), pth_ = test::TempPath(".pth").str();
};

TEST_F(PytorchTools, AValidCheckpointRoundTrips) {
  ASSERT_EQ(tool("export_pytorch_checkpoint.py", checkpoint_ + " " + pth_).exit_code, 0);
  const ToolRun r = tool("import_pytorch_checkpoint.py", pth_ + " " + checkpoint_);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(load_checkpoint(checkpoint_).config.net_depth, 4);
}

TEST_F(PytorchTools, ImportRejectsEmptyForeignPartialAndMissingFiles) {
  std::ofstream(pth_).close();
  expect_one_line_error(tool("import_pytorch_checkpoint.py", pth_ + " out.h5"), pth_);
  ASSERT_EQ(python("torch.save([1, 2], '" + pth_ + "')").exit_code, 0);
  expect_one_line_error(tool("import_pytorch_checkpoint.py", pth_ + " out.h5"), "a list");
  ASSERT_EQ(python("torch.save({'weights_init.conv1.weight': torch.zeros(8, 4, 1, 1), "
                   "'weights_init.down1.conv.3.weight': torch.zeros(4, 8, 1, 1)}, '" +
                   pth_ + "')")
                .exit_code,
            0);
  expect_one_line_error(tool("import_pytorch_checkpoint.py", pth_ + " out.h5"), "net_depth");
  expect_one_line_error(tool("import_pytorch_checkpoint.py", "/nonexistent.pth out.h5"),
                        "/nonexistent.pth");
}

TEST_F(PytorchTools, ImportRejectsAMissingTensorAndNaN) {
  ASSERT_EQ(tool("export_pytorch_checkpoint.py", checkpoint_ + " " + pth_).exit_code, 0);
  const std::string load = "c = torch.load('" + pth_ + "')\n";
  const std::string save = "torch.save(c, '" + pth_ + "')";
  ASSERT_EQ(python(load + "c['state_dict']['" + first_parameter_ + "'][0] = float('nan')\n" + save)
                .exit_code,
            0);
  expect_one_line_error(tool("import_pytorch_checkpoint.py", pth_ + " out.h5"),
                        "'" + first_parameter_ + "' element 0");
  ASSERT_EQ(tool("export_pytorch_checkpoint.py", checkpoint_ + " " + pth_).exit_code, 0);
  ASSERT_EQ(python(load + "del c['state_dict']['weights_init.output.bias']\n" + save).exit_code, 0);
  expect_one_line_error(tool("import_pytorch_checkpoint.py", pth_ + " out.h5"), "1 missing");
}

TEST_F(PytorchTools, ExportRejectsAConfigMismatchAndNaN) {
  test::set_int_attribute(checkpoint_, "/config", "net_depth", 8);
  expect_one_line_error(tool("export_pytorch_checkpoint.py", checkpoint_ + " " + pth_),
                        "does not match config");
  SetUp();
  test::set_dataset_element(checkpoint_, "/state_dict/" + first_parameter_, 3, NAN);
  expect_one_line_error(tool("export_pytorch_checkpoint.py", checkpoint_ + " " + pth_),
                        "'" + first_parameter_ + "' element 3");
}

// tools/bench_pytorch.py: the PyTorch model it builds from the project's description reproduces
// the tiny fixture in every group, and it times it beside `oanet bench model --device cpu`.
TEST_F(PytorchTools, BenchPytorchChecksTheFixtureAndTimesBothSides) {
  const std::string fixture = test::fixture_path("tiny_C32_K16_seed2_B2_N200.h5");
  const ToolRun r = tool("bench_pytorch.py", "--fixture " + fixture + " --oanet " + OANET_CLI_PATH +
                                                 " --batches 1 --points 64 --rounds 1 --repeats 1");
  if (r.exit_code == 77) GTEST_SKIP() << "torch does not run on OpenBLAS here:\n" << r.output;
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("torch's BLAS: OpenBLAS"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("BLAS/LAPACK libraries loaded by torch"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("train/grads/weights_iter.0:median"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("FAIL"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("oanet fast"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("forward + backward"), std::string::npos) << r.output;
}

// A fixture whose answer the model does not reproduce stops it before any timing (exit 1).
TEST_F(PytorchTools, BenchPytorchRefusesAFixtureItDoesNotReproduce) {
  const test::TempPath copy(".h5");
  const std::string fixture = copy.str();
  std::filesystem::copy_file(test::fixture_path("tiny_C32_K16_seed2_B2_N200.h5"), fixture);
  test::set_dataset_element(fixture, "/eval/logits_1", 5, 1e3);
  const ToolRun r = tool("bench_pytorch.py", "--fixture " + fixture + " --oanet " + OANET_CLI_PATH +
                                                 " --batches 1 --points 64");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("eval/logits"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("does not reproduce the fixture"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("oanet fast"), std::string::npos) << r.output;
}

// Issue #30: what the tools check before torch or h5py is imported, so that it runs with a bare
// python3. A config whose net_depth is 2^40 made the export take 24 GB; --lr nan and --eps -1
// were written with exit 0; a failed write left a stale .tmp.
class PytorchToolChecks : public ::testing::Test {
 protected:
  void SetUp() override {
    if (shell("python3 -c 'pass'").exit_code != 0) GTEST_SKIP() << "no python3";
  }
  // python3 running |code| inside run_checked, with tools/ importable as |c|.
  static ToolRun checked(const std::string& code) {
    return shell("python3 -c \"import sys; sys.path.insert(0, '" + kTools +
                 "'); import pytorch_checkpoint_checks as c\n" + code + "\"");
  }
  static void expect_one_line(const ToolRun& r, int code, const std::string& names) {
    EXPECT_EQ(r.exit_code, code) << r.output;
    EXPECT_EQ(r.output.find("Traceback"), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_NE(r.output.find(names), std::string::npos) << r.output;
  }
};

TEST_F(PytorchToolChecks, AConfigBeyondTheBuildsLimitsIsRefusedBeforeAnyAllocation) {
  const std::string config =
      "{'net_channels': 8, 'clusters': 4, 'iter_num': 1, "
      "'side_channels': 0, 'net_depth': 2 ** 40}";
  expect_one_line(checked("c.run_checked(lambda: c.check_config(" + config + ", 'x.h5'), 't')"), 3,
                  "x.h5: config net_depth 1099511627776 is more than 4096");
}

TEST_F(PytorchToolChecks, ExportOptionsOutOfRangeAreUsageErrors) {
  const std::string export_tool = "python3 " + kTools + "export_pytorch_checkpoint.py a.h5 b.pth";
  expect_one_line(shell(export_tool + " --lr nan"), 2, "--lr is nan");
  expect_one_line(shell(export_tool + " --lr 0"), 2, "--lr is 0");
  expect_one_line(shell(export_tool + " --eps -1"), 2, "--eps is -1");
  expect_one_line(shell(export_tool + " --betas 0.9 1.5"), 2, "--betas");
}

TEST_F(PytorchToolChecks, AFailedWriteLeavesNoTemporaryAndSaysItIsTheOutput) {
  const test::TempPath out(".pth");
  expect_one_line(
      checked("def write(tmp):\n  open(tmp, 'w').write('half')\n  raise OSError(28, 'No space "
              "left on device')\nc.run_checked(lambda: c.write_atomically('" +
              out.str() + "', write), 't')"),
      3, "cannot write " + out.str());
  EXPECT_FALSE(std::filesystem::exists(out.str() + ".tmp"));
  EXPECT_FALSE(std::filesystem::exists(out.str()));
}

// torch.load through a restricted unpickler: a pickle that names a callable is refused, and never
// runs.
TEST_F(PytorchTools, ImportRefusesAPickleThatRunsCode) {
  const test::TempPath marker(".ran");
  ASSERT_EQ(python("import os\nclass Payload:\n  def __reduce__(self):\n    return (os.system, "
                   "('touch " +
                   marker.str() + "',))\ntorch.save({'state_dict': Payload()}, '" + pth_ + "')")
                .exit_code,
            0);
  std::filesystem::remove(marker.str());
  expect_one_line_error(tool("import_pytorch_checkpoint.py", pth_ + " out.h5"), "refused");
  EXPECT_FALSE(std::filesystem::exists(marker.str())) << "the pickle's code ran";
}

}  // namespace
}  // namespace oanet
