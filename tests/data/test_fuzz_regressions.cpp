// The inputs the fuzz harnesses once crashed or leaked on (fuzz/regressions/,
// docs/reliability.md), replayed through the normal readers: each is an oanet::Error naming the
// file, never a crash or an internal error. (`tools/fuzz.sh --regress` replays them under
// ASan+UBSan, with clang.)
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "base/error.h"
#include "host/core/checkpoint.h"
#include "host/data/dataset.h"
#include "host/data/sift_matching.h"

namespace oanet {
namespace {

const std::filesystem::path kRegressions = OANET_FUZZ_REGRESSIONS_DIR;

// Runs |read| on every file of fuzz/regressions/|harness| and expects an Error naming it. A
// "*_crash.h5" input once crashed libhdf5 inside the library: whether it faults depends on the
// library's heap, which differs from one binary to the next (attribute_exists_crash.h5 faults
// in a small reader and reads in this one), so a read that ends is allowed there; a fault would
// be the child probe's error (host/core/hdf5_probe.h), and this process never faults.
// Hdf5Probe.ALibraryCrashIsAnErrorNamingTheFile holds the probe to a fault.
template <typename Read>
void expect_each_rejected(const std::string& harness, Read read) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kRegressions / harness)) {
    const std::string path = entry.path().string();
    ++files;
    try {
      read(path);
      if (entry.path().stem().string().ends_with("_crash")) continue;
      ADD_FAILURE() << path << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(entry.path().filename().string()), std::string::npos)
          << e.what();
    }
  }
  EXPECT_GT(files, 0) << "no regression inputs in " << (kRegressions / harness);
}

TEST(FuzzRegressions, DumpReaderInputsAreNamedErrors) {
  expect_each_rejected("fuzz_dump_reader", [](const std::string& path) {
    const Dataset data(path);
    for (std::int64_t i = 0; i < data.size(); ++i) data.pair(i);
  });
}

TEST(FuzzRegressions, CheckpointReaderInputsAreNamedErrors) {
  expect_each_rejected("fuzz_checkpoint_reader",
                       [](const std::string& path) { load_checkpoint(path); });
}

// The images of issue #30's probe (truncated, a changed byte, a header of 10^10 pixels), as
// `oanet match` and `oanet dump` read them.
TEST(FuzzRegressions, ImageFileInputsAreNamedErrors) {
  expect_each_rejected("fuzz_image_file",
                       [](const std::string& path) { (void)load_image(path, kDefaultMaxPixels); });
}

}  // namespace
}  // namespace oanet
