#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: DiffPool (diff_pool): layers/diff_pool_layer.cpp; CPU reference
//   host/reference/diff_pool.cpp; docs/derivations/diff_pool.md.
// Backward of diff_pool_softmax_forward: dz[r, i] = s[r, i] · (ds[r, i] − Σ_j s[r, j] ds[r, j]).
// One workgroup per row; deterministic tree sum. Overwrites dz.
// The _texel twin reads s and ds as texel buffers (common/read_only_map.glsl).
// QUADS = 1: every invocation takes quads (L a multiple of 4, every map 16-byte aligned; the host
// checks).
// Bindings:
//   0 s   R×L   the forward output
//   1 ds  R×L
//   2 dz  R×L   output
layout(constant_id = 0) const uint WG = 64;
layout(constant_id = 3) const uint QUADS = 0;
layout(local_size_x_id = 0) in;

#include "common/read_only_map.glsl"

READ_ONLY_MAP(s, 0)
READ_ONLY_MAP(ds, 1)
layout(set = 0, binding = 2) writeonly buffer Dz { float dz[]; };
layout(set = 0, binding = 2) writeonly buffer Dz4 { vec4 dz4[]; };

layout(push_constant) uniform Push {
  uint len;     // L
} pc;

#include "net/workgroup_sum.glsl"

void main() {
  const uint lid = gl_LocalInvocationID.x;
  const uint len = QUADS == 1u ? pc.len / 4u : pc.len;  // in elements or quads
  const uint base = gl_WorkGroupID.x * len;
  float dot_sds = 0.0;
  for (uint i = lid; i < len; i += WG) {
    dot_sds += QUADS == 1u ? dot(QUAD(s, base + i), QUAD(ds, base + i))
                           : ELEMENT(s, base + i) * ELEMENT(ds, base + i);
  }
  dot_sds = workgroup_sum(vec4(dot_sds, 0, 0, 0)).x;
  for (uint i = lid; i < len; i += WG) {
    if (QUADS == 1u) {
      dz4[base + i] = QUAD(s, base + i) * (QUAD(ds, base + i) - dot_sds);
    } else {
      dz[base + i] = ELEMENT(s, base + i) * (ELEMENT(ds, base + i) - dot_sds);
    }
  }
}
