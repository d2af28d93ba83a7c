// Every layer of the fast CPU network (host/cpu) against the reference's, forward and backward,
// in float and in double, training and eval, on shapes that are no multiple of a kernel's tile
// (C 6, K 5, B 3, N 37; the units also in column blocks of 8). The double runs differ from
// the reference by summation order only (1e-12), so they hold the fast layers' arithmetic: the
// fused chains, the recomputation in the backward, the statistics of an InstanceNorm's output.
// Fused chains: blocks of 8 points equal the whole map at once (the unfused order) and the
// reference, whose units store each map.
#include <gtest/gtest.h>

#include "host/cpu/diff_pool.h"
#include "host/cpu/diff_unpool.h"
#include "host/cpu/norm_act_conv.h"
#include "host/cpu/oafilter.h"
#include "host/cpu/oan_block.h"
#include "host/cpu/pointcn.h"
#include "host/reference/oan_block.h"
#include "tests/cpu/fast_layer_check.h"

namespace oanet::cpu {
namespace {

using test::Backward;
using test::expect_fast_layer_matches;
using test::Forward;
using test::odd_config;
using test::random_vector;

class FastLayer : public ::testing::TestWithParam<bool> {
 protected:
  bool training() const { return GetParam(); }
  static constexpr std::int64_t kBatch = 3, kPoints = 37;

  // One unit of PointCN "weights_init.l1_1.0" (with InstanceNorm) or of OAFilter
  // "weights_init.l2.0"'s cluster mixing (without), C_in = C_out.
  template <class T>
  void expect_unit(bool instance_norm, std::int64_t points, std::int64_t block_columns) {
    const oanet::test::RandomModel model(odd_config(), 11);
    const reference::NormActConv unit =
        instance_norm ? reference::NormActConv::find(model.tables, "weights_init.l1_1.0.conv.1",
                                                     "weights_init.l1_1.0.conv.3", true)
                      : reference::NormActConv::find(model.tables, "weights_init.l2.0.conv2.0",
                                                     "weights_init.l2.0.conv2.2", false);
    const std::int64_t c_in = unit.conv.c_in, c_out = unit.conv.c_out;
    // Rows whose mean is large against their spread (an offset of 3): the chain's x − center.
    const auto in = random_vector<T>(kBatch * c_in * points, 12, 2.0, 4.0);
    reference::NormActConvSaved<T> ref_saved;
    NormChain chain;
    expect_fast_layer_matches<T>(
        model, kBatch * c_out * points, {kBatch * c_in * points},
        [&](bool fast, reference::Arenas<T> arenas, std::vector<T>& out) {
          if (fast)
            norm_act_conv_forward(out.data(), in.data(), unit, arenas, kBatch, points, training(),
                                  chain, static_cast<const T*>(nullptr), block_columns);
          else
            reference::norm_act_conv_forward(out.data(), in.data(), unit, arenas, kBatch, points,
                                             training(), ref_saved);
        },
        [&](bool fast, reference::Arenas<T> arenas, const std::vector<T>& d_out,
            std::vector<std::vector<T>>& d_in) {
          if (fast)
            norm_act_conv_backward(d_in[0].data(), d_out.data(), in.data(), unit, arenas, kBatch,
                                   points, chain, block_columns);
          else
            reference::norm_act_conv_backward(d_in[0].data(), d_out.data(), unit, arenas, kBatch,
                                              points, ref_saved);
        },
        13);
  }

  template <class T>
  void expect_pointcn(const std::string& name, std::int64_t c_in) {
    const oanet::test::RandomModel model(odd_config(), 14);
    const reference::PointCN layer = reference::PointCN::find(model.tables, name);
    const auto in = random_vector<T>(kBatch * c_in * kPoints, 15);
    reference::PointCNSaved<T> ref_saved;
    PointCNSaved<T> saved;
    expect_fast_layer_matches<T>(
        model, kBatch * layer.c_out() * kPoints, {kBatch * c_in * kPoints},
        [&](bool fast, reference::Arenas<T> arenas, std::vector<T>& out) {
          if (fast)
            pointcn_forward(out.data(), in.data(), layer, arenas, kBatch, kPoints, training(),
                            saved);
          else
            reference::pointcn_forward(out.data(), in.data(), layer, arenas, kBatch, kPoints,
                                       training(), ref_saved);
        },
        [&](bool fast, reference::Arenas<T> arenas, const std::vector<T>& d_out,
            std::vector<std::vector<T>>& d_in) {
          if (fast)
            pointcn_backward(d_in[0].data(), d_out.data(), in.data(), layer, arenas, kBatch,
                             kPoints, saved);
          else
            reference::pointcn_backward(d_in[0].data(), d_out.data(), in.data(), layer, arenas,
                                        kBatch, kPoints, ref_saved);
        },
        16);
  }

