#version 450
#extension GL_GOOGLE_include_directive : require
#ifdef HALF_MAPS
#extension GL_EXT_shader_16bit_storage : require
#endif
// Layer: channel concatenation and residuals: layers/pointwise_ops.cpp; CPU reference
//   host/reference/pointwise.cpp.
// Channel concatenation as a slice copy between feature maps with different channel counts:
//   dst[b, dst_offset + c, i] (+)= src[b, src_offset + c, i]   for c < channels, i < L
// Forward of concat: each part copied into its channel range of the result. Backward: the same
// kernel with the roles swapped (a slice of the result's gradient added into the part's
// gradient). With channels = all of them it is a whole-tensor copy (ACCUMULATE = 0) or add
// (ACCUMULATE = 1), the residual identity shortcut. One invocation per element copied, or per
// quad with QUADS = 1 (L a multiple of 4, both maps 16-byte aligned; the host checks). HALF_MAPS
// (concat_forward_float16): both maps float16 (common/map_element.glsl).
// Bindings:
//   0 src  B×Cs×L
//   1 dst  B×Cd×L
layout(constant_id = 0) const uint WG = 256;
layout(constant_id = 3) const uint ACCUMULATE = 0;
layout(constant_id = 4) const uint QUADS = 0;
layout(local_size_x_id = 0) in;

#include "common/map_element.glsl"

layout(set = 0, binding = 0) readonly buffer Src { map_t src[]; };
layout(set = 0, binding = 0) readonly buffer Src4 { map4_t src4[]; };
layout(set = 0, binding = 1) buffer Dst { map_t dst[]; };
layout(set = 0, binding = 1) buffer Dst4 { map4_t dst4[]; };

layout(push_constant) uniform Push {
  uint batch;         // B
  uint channels;      // channels copied
  uint len;           // L
  uint src_channels;  // Cs
  uint src_offset;
  uint dst_channels;  // Cd
  uint dst_offset;
} pc;

void main() {
  const uint idx = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * WG;
  const uint len = QUADS == 1u ? pc.len / 4u : pc.len;  // in elements or quads
  const uint per_sample = pc.channels * len;
  if (idx >= pc.batch * per_sample) return;
  const uint b = idx / per_sample;
  const uint r = idx - b * per_sample;
  const uint c = r / len;
  const uint i = r - c * len;
  const uint s = (b * pc.src_channels + pc.src_offset + c) * len + i;
  const uint d = (b * pc.dst_channels + pc.dst_offset + c) * len + i;
  if (QUADS == 1u) {
    if (ACCUMULATE == 1u) {
      dst4[d] = map4_t(vec4(dst4[d]) + vec4(src4[s]));
    } else {
      dst4[d] = src4[s];
    }
  } else if (ACCUMULATE == 1u) {
    dst[d] = map_t(float(dst[d]) + float(src[s]));
  } else {
    dst[d] = src[s];
  }
}
