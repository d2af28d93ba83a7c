// The progress bar shared by the long-running commands (tools/cli/progress.h).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "tools/cli/progress.h"

namespace oanet::cli {
namespace {

TEST(ProgressBar, FormatShowsBarCountRateEtaAndStatus) {
  EXPECT_EQ(ProgressBar::format("train", 12, 100, 4.0, "it", "loss=0.31", 10),
            "train [#.........] 12/100 3.0 it/s ETA 0:29 loss=0.31");
  EXPECT_EQ(ProgressBar::format("dump", 5, 5, 125.0, "pairs", "", 4),
            "dump [####] 5/5 0.0 pairs/s in 2:05");
  EXPECT_EQ(ProgressBar::format("eval", 3, 0, 1.5, "it", "", 4), "eval 3 2.0 it/s");  // no total
  EXPECT_EQ(ProgressBar::format("x", 1, 10000, 1.0, "it", "", 4),
            "x [....] 1/10000 1.0 it/s ETA 2:46:39");
}

// Not a terminal (a file): nothing until finish(), then exactly one line.
TEST(ProgressBar, NonTerminalOutputGetsOnlyTheFinalLine) {
  std::FILE* out = std::tmpfile();
  ASSERT_NE(out, nullptr);
  {
    ProgressBar bar("synth", 3, "pairs", out);
    bar.update(1);
    bar.update(2);
    EXPECT_EQ(std::ftell(out), 0L);
    bar.update(3, "done");
    bar.finish("ok");
  }
  std::rewind(out);
  char buffer[256] = {};
  const std::size_t n = std::fread(buffer, 1, sizeof buffer - 1, out);
  std::fclose(out);
  const std::string text(buffer, n);
  EXPECT_EQ(text.find('\r'), std::string::npos);
  EXPECT_EQ(text.find('\n'), text.size() - 1) << text;  // one line
  EXPECT_EQ(text.rfind("synth [", 0), 0u) << text;
  EXPECT_NE(text.find("3/3"), std::string::npos) << text;
  EXPECT_NE(text.find(" ok\n"), std::string::npos) << text;
}

}  // namespace
}  // namespace oanet::cli
