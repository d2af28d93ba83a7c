// `cmake --install` to a temporary prefix, then examples/ configured and built as a separate
// CMake project against it (find_package(oanet_vk) → oanet_vk::oanet) and run on an image pair
// made here: what a user of the installed library does.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "tests/support/cli_run.h"
#include "tests/support/shipped_models.h"
#include "tests/support/synthetic_views.h"
#include "tests/support/temp_path.h"
#include "tests/support/tiny_checkpoint.h"

namespace oanet::test {
namespace {

namespace fs = std::filesystem;

// |command| through the shell, stdout and stderr together.
CliResult shell(const std::string& command) {
  CliResult r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) r.output.append(buffer, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(InstalledLibrary, TheExampleBuildsAgainstAnInstalledPrefixAndMatches) {
  const TempPath prefix(""), build(""), work("");
  const std::string cmake = OANET_CMAKE_COMMAND;
  CliResult r = shell(cmake + " --install " + OANET_BUILD_DIR + " --prefix " + prefix.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(prefix.str() + "/bin/oanet"));
  EXPECT_TRUE(fs::exists(prefix.str() + "/include/oanet/matcher.h"));
  EXPECT_FALSE(fs::exists(prefix.str() + "/include/host"));  // internal headers stay private
  // Every shipped model in one folder: `oanet match` finds the fundamental one in the default's.
  for (const std::string& model : shipped_model_paths())
    EXPECT_TRUE(fs::is_regular_file(prefix.str() + "/share/oanet-vk/models/" +
                                    fs::path(model).filename().string()))
        << model;
  r = shell(prefix.str() + "/bin/oanet --version");
  EXPECT_EQ(r.exit_code, 0) << r.output;

  r = shell(cmake + " -S " + OANET_SOURCE_DIR + "/examples -B " + build.str() +
            " -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=" + prefix.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = shell(cmake + " --build " + build.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;

  fs::create_directories(work.str());
  const SyntheticViews views = synthetic_views(240, 180);
  ASSERT_TRUE(cv::imwrite(work.str() + "/a.png", views.image0));
  ASSERT_TRUE(cv::imwrite(work.str() + "/b.png", views.image1));
  write_tiny_checkpoint(work.str() + "/model.h5");
  std::ostringstream command;
  command << build.str() << "/match_pair " << work.str() << "/model.h5 " << work.str()
          << "/a.png " << work.str() << "/b.png " << views.fx << " " << views.fy << " "
          << views.cx << " " << views.cy << " cpu";
  r = shell(command.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("inliers on fast CPU network"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace oanet::test