  template <class T>
  void expect_diff_pool() {
    const oanet::test::RandomModel model(odd_config(), 17);
    const reference::DiffPool layer = reference::DiffPool::find(model.tables, "weights_init.down1");
    const std::int64_t c = layer.channels(), k = layer.clusters();
    const auto in = random_vector<T>(kBatch * c * kPoints, 18);
    reference::DiffPoolSaved<T> ref_saved;
    DiffPoolSaved<T> saved;
    expect_fast_layer_matches<T>(
        model, kBatch * c * k, {kBatch * c * kPoints},
        [&](bool fast, reference::Arenas<T> arenas, std::vector<T>& out) {
          if (fast)
            diff_pool_forward(out.data(), in.data(), layer, arenas, kBatch, kPoints, training(),
                              saved);
          else
            reference::diff_pool_forward(out.data(), in.data(), layer, arenas, kBatch, kPoints,
                                         training(), ref_saved);
        },
        [&](bool fast, reference::Arenas<T> arenas, const std::vector<T>& d_out,
            std::vector<std::vector<T>>& d_in) {
          if (fast)
            diff_pool_backward(d_in[0].data(), d_out.data(), in.data(), layer, arenas, kBatch,
                               kPoints, saved);
          else
            reference::diff_pool_backward(d_in[0].data(), d_out.data(), in.data(), layer, arenas,
                                          kBatch, kPoints, ref_saved);
        },
        19);
  }

  template <class T>
  void expect_diff_unpool() {
    const oanet::test::RandomModel model(odd_config(), 20);
    const reference::DiffUnpool layer =
        reference::DiffUnpool::find(model.tables, "weights_init.up1");
    const std::int64_t c = layer.channels(), k = layer.clusters();
    const auto up = random_vector<T>(kBatch * c * kPoints, 21);
    const auto down = random_vector<T>(kBatch * c * k, 22);
    reference::DiffUnpoolSaved<T> ref_saved;
    DiffUnpoolSaved<T> saved;
    expect_fast_layer_matches<T>(
        model, kBatch * c * kPoints, {kBatch * c * kPoints, kBatch * c * k},
        [&](bool fast, reference::Arenas<T> arenas, std::vector<T>& out) {
          if (fast)
            diff_unpool_forward(out.data(), up.data(), down.data(), layer, arenas, kBatch, kPoints,
                                training(), saved);
          else
            reference::diff_unpool_forward(out.data(), up.data(), down.data(), layer, arenas,
                                           kBatch, kPoints, training(), ref_saved);
        },
        [&](bool fast, reference::Arenas<T> arenas, const std::vector<T>& d_out,
            std::vector<std::vector<T>>& d_in) {
          if (fast)
            diff_unpool_backward(d_in[0].data(), d_in[1].data(), d_out.data(), up.data(),
                                 down.data(), layer, arenas, kBatch, kPoints, saved);
          else
            reference::diff_unpool_backward(d_in[0].data(), d_in[1].data(), d_out.data(),
                                            down.data(), layer, arenas, kBatch, kPoints, ref_saved);
        },
        23);
  }

  template <class T>
  void expect_oafilter() {
    const oanet::test::RandomModel model(odd_config(), 24);
    const reference::OAFilter layer = reference::OAFilter::find(model.tables, "weights_init.l2.1");
    const std::int64_t size = kBatch * layer.channels() * layer.clusters();
    const auto in = random_vector<T>(size, 25);
    reference::OAFilterSaved<T> ref_saved;
    OAFilterSaved<T> saved;
    expect_fast_layer_matches<T>(
        model, size, {size},
        [&](bool fast, reference::Arenas<T> arenas, std::vector<T>& out) {
          if (fast)
            oafilter_forward(out.data(), in.data(), layer, arenas, kBatch, training(), saved);
          else
            reference::oafilter_forward(out.data(), in.data(), layer, arenas, kBatch, training(),
                                        ref_saved);
        },
        [&](bool fast, reference::Arenas<T> arenas, const std::vector<T>& d_out,
            std::vector<std::vector<T>>& d_in) {
          if (fast)
            oafilter_backward(d_in[0].data(), d_out.data(), in.data(), layer, arenas, kBatch,
                              saved);
          else
            reference::oafilter_backward(d_in[0].data(), d_out.data(), layer, arenas, kBatch,
                                         ref_saved);
        },
        26);
  }

