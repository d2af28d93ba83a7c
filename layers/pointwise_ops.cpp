#include "layers/pointwise_ops.h"

#include <vector>

#include "base/error.h"

namespace oanet::layers {

namespace net = shaders::net;

namespace {

// Whether both maps of a copy are float16 (its *_half kernel) or both float32; a copy never
// converts.
bool same_element(const FeatureMap& from, const FeatureMap& to, const char* what) {
  OANET_CHECK(from.half() == to.half(), what, ": a ", rt::element_name(from.range.element),
              " map into a ", rt::element_name(to.range.element), " one");
  return from.half();
}

}  // namespace

void record_transpose(const Recorder& rec, const FeatureMap& x, const FeatureMap& y, Store store) {
  OANET_CHECK(y.channels == x.length && y.length == x.channels && y.batch == x.batch &&
                  x.packed() && y.packed(),
              "transpose: output ", y.channels, "×", y.length, " for an input ", x.channels, "×",
              x.length, " (both packed)");
  const bool add = store == Store::kAdd;
  const bool half = same_element(x, y, "transpose");
  if (rec.tuning().transpose_blocks && x.channels % 4 == 0 && x.rows_in_quads() &&
      y.rows_in_quads()) {
    struct Push {
      std::uint32_t rows, cols, batch;
    };
    const std::uint32_t wg = rec.tuning().elementwise_wg;
    // float16 maps are copied as they are; float ones read as texels where they can be.
    const rt::ShaderModule& shader = rt::shader_module(
        net::transpose_blocks_forward,
        half ? float16_if(true) : texels_if(rec.texels_for({x.range})));
    rec.graph().dispatch({shader, {wg, 1, 1}, {add ? 1u : 0u}},
                         {rt::reads(x.range), add ? rt::read_writes(y.range) : rt::writes(y.range)},
                         Push{x.channels, x.length, x.batch},
                         Recorder::fold_groups(x.count() / 16, wg),
                         add ? "transpose_add" : "transpose");
    return;
  }
  struct Push {
    std::uint32_t rows, cols;
  };
  const std::uint32_t tile = rec.tuning().transpose_tile;
  rec.graph().dispatch({rt::shader_module(net::transpose_forward, float16_if(half)),
                        {tile, tile, 1},
                        {add ? 1u : 0u}},
                       {rt::reads(x.range), add ? rt::read_writes(y.range) : rt::writes(y.range)},
                       Push{x.channels, x.length},
                       {rt::groups_for(x.length, tile), rt::groups_for(x.channels, tile), x.batch},
                       add ? "transpose_add" : "transpose");
}

void record_channel_copy(const Recorder& rec, const FeatureMap& from, std::uint32_t src_offset,
                         const FeatureMap& to, std::uint32_t dst_offset, std::uint32_t channels,
                         Store store) {
  // Elementwise: the padding columns too, so that both maps are read as quads.
  const FeatureMap src = from.padded(), dst = to.padded();
  OANET_CHECK(src.batch == dst.batch && src.length == dst.length && from.length == to.length &&
                  src_offset + channels <= src.channels && dst_offset + channels <= dst.channels,
              "channel copy: channels [", src_offset, ", ", src_offset + channels, ") of a ",
              src.channels, "-channel map into [", dst_offset, ", ", dst_offset + channels,
              ") of a ", dst.channels, "-channel map");
  struct Push {
    std::uint32_t batch, channels, length, src_channels, src_offset, dst_channels, dst_offset;
  };
  const std::uint32_t wg = rec.tuning().elementwise_wg;
  const bool quads = src.rows_in_quads() && dst.rows_in_quads();
  const std::uint64_t n = std::uint64_t(src.batch) * channels * src.length / (quads ? 4 : 1);
  const bool add = store == Store::kAdd;
  const bool half = same_element(src, dst, "channel copy");
  rec.graph().dispatch(
      {rt::shader_module(net::concat_forward, float16_if(half)),
       {wg, 1, 1},
       {add ? 1u : 0u, quads ? 1u : 0u}},
      {rt::reads(src.range), add ? rt::read_writes(dst.range) : rt::writes(dst.range)},
      Push{src.batch, channels, src.length, src.channels, src_offset, dst.channels, dst_offset},
      Recorder::fold_groups(n, wg), add ? "channel_add" : "channel_copy");
}

void record_stage_input(const Recorder& rec, rt::BufferRange xs, rt::BufferRange sides,
                        std::uint32_t side_channels, rt::BufferRange residual,
                        rt::BufferRange weights, bool has_prev, const FeatureMap& out) {
  OANET_CHECK(out.channels == 4 + side_channels + (has_prev ? 2u : 0u),
              "stage input: ", out.channels, " channels for ", side_channels, " side channels");
  struct Push {
    std::uint32_t batch, points, sides, pitch;
  };
  const std::uint32_t wg = rec.tuning().elementwise_wg;
  rec.graph().dispatch(
      {rt::shader_module(net::stage_input_forward), {wg, 1, 1}, {has_prev ? 1u : 0u}},
      {rt::reads(xs), side_channels > 0 ? rt::reads(sides) : rec.unused(),
       has_prev ? rt::reads(residual) : rec.unused(), has_prev ? rt::reads(weights) : rec.unused(),
       rt::writes(out.range)},
      Push{out.batch, out.length, side_channels, out.row_pitch()},
      Recorder::fold_groups(out.count(), wg), "stage_input");
}

void record_conv_bias_gradient(const Recorder& rec, const FeatureMap& d_out,
                               rt::BufferRange d_bias) {
  OANET_CHECK(d_out.packed(), "conv bias gradient: a training step's maps are packed");
  struct Push {
    std::uint32_t batch, channels, length;
  };
  const std::uint32_t wg = rec.tuning().reduce_wg;
  const rt::ShaderModule& shader =
      rt::shader_module(net::conv_backward_bias, texels_if(rec.texels_for({d_out.range})));
  rec.graph().dispatch({shader, {wg, 1, 1}, {d_out.rows_in_quads() ? 1u : 0u}},
                       {rt::reads(d_out.range), rt::writes(d_bias)},
                       Push{d_out.batch, d_out.channels, d_out.length}, {d_out.channels, 1, 1},
                       "conv_bias_gradient");
}

void record_batch_sum(const Recorder& rec, rt::BufferRange x, std::uint32_t batch,
                      std::uint32_t size, rt::BufferRange y) {
  struct Push {
    std::uint32_t batch, size;
  };
  const std::uint32_t wg = rec.tuning().elementwise_wg;
  rec.graph().dispatch({rt::shader_module(net::batch_sum_forward), {wg, 1, 1}, {}}, {rt::reads(x), rt::writes(y)},
                       Push{batch, size}, Recorder::fold_groups(size, wg), "batch_sum");
}

}  // namespace oanet::layers
