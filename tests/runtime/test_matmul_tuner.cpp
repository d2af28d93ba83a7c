// The matmul tuner and its cache (runtime/matmul_tuner.h, runtime/matmul_tuning_cache.h): a cache
// is written; a second call reuses it without timing anything; a corrupt file, an entry with a
// foreign key and a choice beyond the device's limits are each ignored with a warning and re-tuned;
// a forced re-tune overwrites; other devices' entries survive; the folder follows the environment.
// The cooperative decision (half mode's forward products) is timed on the A·B shapes and cached
// with the choice; a cached kind the device cannot run, or does not know, is ignored and re-tuned.
// Tiny shapes and two candidates keep each test to a few seconds.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "runtime/matmul_tuner.h"
#include "runtime/matmul_tuning_cache.h"
#include "tests/support/vulkan_test_context.h"

namespace oanet::test {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_text(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

// Sets an environment variable for the scope, restoring the old value.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = getenv(name)) old_ = old;
    if (value)
      setenv(name, value, 1);
    else
      unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_)
      setenv(name_, old_->c_str(), 1);
    else
      unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

class MatmulTuner : public VulkanTest {
 protected:
  void SetUp() override {
    VulkanTest::SetUp();
    folder_ = fs::temp_directory_path() /
              ("oanet_tuner_" + std::to_string(getpid()) + "_" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(folder_);
    options_.shapes = {rt::matmul_op(16, 24, 32, false, false), rt::matmul_op(16, 24, 32, true, false),
                       rt::matmul_op(16, 32, 24, false, true)};
    options_.candidates = {{8, 1, 4, 4, 0}, {16, 16, 2, 2, 8}};
    options_.repeats = 2;
    options_.budget_seconds = 1e9;  // every round, however loaded the machine
    options_.cache_path = path().string();
  }
  void TearDown() override {
    fs::remove_all(folder_);
    VulkanTest::TearDown();
  }
  fs::path path() const { return folder_ / "matmul_tuning.json"; }
  Json cache() const { return Json::parse(read_text(path())); }
  Json& entry(Json& file) const { return file["devices"].at(0); }

  // Tunes (or reads the cache), returning the tuning and what went to stderr.
  rt::MatmulTuning tune(std::string* warnings = nullptr) {
    ::testing::internal::CaptureStderr();
    rt::MatmulTuning t = rt::tuned_matmul_config(ctx(), options_);
    const std::string err = ::testing::internal::GetCapturedStderr();
    if (warnings) *warnings = err;
    return t;
  }

  // Tunes, rewrites the cached choice's cooperative kind as |kind|, and tunes again.
  rt::MatmulTuning retune_with_cooperative(const std::string& kind, std::string& warnings) {
    tune();
    Json file = cache();
    entry(file)["choice"]["overall"]["cooperative"] = kind;
    write_text(path(), file.dump());
    return tune(&warnings);
  }

  fs::path folder_;
  rt::MatmulTuningOptions options_;
};

TEST_F(MatmulTuner, WritesTheCacheThenReusesItWithoutTiming) {
  const rt::MatmulTuning first = tune();
  EXPECT_FALSE(first.from_cache);
  // Two rounds of every candidate on every shape, and where the device has cooperative-matrix
  // fragments, of the tiles and the kernel on the one A·B shape in half form.
  const std::size_t cooperative_runs = first.float16_products.empty() ? 0 : 2;
  EXPECT_EQ(first.timed_runs,
            2u * (options_.shapes.size() * options_.candidates.size() + cooperative_runs));
  ASSERT_TRUE(fs::exists(path()));
  Json file = cache();
  EXPECT_EQ(entry(file)["key"]["driver_name"], ctx().device().driver_name);
  EXPECT_EQ(entry(file)["candidates"].size(), 2u);
  EXPECT_EQ(entry(file)["candidates"][0]["gflops"].size(), 3u);
  EXPECT_GT(entry(file)["candidates"][0]["gflops"][0].get<double>(), 0.0);

  std::string warnings;
  const rt::MatmulTuning second = tune(&warnings);
  EXPECT_TRUE(second.from_cache);
  EXPECT_EQ(second.timed_runs, 0u);
  EXPECT_EQ(warnings, "");
  EXPECT_EQ(second.overall.describe(), first.overall.describe());
  for (const rt::MatmulOp& op : options_.shapes)
    EXPECT_EQ(second.config_for(op).describe(), first.config_for(op).describe());
}

TEST_F(MatmulTuner, CorruptFileIsIgnoredWithAWarningAndRetuned) {
  write_text(path(), "{\"format\": 1, \"devices\": [");
  std::string warnings;
  const rt::MatmulTuning t = tune(&warnings);
  EXPECT_NE(warnings.find("ignoring the matmul tuning cache"), std::string::npos) << warnings;
  EXPECT_NE(warnings.find("not valid JSON"), std::string::npos) << warnings;
  EXPECT_EQ(std::count(warnings.begin(), warnings.end(), '\n'), 1) << warnings;
  EXPECT_FALSE(t.from_cache);
  EXPECT_GT(t.timed_runs, 0u);
  EXPECT_NO_THROW(cache());  // rewritten whole
}

TEST_F(MatmulTuner, ForeignKeyIsIgnoredWithAWarningAndRetuned) {
  tune();
  Json file = cache();
  entry(file)["key"]["kernel_version"] = "0123456789abcdef";  // other kernels than this build's
  write_text(path(), file.dump());
  std::string warnings;
  const rt::MatmulTuning t = tune(&warnings);
  EXPECT_NE(warnings.find("kernels 0123456789abcdef"), std::string::npos) << warnings;
  EXPECT_GT(t.timed_runs, 0u);
  Json rewritten = cache();
  EXPECT_EQ(rewritten["devices"].size(), 1u);  // this device's entry replaced, not added
  EXPECT_EQ(entry(rewritten)["key"]["kernel_version"],
            rt::matmul_tuning_key(ctx().device()).kernel_version);
}

TEST_F(MatmulTuner, ChoiceBeyondTheDeviceLimitsIsIgnoredAndRetuned) {
  tune();
  Json file = cache();
  entry(file)["choice"]["overall"]["wg_x"] = ctx().device().max_workgroup_invocations + 1;
  write_text(path(), file.dump());
  std::string warnings;
  const rt::MatmulTuning t = tune(&warnings);
  EXPECT_NE(warnings.find("exceeds the workgroup limits"), std::string::npos) << warnings;
  EXPECT_GT(t.timed_runs, 0u);
  EXPECT_NO_THROW(rt::check_matmul_config(t.overall, ctx().device()));
}

TEST_F(MatmulTuner, ForcedRetuneOverwritesTheCache) {
  tune();
  options_.force = true;
  options_.candidates = {{8, 1, 8, 4, 0}};
  const rt::MatmulTuning t = tune();
  EXPECT_FALSE(t.from_cache);
  EXPECT_GT(t.timed_runs, 0u);
  Json file = cache();
  ASSERT_EQ(entry(file)["candidates"].size(), 1u);
  EXPECT_EQ(entry(file)["candidates"][0]["config"]["tm"], 8);
  rt::MatmulConfig forced{8, 1, 8, 4, 0};
  forced.cooperative = t.overall.cooperative;  // timed apart (tune_cooperative)
  EXPECT_EQ(t.overall, forced);
}

TEST_F(MatmulTuner, OtherDevicesEntriesSurviveARewrite) {
  tune();
  Json file = cache();
  Json other = entry(file);
  other["key"]["vendor_id"] = 0x10de;
  other["device_name"] = "another device";
  file["devices"].push_back(other);
  write_text(path(), file.dump());
  options_.force = true;
  tune();
  const Json rewritten = cache();
  ASSERT_EQ(rewritten["devices"].size(), 2u);
  EXPECT_EQ(rewritten["devices"][0]["device_name"], "another device");
}

// tune_cooperative with the emulated kernel (the VK_NV one where the device has it, as tune_matmul
// does): both configurations timed on the one A·B shape in half form, the kind chosen only when
// it is more than 10% faster, and the timings and the choice read back from the cache as written.
TEST_F(MatmulTuner, CooperativeDecisionIsTimedAndCached) {
  rt::MatmulTuning t = tune();
  EXPECT_EQ(t.float16_products.empty(), !ctx().device().supports_cooperative_matrix());
  rt::tune_cooperative(ctx(), t, rt::Cooperative::kEmulated, 2, 1e9);
  ASSERT_EQ(t.float16_products.size(), 2u);
  EXPECT_EQ(t.float16_products[0].config.cooperative, rt::Cooperative::kNone);
  EXPECT_EQ(t.float16_products[1].config.cooperative, rt::Cooperative::kEmulated);
  for (const rt::MatmulCandidateTiming& timing : t.float16_products) {
    ASSERT_EQ(timing.gflops.size(), 1u);  // one of the three shapes is A·B
    EXPECT_GT(timing.gflops[0], 0.0);
  }
  const bool faster = t.float16_products[1].gflops[0] > 1.1 * t.float16_products[0].gflops[0];
  EXPECT_EQ(t.overall.cooperative, faster ? rt::Cooperative::kEmulated : rt::Cooperative::kNone);
  std::printf("half forward %.3g GFLOP/s on the tiles, %.3g emulated cooperative\n",
              t.float16_products[0].gflops[0], t.float16_products[1].gflops[0]);

  t.overall.cooperative = rt::Cooperative::kEmulated;  // the stored kind, whichever won
  rt::write_matmul_tuning(path().string(), ctx().device(), t);
  const std::optional<rt::MatmulTuning> read =
      rt::read_matmul_tuning(path().string(), ctx().device());
  ASSERT_TRUE(read);
  EXPECT_EQ(read->overall, t.overall);
  ASSERT_EQ(read->float16_products.size(), 2u);
  EXPECT_EQ(read->float16_products[1].config, t.float16_products[1].config);
  EXPECT_EQ(read->float16_products[1].gflops, t.float16_products[1].gflops);
}

TEST_F(MatmulTuner, CooperativeKindTheDeviceCannotRunIsIgnoredAndRetuned) {
  if (ctx().device().supports_cooperative_matrix())
    GTEST_SKIP() << ctx().device().name << " has VK_NV_cooperative_matrix";
  std::string warnings;
  const rt::MatmulTuning t = retune_with_cooperative("nvidia", warnings);
  EXPECT_NE(warnings.find("VK_NV_cooperative_matrix"), std::string::npos) << warnings;
  EXPECT_GT(t.timed_runs, 0u);
  EXPECT_EQ(t.overall.cooperative, rt::Cooperative::kNone);
}

TEST_F(MatmulTuner, UnknownCooperativeKindIsAMalformedEntry) {
  std::string warnings;
  const rt::MatmulTuning t = retune_with_cooperative("tensor cores", warnings);
  EXPECT_NE(warnings.find("malformed entry"), std::string::npos) << warnings;
  EXPECT_GT(t.timed_runs, 0u);
}

// The cache is untrusted input: each edit below once crashed, hung or stopped every Vulkan command
// (a tile of -16 read as 4294967280 made lavapipe allocate 32 GB; 4096 compiled for minutes; a
// string format threw nlohmann's type_error; a FIFO blocked; a link to /dev/zero grew to the OOM
// killer). Each is now one warning and a re-tune, and the rewrite leaves a regular file.
class UntrustedTuningCache : public MatmulTuner {
 protected:
  // Tunes, applies |edit| to the cache's JSON, and tunes again, returning the warnings.
  std::string retune_after_edit(const std::function<void(Json&)>& edit) {
    tune();
    Json file = cache();
    edit(file);
    write_text(path(), file.dump());
    return retune();
  }
  // Tunes with whatever is at path() now, expecting a re-tune that leaves a regular file.
  std::string retune() {
    std::string warnings;
    const rt::MatmulTuning t = tune(&warnings);
    EXPECT_FALSE(t.from_cache);
    EXPECT_GT(t.timed_runs, 0u);
    EXPECT_NO_THROW(rt::check_matmul_config(t.overall, ctx().device()));
    EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(path())));
    EXPECT_NO_THROW(cache());
    EXPECT_EQ(std::count(warnings.begin(), warnings.end(), '\n'), 1) << warnings;
    return warnings;
  }
};

