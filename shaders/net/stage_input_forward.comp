#version 450
// Layer: the stage input of each OANBlock: layers/pointwise_ops.cpp; CPU reference
//   host/reference/model_inputs.cpp.
// The input feature map of one OANet stage, channels in the published order:
//   [x1, y1, x2, y2, side_0 … side_{s−1}, (residual, w of the previous stage if HAS_PREV)]
//   out[b, c, n] = xs[b, n, c] (c < 4), sides[b, n, c − 4] (c < 4 + s), residual[b, n], w[b, n]
// The previous stage's residual and weights enter as constants (detached). One invocation per
// output element, contiguous along n. The output's rows, and the residual's and weights' per
// sample, are pc.pitch apart (≥ N; a forward graph pads them to quads); the padding of the output
// gets 0, so the first convolution's padding columns are computed from zeros.
// Bindings:
//   0 xs        B×N×4
//   1 sides     B×N×s (read when s > 0)
//   2 residual  B×N   (HAS_PREV), samples pc.pitch apart
//   3 weights   B×N   (HAS_PREV), samples pc.pitch apart
//   4 out       B×Cin×N, Cin = 4 + s + 2·HAS_PREV, rows pc.pitch apart
layout(constant_id = 0) const uint WG = 256;
layout(constant_id = 3) const uint HAS_PREV = 0;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer Xs { float xs[]; };
layout(set = 0, binding = 1) readonly buffer Sides { float sides[]; };
layout(set = 0, binding = 2) readonly buffer Residual { float residual[]; };
layout(set = 0, binding = 3) readonly buffer Weights { float weights[]; };
layout(set = 0, binding = 4) writeonly buffer Out { float out_map[]; };

layout(push_constant) uniform Push {
  uint batch;   // B
  uint points;  // N
  uint sides;   // s
  uint pitch;   // elements from one output row to the next
} pc;

void main() {
  const uint idx = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * WG;
  const uint cin = 4u + pc.sides + 2u * HAS_PREV;
  if (idx >= pc.batch * cin * pc.pitch) return;
  const uint b = idx / (cin * pc.pitch);
  const uint r = idx - b * cin * pc.pitch;
  const uint c = r / pc.pitch;
  const uint n = r - c * pc.pitch;
  const uint point = b * pc.points + n;
  float v = 0.0;  // the padding
  if (n < pc.points) {
    if (c < 4u) {
      v = xs[point * 4u + c];
    } else if (c < 4u + pc.sides) {
      v = sides[point * pc.sides + (c - 4u)];
    } else if (c == 4u + pc.sides) {
      v = residual[b * pc.pitch + n];
    } else {
      v = weights[b * pc.pitch + n];
    }
  }
  out_map[idx] = v;
}