  // The second stage's block (its input has the residual and weight channels), at |points|.
  template <class T>
  void expect_oan_block(std::int64_t points) {
    const ModelConfig config = odd_config();
    const oanet::test::RandomModel model(config, 27);
    const reference::OanBlock block = reference::OanBlock::find(model.tables, config, 1);
    const std::int64_t c_in = config.stage_input_channels(1);
    const auto in = random_vector<T>(kBatch * c_in * points, 28);
    reference::OanBlockSaved<T> ref_saved;
    OanBlockSaved<T> saved;
    expect_fast_layer_matches<T>(
        model, kBatch * points, {kBatch * c_in * points},
        [&](bool fast, reference::Arenas<T> arenas, std::vector<T>& out) {
          if (fast) {
            oan_block_forward(in.data(), block, arenas, kBatch, points, training(), saved);
            out = saved.logits;
          } else {
            reference::oan_block_forward(in.data(), block, arenas, kBatch, points, training(),
                                         ref_saved);
            out = ref_saved.logits;
          }
        },
        [&](bool fast, reference::Arenas<T> arenas, const std::vector<T>& d_out,
            std::vector<std::vector<T>>& d_in) {
          if (fast)
            oan_block_backward(d_in[0].data(), d_out.data(), in.data(), block, arenas, kBatch,
                               points, saved);
          else
            reference::oan_block_backward(d_in[0].data(), d_out.data(), in.data(), block, arenas,
                                          kBatch, points, ref_saved);
        },
        29);
  }
};

TEST_P(FastLayer, UnitWithInstanceNormInBlocks) {
  expect_unit<double>(true, kPoints, 8);
  expect_unit<float>(true, kPoints, 8);
}

TEST_P(FastLayer, UnitWithoutInstanceNormInBlocks) {
  expect_unit<double>(false, kPoints, 8);
  expect_unit<float>(false, kPoints, 8);
}

TEST_P(FastLayer, UnitAsOneBlock) {
  expect_unit<double>(true, kPoints, kPoints);
  expect_unit<float>(true, kPoints, kPoints);
}

TEST_P(FastLayer, PointCNIdentityShortcut) {
  expect_pointcn<double>("weights_init.l1_1.1", 6);
  expect_pointcn<float>("weights_init.l1_1.1", 6);
}

TEST_P(FastLayer, PointCNConvShortcut) {  // C_in 12: [x1_1, the unpooled clusters]
  expect_pointcn<double>("weights_init.l1_2.0", 12);
  expect_pointcn<float>("weights_init.l1_2.0", 12);
}

TEST_P(FastLayer, DiffPool) {
  expect_diff_pool<double>();
  expect_diff_pool<float>();
}

TEST_P(FastLayer, DiffUnpoolBothInputs) {
  expect_diff_unpool<double>();
  expect_diff_unpool<float>();
}

TEST_P(FastLayer, OAFilter) {
  expect_oafilter<double>();
  expect_oafilter<float>();
}

TEST_P(FastLayer, OanBlockSecondStage) {
  expect_oan_block<double>(kPoints);
  expect_oan_block<float>(kPoints);
}

INSTANTIATE_TEST_SUITE_P(TrainAndEval, FastLayer, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "Train" : "Eval"; });

// The fused chain in blocks of 8 points against the whole map at once, forward and backward:
// only the products' summation differs, so the results agree to a few roundings.
template <class T>
void expect_blocks_equal_whole_map(bool training, double tolerance) {
  const oanet::test::RandomModel model(odd_config(), 30);
  const auto unit = reference::NormActConv::find(model.tables, "weights_init.l1_2.0.conv.1",
                                                 "weights_init.l1_2.0.conv.3", true);
  const std::int64_t batch = 2, points = 61, c_in = unit.conv.c_in, c_out = unit.conv.c_out;
  const auto in = random_vector<T>(batch * c_in * points, 31, -1.0, 3.0);
  const auto residual = random_vector<T>(batch * c_out * points, 32);
  const auto d_out = random_vector<T>(batch * c_out * points, 33);
  test::ArenaCopy<T> blocked(model), whole(model);
  NormChain chain_blocked, chain_whole;
  std::vector<T> out_blocked(d_out.size()), out_whole(d_out.size());
  norm_act_conv_forward(out_blocked.data(), in.data(), unit, blocked.arenas(), batch, points,
                        training, chain_blocked, residual.data(), 8);
  norm_act_conv_forward(out_whole.data(), in.data(), unit, whole.arenas(), batch, points, training,
                        chain_whole, residual.data(), points);
  EXPECT_LE(test::relative_error(out_blocked, out_whole), tolerance);
  std::vector<T> d_blocked(in.size()), d_whole(in.size());
  norm_act_conv_backward(d_blocked.data(), d_out.data(), in.data(), unit, blocked.arenas(), batch,
                         points, chain_blocked, 8);
  norm_act_conv_backward(d_whole.data(), d_out.data(), in.data(), unit, whole.arenas(), batch,
                         points, chain_whole, points);
  EXPECT_LE(test::relative_error(d_blocked, d_whole), tolerance);
  EXPECT_LE(test::relative_error(blocked.gradients, whole.gradients), tolerance);
  EXPECT_EQ(blocked.buffers, whole.buffers);  // the statistics do not depend on the blocks
}

TEST(FusedChain, BlocksEqualTheWholeMap) {
  for (bool training : {true, false}) {
    expect_blocks_equal_whole_map<double>(training, 1e-15);
    expect_blocks_equal_whole_map<float>(training, 1e-6);
  }
}

}  // namespace
}  // namespace oanet::cpu
