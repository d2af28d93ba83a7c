#version 450
// Row reduction of a row-major matrix, the operation chosen by specialization constant OP:
//   y[r] = scale · Σ_c x[r, c]      (OP 0, sum; scale 1/cols gives the mean)
//   y[r] = scale · max_c x[r, c]    (OP 1, max)
//   y[r] = scale · Σ_c x[r, c]²     (OP 2, sum of squares)
// One workgroup per row (rows beyond 65535 continue in gl_WorkGroupID.y). Each invocation
// reduces a strided slice in column order, then a shared-memory tree combines the WG partials;
// no subgroup size is assumed. WG must be a power of two (the host checks).
// Bindings:
//   0 x  rows × ld (cols used)
//   1 y  rows      output
layout(local_size_x_id = 0) in;
layout(constant_id = 0) const uint WG = 64;
layout(constant_id = 3) const uint OP = 0;

layout(set = 0, binding = 0) readonly buffer X { float x[]; };
layout(set = 0, binding = 1) writeonly buffer Y { float y[]; };

layout(push_constant) uniform Push {
  uint rows, cols, ld;
  float scale;
} pc;

shared float partial[WG];

float combine(float acc, float v) {
  if (OP == 1) return max(acc, v);
  if (OP == 2) return fma(v, v, acc);
  return acc + v;
}

void main() {
  const uint row = gl_WorkGroupID.x + gl_WorkGroupID.y * gl_NumWorkGroups.x;
  if (row >= pc.rows) return;  // uniform per workgroup: safe before barrier()
  const uint lane = gl_LocalInvocationID.x;
  const float identity = OP == 1 ? -3.402823466e38 : 0.0;
  float acc = identity;
  for (uint c = lane; c < pc.cols; c += WG) acc = combine(acc, x[row * pc.ld + c]);
  partial[lane] = acc;
  barrier();
  for (uint half_width = WG / 2; half_width > 0; half_width /= 2) {
    if (lane < half_width) {
      const float other = partial[lane + half_width];
      partial[lane] = OP == 1 ? max(partial[lane], other) : partial[lane] + other;
    }
    barrier();
  }
  if (lane == 0) y[row] = pc.scale * partial[0];
}
