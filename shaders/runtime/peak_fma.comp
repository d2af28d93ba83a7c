#version 450
// Device ceiling for `oanet bench matmul`: every invocation runs 8 independent vec4 FMA chains for
// `iterations` steps (64 FLOPs per step), then stores one value so nothing is optimised away.
// FLOPs = invocations × iterations × 64.
// Bindings:
//   0 y  invocations   output
layout(local_size_x_id = 0) in;
layout(constant_id = 0) const uint WG = 64;

layout(set = 0, binding = 0) writeonly buffer Y { float y[]; };

layout(push_constant) uniform Push {
  uint iterations;
  float seed;
} pc;

void main() {
  const uint id = gl_GlobalInvocationID.x;
  vec4 x = vec4(pc.seed) + vec4(float(id & 7u)) * 1e-3;
  const vec4 mul = vec4(0.9999), add = vec4(1e-4);
  vec4 r0 = x, r1 = x + 1.0, r2 = x + 2.0, r3 = x + 3.0;
  vec4 r4 = x + 4.0, r5 = x + 5.0, r6 = x + 6.0, r7 = x + 7.0;
  for (uint i = 0; i < pc.iterations; ++i) {
    r0 = fma(r0, mul, add); r1 = fma(r1, mul, add); r2 = fma(r2, mul, add); r3 = fma(r3, mul, add);
    r4 = fma(r4, mul, add); r5 = fma(r5, mul, add); r6 = fma(r6, mul, add); r7 = fma(r7, mul, add);
  }
  const vec4 s = (r0 + r1) + (r2 + r3) + (r4 + r5) + (r6 + r7);
  y[id] = s.x + s.y + s.z + s.w;
}