TEST_F(UntrustedTuningCache, NegativeTileIsAMalformedEntry) {
  const std::string warnings =
      retune_after_edit([&](Json& file) { entry(file)["choice"]["overall"]["tm"] = -16; });
  EXPECT_NE(warnings.find("'tm' is -16, not a 32-bit count"), std::string::npos) << warnings;
}

TEST_F(UntrustedTuningCache, TileBeyondTheKernelIsIgnored) {
  for (const char* side : {"tm", "tn"}) {
    const std::string warnings =
        retune_after_edit([&](Json& file) { entry(file)["choice"]["overall"][side] = 4096; });
    EXPECT_NE(warnings.find("at most 32 outputs per side"), std::string::npos) << warnings;
  }
}

TEST_F(UntrustedTuningCache, NegativeRateIsAMalformedEntry) {
  const std::string warnings =
      retune_after_edit([&](Json& file) { entry(file)["candidates"][0]["gflops"][0] = -1.0; });
  EXPECT_NE(warnings.find("malformed entry"), std::string::npos) << warnings;
}

TEST_F(UntrustedTuningCache, UnknownFormatIsIgnored) {
  const std::string warnings = retune_after_edit([&](Json& file) { file["format"] = "other"; });
  EXPECT_NE(warnings.find("not a format-4 matmul tuning cache"), std::string::npos) << warnings;
}

