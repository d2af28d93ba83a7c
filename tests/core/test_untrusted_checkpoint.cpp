// Issue #12, "Why" 2 and 5: a checkpoint is untrusted input. Array-valued attributes (they
// overflowed a one-element buffer), config values that are not exact integers in range, and
// non-finite or impossible tensors are oanet::Errors naming the file and the attribute or tensor.
// The bad files are crafted here with the HDF5 C API (tests/support/hdf5_craft.h).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "host/core/checkpoint.h"
#include "host/core/parameters.h"
#include "tests/support/compare.h"
#include "tests/support/expect_error.h"
#include "tests/support/hdf5_craft.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

using test::expect_error_naming;

Checkpoint small_checkpoint() {
  Checkpoint c;
  c.config.net_channels = 8;
  c.config.clusters = 4;
  c.config.net_depth = 4;
  c.config.iter_num = 1;
  const ModelTables tables = build_model_tables(c.config);
  c.state.parameters = test::random_vector<float>(tables.parameters.total_size(), 1);
  c.state.buffers.assign(tables.buffers.total_size(), 1.0f);  // means and variances of 1
  c.state.num_batches_tracked = 3;
  c.adam.m = test::random_vector<float>(tables.parameters.total_size(), 2);
  c.adam.v.assign(tables.parameters.total_size(), 1e-4f);
  c.adam.step = 3;
  c.global_step = 3;
  c.metadata.numbers["best_acc"] = 0.25;
  c.metadata.text["source"] = "unit test";
  return c;
}

class UntrustedCheckpoint : public ::testing::Test {
 protected:
  void SetUp() override { save_checkpoint(path_, small_checkpoint()); }
  void expect_rejected(std::initializer_list<std::string> parts) {
    expect_error_naming([&] { load_checkpoint(path_); }, parts);
  }
  test::TempPath file_{".h5"};
  const std::string path_ = file_.str();
};

// The first element is a value the reader accepts: an overflow, not the value, is what failed.
TEST_F(UntrustedCheckpoint, ArrayValuedNumericAttributesAreRejected) {
  for (const auto& [object, name] : std::vector<std::pair<std::string, std::string>>{
           {"/", "global_step"}, {"/", "format_version"}, {"/metadata/numbers", "best_acc"},
           {"/config", "net_channels"}, {"/optimizer", "step"}}) {
    SetUp();
    test::set_array_attribute(path_, object, name, std::vector<double>(4096, 1.0));
    expect_rejected({path_, "'" + name + "'", "4096 elements"});
  }
}

TEST_F(UntrustedCheckpoint, ArrayValuedStringAttributesAreRejected) {
  test::set_string_array_attribute(path_, "/metadata/text", "source",
                                   std::vector<std::string>(512, "unit test"));
  expect_rejected({path_, "'source'", "512 elements"});
  SetUp();
  test::set_string_array_attribute(path_, "/", "format",
                                   std::vector<std::string>(64, "oanet-vk checkpoint"));
  expect_rejected({path_, "'format'", "64 elements"});
}

TEST_F(UntrustedCheckpoint, ConfigIntegersMustBeExactAndInRange) {
  test::set_int_attribute(path_, "/config", "net_channels", (std::int64_t{1} << 32) + 8);
  expect_rejected({path_, "net_channels", "4294967304"});
  SetUp();
  test::set_double_attribute(path_, "/config", "net_channels", 8.7);
  expect_rejected({path_, "net_channels", "8.7", "not an integer"});
  SetUp();
  test::set_double_attribute(path_, "/config", "clusters", NAN);
  expect_rejected({path_, "clusters", "not an integer"});
  SetUp();
  test::set_string_attribute(path_, "/config", "iter_num", "1");
  expect_rejected({path_, "iter_num", "not a number"});
}

TEST_F(UntrustedCheckpoint, NegativeStepsAreRejected) {
  test::set_int_attribute(path_, "/", "global_step", -5);
  expect_rejected({path_, "global_step", "-5"});
  SetUp();
  test::set_int_attribute(path_, "/optimizer", "step", -1);
  expect_rejected({path_, "step", "-1"});
  SetUp();
  const ModelTables tables = build_model_tables(small_checkpoint().config);
  const std::string bn = tables.buffers.specs().front().name;  // <bn>.running_mean
  const std::string tracked = bn.substr(0, bn.rfind('.')) + ".num_batches_tracked";
  Hdf5File file(path_, Hdf5File::Mode::kReadWrite);
  const std::int64_t minus_one = -1;
  for (const TensorSpec& spec : tables.buffers.specs()) {
    if (spec.role != TensorRole::kRunningMean) continue;
    const std::string name = spec.name.substr(0, spec.name.rfind('.')) + ".num_batches_tracked";
    file.write<std::int64_t>("/state_dict/" + name, &minus_one, {});
  }
  file.close();
  expect_rejected({path_, tracked, "-1"});
}

// Issue #30: 2.5 was read as 2 (HDF5's conversion to int64 truncates).
TEST_F(UntrustedCheckpoint, ABatchCountThatIsNoIntegerIsRejected) {
  const ModelTables tables = build_model_tables(small_checkpoint().config);
  const std::string bn = tables.buffers.specs().front().name;  // <bn>.running_mean
  const std::string tracked = bn.substr(0, bn.rfind('.')) + ".num_batches_tracked";
  {
    Hdf5File file(path_, Hdf5File::Mode::kReadWrite);
    const double two_and_a_half = 2.5;
    file.write<double>("/state_dict/" + tracked, &two_and_a_half, {});
  }
  expect_rejected({path_, tracked, "2.5", "not a count"});
}

TEST_F(UntrustedCheckpoint, NonFiniteParametersNameTheTensor) {
  const ModelTables tables = build_model_tables(small_checkpoint().config);
  const std::string name = tables.parameters.specs()[3].name;
  for (double bad : {double(NAN), double(INFINITY), -double(INFINITY)}) {
    SetUp();
    test::set_dataset_element(path_, "/state_dict/" + name, 1, bad);
    expect_rejected({path_, "'/state_dict/" + name + "'", "element 1", "not finite"});
  }
}

TEST_F(UntrustedCheckpoint, NegativeRunningVarianceNamesTheTensor) {
  const ModelTables tables = build_model_tables(small_checkpoint().config);
  std::string name;
  for (const TensorSpec& spec : tables.buffers.specs())
    if (spec.role == TensorRole::kRunningVar) name = spec.name;
  ASSERT_FALSE(name.empty());
  test::set_dataset_element(path_, "/state_dict/" + name, 0, -0.5);
  expect_rejected({path_, "'/state_dict/" + name + "'", "element 0", "-0.5", "negative"});
}

TEST_F(UntrustedCheckpoint, NonFiniteOrNegativeAdamMomentsNameTheTensor) {
  const std::string name = build_model_tables(small_checkpoint().config).parameters.specs()[0].name;
  test::set_dataset_element(path_, "/optimizer/exp_avg/" + name, 2, NAN);
  expect_rejected({path_, "'/optimizer/exp_avg/" + name + "'", "element 2", "not finite"});
  SetUp();
  test::set_dataset_element(path_, "/optimizer/exp_avg_sq/" + name, 0, -1e-3);
  expect_rejected({path_, "'/optimizer/exp_avg_sq/" + name + "'", "element 0", "negative"});
}

TEST_F(UntrustedCheckpoint, TheUntouchedCheckpointLoads) {
  const Checkpoint back = load_checkpoint(path_);
  EXPECT_EQ(back.global_step, 3);
  EXPECT_EQ(back.metadata.text.at("source"), "unit test");
}

}  // namespace
}  // namespace oanet
