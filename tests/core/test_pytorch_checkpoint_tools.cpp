// tools/export_pytorch_checkpoint.py then tools/import_pytorch_checkpoint.py: a checkpoint comes
// back bit for bit (weights, BatchNorm statistics and counts, Adam moments and step, global step,
// best_acc) with the mode given to the import. The tools need python3-torch and python3-h5py,
// which the project does not: without them the test skips, saying so.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "host/core/checkpoint.h"
#include "base/error.h"
#include "tests/support/compare.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

const std::string kTools = OANET_TOOLS_DIR;

int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The first interpreter that has torch and h5py: the one on PATH, else Debian's (a PATH python
// of pyenv or a venv does not see the python3-torch package). Empty when there is none. Found
// without importing torch, which alone takes seconds.
std::string python_with_torch() {
  const std::string probe =
      " -c 'import importlib.util as u, sys; "
      "sys.exit(0 if u.find_spec(\"torch\") and u.find_spec(\"h5py\") else 1)' > /dev/null 2>&1";
  for (const std::string python : {"python3", "/usr/bin/python3"})
    if (shell(python + probe) == 0) return python;
  return "";
}

Checkpoint random_checkpoint() {
  Checkpoint c;
  c.config.net_channels = 8;
  c.config.clusters = 4;
  c.config.net_depth = 4;
  c.config.side_channels = 2;  // as the GL3D model: [ratio, mutual]
  const ModelTables tables = build_model_tables(c.config);
  c.state.parameters = test::random_vector<float>(tables.parameters.total_size(), 21);
  c.state.buffers = test::random_vector<float>(tables.buffers.total_size(), 22, 0.1, 2.0);
  c.state.num_batches_tracked = 777;
  c.adam.m = test::random_vector<float>(tables.parameters.total_size(), 23);
  c.adam.v = test::random_vector<float>(tables.parameters.total_size(), 24, 0.0, 1e-3);
  c.adam.step = 777;
  c.global_step = 777;
  c.metadata.numbers["best_acc"] = 0.3125;
  return c;
}

TEST(PytorchCheckpointTools, ExportThenImportIsBitIdentical) {
  const std::string python = python_with_torch();
  if (python.empty())
    GTEST_SKIP() << "python3-torch or python3-h5py is not installed: the conversion tools "
                    "cannot run here (they are optional; apt-get install python3-torch "
                    "python3-h5py)";
  const test::TempPath original("original.h5"), pth("model_best.pth"), back("back.h5");
  const Checkpoint saved = random_checkpoint();
  save_checkpoint(original.str(), saved);
  // One interpreter for both tools: torch is imported once (seconds on a loaded machine).
  const std::string script =
      "import runpy, sys\n"
      "def run(tool, *args):\n"
      "    sys.argv = [tool, *args]\n"
      "    runpy.run_path('" + kTools + "/' + tool, run_name='__main__')\n"
      "run('export_pytorch_checkpoint.py', '" + original.str() + "', '" + pth.str() + "')\n"
      "run('import_pytorch_checkpoint.py', '" + pth.str() + "', '" + back.str() +
      "', '--use_fundamental')\n";
  ASSERT_EQ(shell(python + " -c \"" + script + "\""), 0);

  const Checkpoint loaded = load_checkpoint(back.str());
  EXPECT_TRUE(loaded.config.use_fundamental);
  EXPECT_EQ(loaded.config.net_channels, 8);
  EXPECT_EQ(loaded.config.clusters, 4);
  EXPECT_EQ(loaded.config.net_depth, 4);
  EXPECT_EQ(loaded.config.iter_num, 1);
  EXPECT_EQ(loaded.config.side_channels, 2);
  EXPECT_EQ(loaded.state.parameters, saved.state.parameters);  // float32 ==: bit-identical
  EXPECT_EQ(loaded.state.buffers, saved.state.buffers);
  EXPECT_EQ(loaded.state.num_batches_tracked, saved.state.num_batches_tracked);
  EXPECT_EQ(loaded.adam.m, saved.adam.m);
  EXPECT_EQ(loaded.adam.v, saved.adam.v);
  EXPECT_EQ(loaded.adam.step, saved.adam.step);
  EXPECT_EQ(loaded.global_step, saved.global_step);
  EXPECT_EQ(loaded.metadata.numbers.at("best_acc"), 0.3125);
  // And oanet refuses the .pth itself, naming the tool.
  try {
    load_checkpoint(pth.str());
    ADD_FAILURE() << "a .pth loaded as a checkpoint";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("import_pytorch_checkpoint.py"), std::string::npos);
  }
}

}  // namespace
}  // namespace oanet