// Format 3 named the timings of the float16 products half_forward: such a file is re-tuned.
TEST_F(UntrustedTuningCache, FormatThreeIsIgnored) {
  const std::string warnings = retune_after_edit([&](Json& file) {
    file["format"] = 3;
    Json& e = entry(file);
    e["half_forward"] = e["float16_products"];
    e.erase("float16_products");
  });
  EXPECT_NE(warnings.find("not a format-4 matmul tuning cache"), std::string::npos) << warnings;
}

TEST_F(UntrustedTuningCache, LinkToDevZeroIsRefusedUnread) {
  if (!fs::exists("/dev/zero")) GTEST_SKIP() << "no /dev/zero";
  fs::create_directories(folder_);
  fs::create_symlink("/dev/zero", path());
  EXPECT_NE(retune().find("not a regular file"), std::string::npos);
}

TEST_F(UntrustedTuningCache, FifoIsRefusedWithoutBlocking) {
  fs::create_directories(folder_);
  ASSERT_EQ(mkfifo(path().c_str(), 0600), 0);
  EXPECT_NE(retune().find("not a regular file"), std::string::npos);
}

TEST_F(UntrustedTuningCache, OversizedFileIsRefusedUnread) {
  write_text(path(), std::string(2 << 20, ' '));
  EXPECT_NE(retune().find("more than a cache holds"), std::string::npos);
}

TEST(MatmulTuningCache, FolderFollowsTheEnvironment) {
  {
    ScopedEnv cache("OANET_CACHE_DIR", "/tmp/oanet-override");
    EXPECT_EQ(rt::matmul_tuning_cache_path(), "/tmp/oanet-override/matmul_tuning.json");
  }
  ScopedEnv no_override("OANET_CACHE_DIR", nullptr);
  {
    ScopedEnv xdg("XDG_CACHE_HOME", "/tmp/xdg");
    EXPECT_EQ(rt::matmul_tuning_cache_path(), "/tmp/xdg/oanet-vk/matmul_tuning.json");
  }
  ScopedEnv no_xdg("XDG_CACHE_HOME", nullptr);
  ScopedEnv home("HOME", "/home/someone");
  EXPECT_EQ(rt::matmul_tuning_cache_path(), "/home/someone/.cache/oanet-vk/matmul_tuning.json");
}

}  // namespace
}  // namespace oanet::test
