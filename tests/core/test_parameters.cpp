// The tensor table must name and shape every tensor exactly as the published state dict does.
#include <gtest/gtest.h>

#include "base/error.h"
#include "host/core/hdf5_file.h"
#include "host/core/parameters.h"
#include "tests/support/compare.h"

namespace oanet {
namespace {

TEST(Parameters, DefaultModelHasPublishedParameterCount) {
  ModelTables t = build_model_tables(ModelConfig{});
  EXPECT_EQ(t.parameters.total_size(), 2472538u);  // oanet-implementation.md §1.10
  ModelConfig sides;
  sides.side_channels = 2;
  EXPECT_EQ(build_model_tables(sides).parameters.total_size(), 2473050u);
}

TEST(Parameters, MatchesFixtureStateDictNamesAndShapes) {
  Hdf5File file(test::fixture_path("tiny_C32_K16_seed2_B2_N200.h5"), Hdf5File::Mode::kRead);
  ModelConfig config;
  config.net_channels = static_cast<int>(file.read_attribute_int("/config", "net_channels"));
  config.clusters = static_cast<int>(file.read_attribute_int("/config", "clusters"));
  config.net_depth = static_cast<int>(file.read_attribute_int("/config", "net_depth"));
  config.iter_num = static_cast<int>(file.read_attribute_int("/config", "iter_num"));
  ModelTables t = build_model_tables(config);
  std::size_t expected_names = 0;
  for (const std::string& name : file.list("/params")) {
    if (name.ends_with(".num_batches_tracked")) continue;
    ++expected_names;
    const TensorSpec* spec = t.parameters.find(name);
    if (!spec) spec = t.buffers.find(name);
    ASSERT_NE(spec, nullptr) << name;
    EXPECT_EQ(spec->shape, file.shape("/params/" + name)) << name;
  }
  EXPECT_EQ(t.parameters.specs().size() + t.buffers.specs().size(), expected_names);
}

TEST(Parameters, RejectsImpossibleConfig) {
  ModelConfig bad;
  bad.net_depth = 2;
  bad.iter_num = 1;
  EXPECT_THROW(build_model_tables(bad), Error);
}

}  // namespace
}  // namespace oanet
