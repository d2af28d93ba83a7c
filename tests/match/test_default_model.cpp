// host/match/default_model.h: a given .h5 checkpoint as given, a PyTorch file refused with the
// command that converts it, and without one the shipped model: $OANET_MODEL first (which must be
// a file), else the installed or this source tree's default model (OANET_DEFAULT_MODEL,
// cmake/models.cmake). Which checkpoint a pair runs: the default model, or, where an image has no
// K, a fundamental-mode model shipped next to it (tiny checkpoints written in the test, in a
// folder $OANET_MODEL points into).
#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "host/match/default_model.h"
#include "tests/support/expect_error.h"
#include "tests/support/temp_path.h"
#include "tests/support/tiny_checkpoint.h"

namespace oanet::test {
namespace {

class DefaultModel : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(dir_.str());
    write_tiny_checkpoint(path("essential.h5"));
    ASSERT_EQ(setenv("OANET_MODEL", path("essential.h5").c_str(), 1), 0);
  }
  void TearDown() override { unsetenv("OANET_MODEL"); }
  std::string path(const std::string& name) const { return dir_.str() + "/" + name; }
  TempPath dir_{""};
};

TEST_F(DefaultModel, WithoutAFundamentalModelEveryPairRunsTheDefault) {
  std::ofstream(path("notes.h5")) << "not HDF5";  // passed over
  write_tiny_checkpoint(path("another_essential.h5"));
  const MatchModels models = match_models(std::nullopt);
  EXPECT_EQ(models.primary, path("essential.h5"));
  EXPECT_FALSE(models.fundamental.has_value());
  EXPECT_EQ(model_for_pair(models, false), path("essential.h5"));
  EXPECT_NE(model_choice_reason(models, models.primary, false).find("no fundamental-mode model"),
            std::string::npos);
}

TEST_F(DefaultModel, AFundamentalModelNextToTheDefaultRunsThePairsWithoutK) {
  write_tiny_checkpoint(path("z_fundamental.h5"), 0, -1, -1, true);
  write_tiny_checkpoint(path("y_fundamental.h5"), 0, -1, -1, true);
  const MatchModels models = match_models(std::nullopt);
  ASSERT_TRUE(models.fundamental.has_value());
  EXPECT_EQ(*models.fundamental, path("y_fundamental.h5"));  // the first by name
  EXPECT_EQ(model_for_pair(models, false), path("y_fundamental.h5"));
  EXPECT_EQ(model_for_pair(models, true), path("essential.h5"));  // both K known: the default
  EXPECT_NE(model_choice_reason(models, *models.fundamental, false).find("an image has no K"),
            std::string::npos);
  // A given checkpoint runs every pair.
  const MatchModels given = match_models(path("essential.h5"));
  EXPECT_TRUE(given.given);
  EXPECT_FALSE(given.fundamental.has_value());
  EXPECT_EQ(model_for_pair(given, false), path("essential.h5"));
  EXPECT_EQ(model_choice_reason(given, given.primary, false), "the checkpoint given");
}

// Sets OANET_MODEL for one test, restoring what was there.
class ModelVariable {
 public:
  explicit ModelVariable(const std::string& value) {
    if (const char* old = getenv("OANET_MODEL")) old_ = old;
    setenv("OANET_MODEL", value.c_str(), 1);
  }
  ~ModelVariable() {
    if (old_)
      setenv("OANET_MODEL", old_->c_str(), 1);
    else
      unsetenv("OANET_MODEL");
  }

 private:
  std::optional<std::string> old_;
};

TEST(ResolveCheckpoint, AGivenCheckpointIsUsedAsGiven) {
  EXPECT_EQ(resolve_checkpoint(std::string("run/model.h5")), "run/model.h5");
}

TEST(ResolveCheckpoint, APyTorchFileSaysHowToConvertIt) {
  for (const char* file : {"model.pth", "model.pt", "model.tar"})
    expect_error_naming([&] { resolve_checkpoint(std::string(file)); },
                        {file, "PyTorch file", "tools/import_pytorch_checkpoint.py"});
}

TEST(ResolveCheckpoint, OanetModelNamesTheShippedModel) {
  TempPath model(".h5");
  std::ofstream(model.str()) << "any file";
  {
    const ModelVariable chosen(model.str());
    EXPECT_EQ(resolve_checkpoint(std::nullopt), model.str());
    EXPECT_EQ(resolve_checkpoint(std::string()), model.str());  // empty: not given
  }
  const ModelVariable absent(model.str() + ".absent");
  expect_error_naming([] { resolve_checkpoint(std::nullopt); },
                      {"OANET_MODEL=", ".absent", "is not a file"});
}

TEST(ResolveCheckpoint, WithoutOanetModelTheShippedModelIsAFileThatExists) {
  const ModelVariable unset("");
  const std::string path = resolve_checkpoint(std::nullopt);
  EXPECT_TRUE(std::filesystem::is_regular_file(path)) << path;
  EXPECT_EQ(std::filesystem::path(path).filename(), OANET_DEFAULT_MODEL);
}

}  // namespace
}  // namespace oanet::test
