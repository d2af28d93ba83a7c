#version 450
#extension GL_GOOGLE_include_directive : require
#ifdef HALF_MAPS
#extension GL_EXT_shader_16bit_storage : require
#endif
// Layer: OAFilter (oafilter): layers/pointwise_ops.cpp, layers/oafilter_layer.cpp; CPU reference
//   host/reference/oafilter.cpp; docs/derivations/oafilter.md.
// Batched transpose, as transpose_forward.comp, y[b, q, r] (+)= x[b, r, q], for maps whose both
// axes are multiples of 4 (and 16-byte aligned; the host checks): each invocation reads a 4×4
// block as four quads of x's rows, transposes it in registers and writes four quads of y's rows.
// No shared memory and no barrier: on CPU devices, where shared-memory loads and stores are
// per-lane loops and a barrier switches between subgroups, the tiled kernel is the slow one.
// Consecutive invocations take consecutive blocks along Q (x's rows read contiguously).
// ACCUMULATE = 1 adds into y. HALF_MAPS (transpose_blocks_forward_float16): x and y float16 storage.
// Bindings:
//   0 x  B×R×Q   (common/read_only_map.glsl: a texel buffer in the _texel twin)
//   1 y  B×Q×R   output
layout(constant_id = 0) const uint WG = 256;
layout(constant_id = 3) const uint ACCUMULATE = 0;
layout(local_size_x_id = 0) in;

#include "common/read_only_map.glsl"

READ_ONLY_MAP(x, 0)
layout(set = 0, binding = 1) buffer Y4 { map4_t y4[]; };

layout(push_constant) uniform Push {
  uint rows;   // R, a multiple of 4
  uint cols;   // Q, a multiple of 4
  uint batch;  // B
} pc;

void main() {
  const uint idx = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * WG;
  const uint row_quads = pc.rows / 4u, col_quads = pc.cols / 4u;  // blocks along R and Q
  const uint per_sample = row_quads * col_quads;
  if (idx >= pc.batch * per_sample) return;
  const uint b = idx / per_sample, in_sample = idx - b * per_sample;
  const uint rb = in_sample / col_quads, qb = in_sample - rb * col_quads;
  const uint base = b * per_sample * 4u;  // quads before sample b
  vec4 block[4];  // rows 4rb … 4rb+3 of x, columns 4qb … 4qb+3
  for (uint i = 0u; i < 4u; ++i) block[i] = QUAD(x, base + (4u * rb + i) * col_quads + qb);
  for (uint j = 0u; j < 4u; ++j) {
    const uint at = base + (4u * qb + j) * row_quads + rb;
    const vec4 column = vec4(block[0][j], block[1][j], block[2][j], block[3][j]);
    y4[at] = map4_t(ACCUMULATE == 1u ? vec4(y4[at]) + column : column);
  }
}
