// Checkpoints: exact round trip, atomic replacement, every rejection naming the tensor and both
// shapes, and the parity fixture's parameters read through the same state-dict reader.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "base/error.h"
#include "host/core/checkpoint.h"
#include "host/core/hdf5_checksum.h"
#include "host/core/hdf5_file.h"
#include "host/core/parameters.h"
#include "tests/support/compare.h"
#include "tests/support/expect_error.h"

namespace oanet {
namespace {

using test::expect_error_naming;

// A fresh folder per test under the system temp folder.
std::string scratch_folder(const std::string& test) {
  const auto folder = std::filesystem::temp_directory_path() / ("oanet_checkpoint_" + test);
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  return folder.string();
}

ModelConfig small_config() {
  ModelConfig config;
  config.net_channels = 8;
  config.clusters = 4;
  config.net_depth = 4;  // two stages, one block per part
  config.iter_num = 1;
  config.side_channels = 1;
  return config;
}

Checkpoint random_checkpoint(std::uint32_t seed) {
  Checkpoint c;
  c.config = small_config();
  const ModelTables tables = build_model_tables(c.config);
  c.state.parameters = test::random_vector<float>(tables.parameters.total_size(), seed);
  c.state.buffers = test::random_vector<float>(tables.buffers.total_size(), seed + 1, 0.1, 2.0);
  c.state.num_batches_tracked = 1234;
  c.adam.m = test::random_vector<float>(tables.parameters.total_size(), seed + 2);
  c.adam.v = test::random_vector<float>(tables.parameters.total_size(), seed + 3, 0.0, 1e-3);
  c.adam.step = 1233;
  c.global_step = 1234;
  c.metadata.numbers["best_acc"] = 0.4375;
  c.metadata.text["source"] = "unit test";
  return c;
}

void expect_same(const Checkpoint& a, const Checkpoint& b) {
  EXPECT_EQ(a.config.net_channels, b.config.net_channels);
  EXPECT_EQ(a.config.clusters, b.config.clusters);
  EXPECT_EQ(a.config.net_depth, b.config.net_depth);
  EXPECT_EQ(a.config.iter_num, b.config.iter_num);
  EXPECT_EQ(a.config.side_channels, b.config.side_channels);
  EXPECT_EQ(a.config.use_fundamental, b.config.use_fundamental);
  EXPECT_EQ(a.state.parameters, b.state.parameters);  // bit-exact: float32 stored as float32
  EXPECT_EQ(a.state.buffers, b.state.buffers);
  EXPECT_EQ(a.state.num_batches_tracked, b.state.num_batches_tracked);
  EXPECT_EQ(a.adam.m, b.adam.m);
  EXPECT_EQ(a.adam.v, b.adam.v);
  EXPECT_EQ(a.adam.step, b.adam.step);
  EXPECT_EQ(a.global_step, b.global_step);
  EXPECT_EQ(a.metadata.numbers, b.metadata.numbers);
  EXPECT_EQ(a.metadata.text, b.metadata.text);
}

TEST(Checkpoint, RoundTripIsExact) {
  const std::string path = scratch_folder("round_trip") + "/model.h5";
  const Checkpoint saved = random_checkpoint(1);
  save_checkpoint(path, saved);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  expect_same(load_checkpoint(path), saved);
}

TEST(Checkpoint, RecordsTheFundamentalMode) {
  const std::string folder = scratch_folder("fundamental");
  for (const bool fundamental : {false, true}) {
    Checkpoint saved = random_checkpoint(2);
    saved.config.use_fundamental = fundamental;
    const std::string path = folder + (fundamental ? "/f.h5" : "/e.h5");
    save_checkpoint(path, saved);
    EXPECT_EQ(load_checkpoint(path).config.use_fundamental, fundamental);
    Hdf5File file(path, Hdf5File::Mode::kRead);
    EXPECT_EQ(file.read_attribute_int("/config", "use_fundamental"), fundamental ? 1 : 0);
  }
}

TEST(Checkpoint, WithoutTheModeAttributeIsAnEssentialModel) {
  // Checkpoints written before the attribute existed: remove it as they lacked it.
  const std::string path = scratch_folder("no_mode") + "/model.h5";
  Checkpoint saved = random_checkpoint(3);
  saved.config.use_fundamental = true;
  save_checkpoint(path, saved);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  ASSERT_GE(H5Adelete_by_name(file, "/config", "use_fundamental", H5P_DEFAULT), 0);
  H5Fclose(file);
  restamp_checksum(path);  // as the file was when it was written
  EXPECT_FALSE(load_checkpoint(path).config.use_fundamental);
}

TEST(Checkpoint, RejectsAModeThatIsNeitherZeroNorOne) {
  const std::string path = scratch_folder("bad_mode") + "/model.h5";
  save_checkpoint(path, random_checkpoint(4));
  {
    Hdf5File file(path, Hdf5File::Mode::kReadWrite);
    file.write_attribute("/config", "use_fundamental", std::int64_t{2});
  }
  expect_error_naming([&] { load_checkpoint(path); },
                      {path, "'use_fundamental'", "is 2", "expected 0 (essential) or 1"});
}

TEST(Checkpoint, StoresPublishedNamesAndShapes) {
  const std::string path = scratch_folder("layout") + "/model.h5";
  save_checkpoint(path, random_checkpoint(2));
  Hdf5File file(path, Hdf5File::Mode::kRead);
  EXPECT_EQ(file.shape("/state_dict/weights_init.conv1.weight"),
            (std::vector<std::int64_t>{8, 5, 1, 1}));  // 4 coordinates + 1 side channel
  EXPECT_EQ(file.shape("/state_dict/weights_iter.0.l2.0.conv2.2.weight"),
            (std::vector<std::int64_t>{4, 4, 1, 1}));
  EXPECT_TRUE(file.shape("/state_dict/weights_init.l1_1.0.conv.1.num_batches_tracked").empty());
  EXPECT_EQ(file.read<std::int64_t>("/state_dict/weights_iter.0.up1.conv.1.num_batches_tracked")
                .data.at(0),
            1234);
  EXPECT_EQ(file.shape("/optimizer/exp_avg_sq/weights_init.output.bias"),
            (std::vector<std::int64_t>{1}));
  EXPECT_EQ(file.read_attribute_int("/optimizer", "step"), 1233);
}

TEST(Checkpoint, EmptyAdamStateRoundTrips) {
  const std::string path = scratch_folder("empty_adam") + "/model.h5";
  Checkpoint saved = random_checkpoint(3);
  saved.adam = AdamState{};
  saved.metadata = CheckpointMetadata{};
  save_checkpoint(path, saved);
  expect_same(load_checkpoint(path), saved);
}

TEST(Checkpoint, LeftoverTmpDoesNotBreakLoadingOrSaving) {
  const std::string path = scratch_folder("leftover_tmp") + "/model.h5";
  const Checkpoint first = random_checkpoint(4);
  save_checkpoint(path, first);
  // A crash during the next save leaves a torn .tmp behind.
  std::ofstream(path + ".tmp") << "torn write";
  expect_same(load_checkpoint(path), first);
  const Checkpoint second = random_checkpoint(5);
  save_checkpoint(path, second);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  expect_same(load_checkpoint(path), second);
}

TEST(Checkpoint, FailedSaveLeavesTheOldFileAndNoTemporary) {
  const std::string path = scratch_folder("failed_save") + "/model.h5";
  const Checkpoint first = random_checkpoint(12);
  save_checkpoint(path, first);
  Checkpoint broken = random_checkpoint(13);
  broken.state.parameters.pop_back();  // fails halfway through writing the temporary
  expect_error_naming([&] { save_checkpoint(path, broken); }, {"the parameter arena"});
  expect_same(load_checkpoint(path), first);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(Checkpoint, RejectsMisShapedTensorNamingBothShapes) {
  const std::string path = scratch_folder("mis_shaped") + "/model.h5";
  save_checkpoint(path, random_checkpoint(6));
  {
    Hdf5File file(path, Hdf5File::Mode::kReadWrite);
    const std::vector<float> wrong(8 * 6, 0.0f);
    file.write<float>("/state_dict/weights_init.conv1.weight", wrong.data(), {8, 6, 1, 1});
  }
  expect_error_naming([&] { load_checkpoint(path); },
                      {"weights_init.conv1.weight", "8x6x1x1", "8x5x1x1"});
}

TEST(Checkpoint, RejectsExtraTensor) {
  const std::string path = scratch_folder("extra") + "/model.h5";
  save_checkpoint(path, random_checkpoint(7));
  {
    Hdf5File file(path, Hdf5File::Mode::kReadWrite);
    const std::vector<float> extra(3, 0.0f);
    file.write<float>("/state_dict/weights_init.l1_1.1.conv.3.bias", extra.data(), {3});
  }
  expect_error_naming([&] { load_checkpoint(path); },
                      {"extra tensor 'weights_init.l1_1.1.conv.3.bias'", "shape 3"});
}

TEST(Checkpoint, RejectsMissingTensor) {
  const std::string path = scratch_folder("missing") + "/state.h5";
  const ModelTables tables = build_model_tables(small_config());
  const Checkpoint c = random_checkpoint(8);
  {
    // Everything but one tensor, written by hand (HDF5 has no cheap delete).
    Hdf5File file(path, Hdf5File::Mode::kTruncate);
    for (const TensorSpec& spec : tables.parameters.specs()) {
      if (spec.name == "weights_iter.0.output.weight") continue;
      file.write<float>("/sd/" + spec.name, c.state.parameters.data() + spec.offset, spec.shape);
    }
    for (const TensorSpec& spec : tables.buffers.specs())
      file.write<float>("/sd/" + spec.name, c.state.buffers.data() + spec.offset, spec.shape);
    file.close();
  }
  Hdf5File file(path, Hdf5File::Mode::kRead);
  expect_error_naming([&] { read_state_dict(file, "/sd", tables); },
                      {"missing tensor 'weights_iter.0.output.weight'", "expected shape 1x8x1x1",
                       "num_batches_tracked"});
}

TEST(Checkpoint, RejectsMisShapedOptimizerState) {
  const std::string path = scratch_folder("optimizer") + "/model.h5";
  save_checkpoint(path, random_checkpoint(9));
  {
    Hdf5File file(path, Hdf5File::Mode::kReadWrite);
    const std::vector<float> wrong(7, 0.0f);
    file.write<float>("/optimizer/exp_avg/weights_init.conv1.bias", wrong.data(), {7});
  }
  expect_error_naming([&] { load_checkpoint(path); },
                      {"/optimizer/exp_avg", "weights_init.conv1.bias", "shape 7", "expected 8"});
}

TEST(Checkpoint, RejectsStateDictOfAnotherConfiguration) {
  const std::string path = scratch_folder("other_config") + "/model.h5";
  save_checkpoint(path, random_checkpoint(10));
  ModelConfig other = small_config();
  other.net_channels = 16;
  Hdf5File file(path, Hdf5File::Mode::kRead);
  expect_error_naming([&] { read_state_dict(file, "/state_dict", build_model_tables(other)); },
                      {"weights_init.conv1.weight", "has shape 8x5x1x1, expected 16x5x1x1",
                       "net_channels 8"});
}

TEST(Checkpoint, RejectsFileThatIsNotACheckpoint) {
  expect_error_naming([] { load_checkpoint(test::fixture_path("tiny_C32_K16_seed2_B2_N200.h5")); },
                      {"not an oanet-vk checkpoint", "import_pytorch_checkpoint.py"});
}

TEST(Checkpoint, PyTorchCheckpointSaysToRunTheImportTool) {
  // The first bytes of what torch.save writes: a zip archive, or a protocol-2 pickle.
  const std::string folder = scratch_folder("pth");
  for (const std::string& head :
       {std::string("PK\x03\x04rest", 8), std::string("\x80\x02}q\x00", 5)}) {
    const std::string path = folder + "/model_best.pth";
    std::ofstream(path, std::ios::binary) << head;
    expect_error_naming(
        [&] { load_checkpoint(path); },
        {path, "PyTorch checkpoint", "tools/import_pytorch_checkpoint.py", "--use_fundamental"});
  }
}

TEST(Checkpoint, SavingIntoMissingFolderFailsClearly) {
  const std::string path = scratch_folder("no_folder") + "/absent/model.h5";
  expect_error_naming([&] { save_checkpoint(path, random_checkpoint(11)); },
                      {"absent/model.h5.tmp"});
}

TEST(FixtureParams, ReadsUtf8StringAttributesWrittenByH5py) {
  // h5py (the fixtures, tools/import_pytorch_checkpoint.py) writes variable-length UTF-8.
  Hdf5File file(test::fixture_path("tiny_C32_K16_seed2_B2_N200.h5"), Hdf5File::Mode::kRead);
  EXPECT_EQ(file.read_attribute_string("/config", "loss_step"),
            "both loss terms active (step >= loss_essential_init_iter)");
}

TEST(FixtureParams, TinyFixtureLoadsByStateDictNames) {
  const std::string path = test::fixture_path("tiny_C32_K16_seed2_B2_N200.h5");
  const FixtureModel model = load_fixture_params(path);
  EXPECT_EQ(model.config.net_channels, 32);
  EXPECT_EQ(model.config.clusters, 16);
  EXPECT_EQ(model.config.net_depth, 12);
  EXPECT_EQ(model.config.iter_num, 1);
  EXPECT_EQ(model.config.side_channels, 0);
  EXPECT_FALSE(model.config.use_fundamental);  // the fixture predates the attribute
  const ModelTables tables = build_model_tables(model.config);
  ASSERT_EQ(model.state.parameters.size(), tables.parameters.total_size());
  ASSERT_EQ(model.state.buffers.size(), tables.buffers.total_size());
  Hdf5File file(path, Hdf5File::Mode::kRead);
  // Spot-check one tensor of each arena at its table offset, bit-exact.
  for (const char* name : {"weights_iter.0.l2.1.conv2.2.weight", "weights_init.output.bias"}) {
    const TensorSpec& spec = tables.parameters.at(name);
    const std::vector<float> stored = file.read<float>(std::string("/params/") + name).data;
    EXPECT_TRUE(std::equal(stored.begin(), stored.end(),
                           model.state.parameters.begin() + spec.offset))
        << name;
  }
  const TensorSpec& var = tables.buffers.at("weights_init.l1_2.0.conv.1.running_var");
  const std::vector<float> stored = file.read<float>("/params/" + var.name).data;
  EXPECT_TRUE(std::equal(stored.begin(), stored.end(), model.state.buffers.begin() + var.offset));
  EXPECT_EQ(model.state.num_batches_tracked,
            file.read<std::int64_t>("/params/weights_init.down1.conv.1.num_batches_tracked")
                .data.at(0));
}

}  // namespace
}  // namespace oanet
