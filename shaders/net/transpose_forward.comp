#version 450
#extension GL_GOOGLE_include_directive : require
#ifdef HALF_MAPS
#extension GL_EXT_shader_16bit_storage : require
#endif
// Layer: OAFilter (oafilter): layers/pointwise_ops.cpp, layers/oafilter_layer.cpp; CPU reference
//   host/reference/oafilter.cpp; docs/derivations/oafilter.md.
// Batched transpose, the OAFilter's swap of the channel and cluster axes:
//   y[b, q, r] (+)= x[b, r, q]
// Its own backward (the gradient of a transpose is the transpose of the gradient). TILE×TILE
// tiles staged through shared memory (padded by one against bank conflicts) so that both the
// global reads and the global writes are contiguous. ACCUMULATE = 1 adds into y. HALF_MAPS
// (transpose_forward_float16): x and y float16 (common/map_element.glsl).
// Dispatch: (ceil(Q/TILE), ceil(R/TILE), B), local size TILE×TILE×1 (TILE = local_size_x = y).
// Bindings:
//   0 x  B×R×Q
//   1 y  B×Q×R   output
layout(constant_id = 0) const uint TILE = 16;
layout(constant_id = 3) const uint ACCUMULATE = 0;
layout(local_size_x_id = 0, local_size_y_id = 1) in;

#include "common/map_element.glsl"

layout(set = 0, binding = 0) readonly buffer X { map_t x[]; };
layout(set = 0, binding = 1) buffer Y { map_t y[]; };

layout(push_constant) uniform Push {
  uint rows;  // R
  uint cols;  // Q
} pc;

shared float tile[TILE][TILE + 1];

void main() {
  const uint b = gl_WorkGroupID.z;
  const uint base = b * pc.rows * pc.cols;
  const uint tx = gl_LocalInvocationID.x, ty = gl_LocalInvocationID.y;
  const uint q_in = gl_WorkGroupID.x * TILE + tx;
  const uint r_in = gl_WorkGroupID.y * TILE + ty;
  if (r_in < pc.rows && q_in < pc.cols) tile[ty][tx] = float(x[base + r_in * pc.cols + q_in]);
  barrier();
  const uint r_out = gl_WorkGroupID.y * TILE + tx;  // contiguous along r in y
  const uint q_out = gl_WorkGroupID.x * TILE + ty;
  if (r_out < pc.rows && q_out < pc.cols) {
    const uint idx = base + q_out * pc.rows + r_out;
    if (ACCUMULATE == 1u) {
      y[idx] = map_t(float(y[idx]) + tile[tx][ty]);
    } else {
      y[idx] = map_t(tile[tx][ty]);
    }
  }
}
