// HDF5 files before libhdf5 parses them (host/core/hdf5_checksum.h, host/core/hdf5_probe.h): a
// file oanet-vk writes carries a checksum in its user block, still opens as HDF5, and any changed
// or missing byte is an error naming it before the library reads it; a file without a checksum
// is read in a child process first, so that a crash of libhdf5 1.10.8 on a one-byte change
// (fuzz/regressions/fuzz_checkpoint_reader/attribute_name_crash.h5) is an error naming the file,
// not a SIGSEGV of the process; a file that is not a regular file is refused without blocking.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "host/core/checkpoint.h"
#include "host/core/hdf5_checksum.h"
#include "host/core/hdf5_file.h"
#include "host/core/hdf5_probe.h"
#include "host/core/parameters.h"
#include "tests/support/compare.h"
#include "tests/support/expect_error.h"
#include "tests/support/file_bytes.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

namespace fs = std::filesystem;
using test::expect_error_naming;

const fs::path kCrash =
    fs::path(OANET_FUZZ_REGRESSIONS_DIR) / "fuzz_checkpoint_reader" / "attribute_name_crash.h5";

// A small checkpoint with a metadata number (use_ratio 1).
void write_small_checkpoint(const std::string& path) {
  Checkpoint c;
  c.config.net_channels = 8;
  c.config.clusters = 4;
  c.config.net_depth = 4;
  const ModelTables tables = build_model_tables(c.config);
  c.state.parameters = test::random_vector<float>(tables.parameters.total_size(), 1);
  c.state.buffers.assign(tables.buffers.total_size(), 1.0f);
  c.adam.m.assign(tables.parameters.total_size(), 0.0f);
  c.adam.v.assign(tables.parameters.total_size(), 0.0f);
  c.metadata.numbers["use_ratio"] = 1;
  save_checkpoint(path, c);
}

class Hdf5Integrity : public ::testing::Test {
 protected:
  void SetUp() override { write_small_checkpoint(path_); }
  test::TempPath file_{".h5"};
  const std::string path_ = file_.str();
};

TEST_F(Hdf5Integrity, WrittenFilesCarryAChecksumAndStillOpenAsHdf5) {
  const std::string bytes = test::file_bytes(path_);
  ASSERT_GT(bytes.size(), kChecksumBlockBytes);
  EXPECT_EQ(bytes.rfind("oanet-vk checksum 1\ncrc32 ", 0), 0u) << bytes.substr(0, 64);
  EXPECT_GT(H5Fis_hdf5(path_.c_str()), 0);  // what h5py and the published code open
  EXPECT_TRUE(verify_checksum(path_));
  EXPECT_EQ(load_checkpoint(path_).metadata.numbers.at("use_ratio"), 1);
}

// Bytes in the superblock, the metadata and the weights: each a named error before parsing.
TEST_F(Hdf5Integrity, AChangedByteIsNamedBeforeTheLibraryParses) {
  const std::string good = test::file_bytes(path_);
  for (const std::size_t at : {kChecksumBlockBytes + 9, good.size() / 2, good.size() - 3}) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x20);
    test::write_bytes(path_, bad);
    expect_error_naming([&] { load_checkpoint(path_); },
                        {path_, "differs from the checksum", "a byte changed", "restore it"});
  }
}

TEST_F(Hdf5Integrity, ATruncatedFileIsNamedBeforeTheLibraryParses) {
  const std::string good = test::file_bytes(path_);
  test::write_bytes(path_, good.substr(0, good.size() - 100));
  expect_error_naming([&] { load_checkpoint(path_); }, {path_, "truncated or extended"});
}

// The library's own errors on a foreign file stay the readers' precise messages.
TEST_F(Hdf5Integrity, FilesWithoutAChecksumAreStillRead) {
  std::string bytes = test::file_bytes(path_);
  std::fill(bytes.begin(), bytes.begin() + kChecksumBlockBytes, '\0');  // as another tool writes
  test::write_bytes(path_, bytes);
  EXPECT_FALSE(verify_checksum(path_));
  EXPECT_EQ(load_checkpoint(path_).metadata.numbers.at("use_ratio"), 1);
  const Hdf5File parity(std::string(OANET_TEST_FIXTURES_DIR) + "/tiny_C32_K16_seed2_B2_N200.h5",
                        Hdf5File::Mode::kRead);
  EXPECT_TRUE(parity.exists("/config"));
}

// One byte of a checkpoint without a checksum (0x00 -> 0x13 at offset 76661, in an attribute
// message of /metadata/numbers), found by a mutation loop: libhdf5 1.10.8 crashes in
// H5Aget_name_by_idx (Hdf5File::attribute_names <- read_metadata). The crash stays in the child.
TEST(Hdf5Probe, ALibraryCrashIsAnErrorNamingTheFile) {
  ASSERT_TRUE(fs::exists(kCrash)) << kCrash;
  EXPECT_FALSE(has_checksum(kCrash.string()));
  expect_error_naming(
      [&] { load_checkpoint(kCrash.string()); },
      {kCrash.string(), "the HDF5 library crashed reading it", "signal 11", "restore it"});
}

// The child's own outcomes: a crash or a hang is an error naming the file; an oanet::Error (the
// read here throws it again) or any exception is not.
TEST(Hdf5Probe, OnlyASignalInTheChildIsACrash) {
  expect_error_naming([] { read_in_child("f.h5", [] { std::raise(SIGSEGV); }); },
                      {"'f.h5'", "crashed", "signal 11"});
  expect_error_naming([] { read_in_child("f.h5", [] { std::abort(); }); }, {"signal 6"});
  EXPECT_NO_THROW(read_in_child("f.h5", [] { throw Error("bad value"); }));
  EXPECT_NO_THROW(read_in_child("f.h5", [] { throw std::bad_alloc(); }));
  EXPECT_NO_THROW(read_in_child("f.h5", [] {}));
}

TEST(Hdf5Probe, NonRegularFilesAreRefusedWithoutBlocking) {
  const test::TempPath fifo{".h5"};
  ASSERT_EQ(::mkfifo(fifo.str().c_str(), 0600), 0);
  expect_error_naming([&] { load_checkpoint(fifo.str()); }, {fifo.str(), "not a regular file"});
  expect_error_naming([&] { load_checkpoint("/dev/zero"); }, {"/dev/zero", "not a regular file"});
  const test::TempPath folder{""};
  fs::create_directories(folder.str());
  expect_error_naming([&] { load_checkpoint(folder.str()); }, {folder.str(), "not a regular file"});
}

// An in-place change through Hdf5File keeps the checksum valid.
TEST_F(Hdf5Integrity, ChangingAFileInPlaceUpdatesItsChecksum) {
  {
    Hdf5File file(path_, Hdf5File::Mode::kReadWrite);
    file.write_attribute("/metadata/numbers", "use_ratio", 2.0);
  }
  EXPECT_TRUE(verify_checksum(path_));
  EXPECT_EQ(load_checkpoint(path_).metadata.numbers.at("use_ratio"), 2);
}

}  // namespace
}  // namespace oanet
