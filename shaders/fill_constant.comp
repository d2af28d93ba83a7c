#version 450
// y[i] = value for i < n. The smallest kernel; the runtime's smoke test.
layout(local_size_x_id = 0) in;
layout(set = 0, binding = 0) writeonly buffer Y { float y[]; };  // n
layout(push_constant) uniform Push { uint n; float value; } pc;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i < pc.n) y[i] = pc.value;
}
