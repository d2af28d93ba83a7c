#version 450
#extension GL_GOOGLE_include_directive : require
// Layer: DiffUnpool (diff_unpool): layers/diff_unpool_layer.cpp; CPU reference
//   host/reference/diff_unpool.cpp; docs/derivations/diff_unpool.md.
// Backward of diff_unpool_softmax_forward: dz[b, k, n] = s[b, k, n] · (ds[b, k, n] − Σ_j s[b, j, n] ds[b, j, n]).
// One invocation per column (b, n), summing over k in order (deterministic). Overwrites dz.
// The _texel twin reads s and ds as texel buffers (common/read_only_map.glsl).
// QUADS = 1: one invocation per quad of columns, each summed in the same order (N a multiple of 4,
// every map 16-byte aligned; the host checks).
// Bindings:
//   0 s   B×K×N
//   1 ds  B×K×N
//   2 dz  B×K×N   output
layout(constant_id = 0) const uint WG = 64;
layout(constant_id = 3) const uint QUADS = 0;
layout(local_size_x_id = 0) in;

#include "common/read_only_map.glsl"

READ_ONLY_MAP(s, 0)
READ_ONLY_MAP(ds, 1)
layout(set = 0, binding = 2) writeonly buffer Dz { float dz[]; };
layout(set = 0, binding = 2) writeonly buffer Dz4 { vec4 dz4[]; };

layout(push_constant) uniform Push {
  uint batch;     // B
  uint clusters;  // K
  uint points;    // N
} pc;

void main() {
  const uint col = gl_GlobalInvocationID.x * (QUADS == 1u ? 4u : 1u);
  if (col >= pc.batch * pc.points) return;
  const uint b = col / pc.points;
  const uint base = b * pc.clusters * pc.points + (col - b * pc.points);
  if (QUADS == 1u) {
    const uint base4 = base / 4u, step = pc.points / 4u;
    vec4 dot_sds = vec4(0.0);
    for (uint k = 0u; k < pc.clusters; ++k) {
      dot_sds += QUAD(s, base4 + k * step) * QUAD(ds, base4 + k * step);
    }
    for (uint k = 0u; k < pc.clusters; ++k) {
      const uint idx = base4 + k * step;
      dz4[idx] = QUAD(s, idx) * (QUAD(ds, idx) - dot_sds);
    }
    return;
  }
  float dot_sds = 0.0;
  for (uint k = 0u; k < pc.clusters; ++k) {
    dot_sds += ELEMENT(s, base + k * pc.points) * ELEMENT(ds, base + k * pc.points);
  }
  for (uint k = 0u; k < pc.clusters; ++k) {
    const uint idx = base + k * pc.points;
    dz[idx] = ELEMENT(s, idx) * (ELEMENT(ds, idx) - dot_sds);
  }
}
