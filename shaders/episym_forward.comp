#version 450
// Symmetric epipolar distance of every correspondence under its sample's E (row-major 9-vector),
// the residual fed to the next stage (unclamped, ε = 1e-15 as in the published torch code):
//   d = (x2ᵀ E x1)² · [1/((E x1)₀² + (E x1)₁² + ε) + 1/((Eᵀ x2)₀² + (Eᵀ x2)₁² + ε)]
// with x1 = (x1, y1, 1), x2 = (x2, y2, 1).
// Bindings:
//   0 xs  B×N×4
//   1 e   B×9
//   2 d   B×N   output
layout(constant_id = 0) const uint WG = 256;
layout(local_size_x_id = 0) in;

layout(set = 0, binding = 0) readonly buffer Xs { float xs[]; };
layout(set = 0, binding = 1) readonly buffer E { float e[]; };
layout(set = 0, binding = 2) writeonly buffer D { float d[]; };

layout(push_constant) uniform Push {
  uint batch;   // B
  uint points;  // N
  float eps;    // ε
} pc;

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i >= pc.batch * pc.points) return;
  const uint b = i / pc.points;
  const vec3 p1 = vec3(xs[4u * i], xs[4u * i + 1u], 1.0);
  const vec3 p2 = vec3(xs[4u * i + 2u], xs[4u * i + 3u], 1.0);
  // GLSL matrices are column-major: mat3(r0, r1, r2) has the rows of E as columns, i.e. Eᵀ.
  const mat3 et = mat3(e[9u * b], e[9u * b + 1u], e[9u * b + 2u],
                       e[9u * b + 3u], e[9u * b + 4u], e[9u * b + 5u],
                       e[9u * b + 6u], e[9u * b + 7u], e[9u * b + 8u]);
  const vec3 e_p1 = p1 * et;   // E x1   (row vector times Eᵀ)
  const vec3 et_p2 = et * p2;  // Eᵀ x2
  const float x2_e_x1 = dot(p2, e_p1);
  d[i] = x2_e_x1 * x2_e_x1 *
         (1.0 / (e_p1.x * e_p1.x + e_p1.y * e_p1.y + pc.eps) +
          1.0 / (et_p2.x * et_p2.x + et_p2.y * et_p2.y + pc.eps));
}
