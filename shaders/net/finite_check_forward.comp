#version 450
// Layer: the NaN guard before Adam: layers/optimizer_ops.cpp; CPU reference
//   host/reference/cpu_backend.cpp.
// Sets flag[0] to 1 if any of the n values is NaN or ±Inf (the training step's NaN guard: Adam
// skips the update when it is set). Tested on the exponent bits, which no float optimization can
// fold away. The flag is an integer OR (order-independent, so deterministic); the host clears it
// before the step.
// Bindings:
//   0 x     n
//   1 flag  1 uint   read-write
layout(constant_id = 0) const uint WG = 256;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer X { float x[]; };
layout(set = 0, binding = 1) buffer Flag { uint flag[]; };

layout(push_constant) uniform Push {
  uint count;  // n
} pc;

void main() {
  const uint stride = gl_NumWorkGroups.x * WG;
  bool bad = false;
  for (uint i = gl_GlobalInvocationID.x; i < pc.count; i += stride) {
    bad = bad || (floatBitsToUint(x[i]) & 0x7f800000u) == 0x7f800000u;
  }
  if (bad) atomicOr(flag[0], 1u);
}
