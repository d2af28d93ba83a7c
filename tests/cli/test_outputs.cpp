// Outputs of the commands (base/atomic_file.h, host/core/distinct_outputs.h): an output that
// is one of the command's inputs is refused before any work (exit code 3, both named, the input
// unchanged), and --json to a link to a pipe, as /dev/stdout is, writes into the pipe. The link is
// the test's own (to /proc/self/fd/1): a regression replaces it rather than the system's
// /dev/stdout.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "host/data/synthetic_pairs.h"
#include "tests/support/cli_run.h"
#include "tests/support/compare.h"
#include "tests/support/synthetic_views.h"
#include "tests/support/temp_path.h"
#include "tests/support/tiny_checkpoint.h"

namespace oanet::test {
namespace {

namespace fs = std::filesystem;

std::string contents_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A folder with a synthetic data set, a tiny checkpoint and two synthetic views.
class OutputsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_.str());
    SynthOptions synth;
    synth.pairs = 2;
    synth.points = 60;
    synth.min_points = 40;
    write_synthetic_dataset(synth, path("d.h5"), {});
    write_tiny_checkpoint(path("model.h5"));
    const SyntheticViews views = synthetic_views(240, 180);
    ASSERT_TRUE(cv::imwrite(path("a.png"), views.image0));
    ASSERT_TRUE(cv::imwrite(path("b.png"), views.image1));
    std::ostringstream k;
    k << views.fx << "," << views.fy << "," << views.cx << "," << views.cy;
    match_ = "match " + path("a.png") + " " + path("b.png") + " --checkpoint " + path("model.h5") +
             " --features 300 --device cpu --K0 " + k.str();
  }
  std::string path(const std::string& name) const { return dir_.str() + "/" + name; }
  // Runs |arguments|, expecting exit code 3 naming |parts|, with |input| unchanged.
  void expect_refused(const std::string& arguments, const std::string& input,
                      std::initializer_list<std::string> parts) {
    const std::string before = contents_of(input);
    const CliResult r = run_cli(arguments);
    EXPECT_EQ(r.exit_code, 3) << r.output;
    for (const std::string& p : parts)
      EXPECT_NE(r.output.find(p), std::string::npos) << "lacks '" << p << "':\n" << r.output;
    EXPECT_EQ(contents_of(input), before) << input << " was changed";
  }

  TempPath dir_{""};
  std::string match_;
};

TEST_F(OutputsCli, EvalRefusesToSavePredictionsOverItsData) {
  expect_refused("eval " + path("d.h5") + " --device cpu --checkpoint " + path("model.h5") +
                     " --save-predictions " + path("d.h5"),
                 path("d.h5"), {"--save-predictions", "the same file as DATA", path("d.h5")});
}

TEST_F(OutputsCli, EvalRefusesToWriteOverItsCheckpointUnderAnotherName) {
  fs::create_directories(path("sub"));
  const std::string other_spelling = path("sub/../model.h5");
  expect_refused("eval " + path("d.h5") + " --device cpu --checkpoint " + path("model.h5") +
                     " --json " + other_spelling,
                 path("model.h5"), {"--json", other_spelling, "the checkpoint"});
}

TEST_F(OutputsCli, MatchRefusesToWriteOverAnImage) {
  expect_refused(match_ + " --json " + path("a.png"), path("a.png"), {"--json", "IMG0"});
  expect_refused(match_ + " --draw " + path("b.png"), path("b.png"), {"--draw", "IMG1"});
}

TEST_F(OutputsCli, DumpRefusesToWriteOverItsPairsFile) {
  std::ofstream(path("pairs.txt")) << "a.png b.png 0 0\n";
  expect_refused("dump " + path("pairs.txt") + " " + path("pairs.txt"), path("pairs.txt"),
                 {"OUTPUT", "the same file as PAIRS"});
}

TEST_F(OutputsCli, DumpColmapRefusesOutputsThatAreOneFileOrTheModel) {
  fs::copy(fixture_path("colmap_castle_p19"), path("sparse"));
  const std::string dump = "dump --colmap " + path("sparse") + " --images " + dir_.str() + " ";
  expect_refused(dump + path("out.txt") + " --pairs-out " + path("sub/../out.txt"),
                 path("sparse/cameras.txt"), {"OUTPUT", "--pairs-out", "are one file"});
  expect_refused(dump + path("d.h5") + " --pairs-out " + path("sparse/images.txt"),
                 path("sparse/images.txt"), {"--pairs-out", "the same file as --colmap"});
}

TEST_F(OutputsCli, MatchPairsRefusesToWriteItsSummaryOverThePairsFile) {
  fs::create_directories(path("out"));
  std::ofstream(path("out/summary.json")) << "a.png b.png\n";
  expect_refused("match --pairs " + path("out/summary.json") + " --images " + dir_.str() +
                     " --out " + path("out") + " --checkpoint " + path("model.h5") +
                     " --device cpu",
                 path("out/summary.json"), {"summary", "the same file as --pairs"});
}

TEST_F(OutputsCli, ColmapVerifyRefusesADatabaseThatIsNotAFile) {
  ASSERT_EQ(::mkfifo(path("db").c_str(), 0600), 0);
  const CliResult r = run_cli("colmap-verify --database " + path("db") + " --device cpu");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("is not a file"), std::string::npos) << r.output;
}

TEST_F(OutputsCli, MatchJsonToALinkToStdoutGoesIntoThePipe) {
  fs::create_symlink("/proc/self/fd/1", path("stdout"));
  const CliResult r = run_cli_stdout(match_ + " --json " + path("stdout"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"keypoints0\""), std::string::npos) << r.output;
  EXPECT_TRUE(fs::is_symlink(path("stdout")));
}

}  // namespace
}  // namespace oanet::test
