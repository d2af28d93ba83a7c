// Float pairs: a value as the unevaluated sum hi + lo of two floats (about 48 significant bits),
// for the few quantities whose float32 rounding later stages amplify: the normalization
// statistics and what is computed from them (docs/numerics.md, "Accuracy"). Built on the
// error-free transformations of compensated.glsl (TwoSum; TwoProduct by Veltkamp splitting, not
// fma, which Vulkan may split into a rounded multiply and an add: lavapipe does).
#ifndef OANET_FLOAT_PAIR_GLSL
#define OANET_FLOAT_PAIR_GLSL

#include "common/compensated.glsl"

vec2 pair_add(vec2 a, vec2 b) {
  const vec2 s = two_sum(a.x, b.x);
  precise float lo = s.y + (a.y + b.y);
  return fast_two_sum(s.x, lo);
}

vec2 pair_mul(vec2 a, vec2 b) {
  const vec2 p = two_product(a.x, b.x);
  precise float lo = p.y + (a.x * b.y + a.y * b.x);
  return fast_two_sum(p.x, lo);
}

// a / m for a float m (one correction of the float quotient by its exact remainder).
vec2 pair_div(vec2 a, float m) {
  precise float q = a.x / m;
  const vec2 p = two_product(q, m);
  precise float remainder = ((a.x - p.x) - p.y) + a.y;
  return fast_two_sum(q, remainder / m);
}

// 1 / a (one Newton step on the pair residual 1 − a·q).
vec2 pair_reciprocal(vec2 a) {
  const float q = 1.0 / a.x;
  const vec2 qa = two_product(q, a.x);
  precise float residual = ((1.0 - qa.x) - qa.y) - q * a.y;
  return fast_two_sum(q, q * residual);
}

// 1 / √w, w > 0: the float estimate and one Newton step on the pair residual 1 − w·r².
vec2 pair_rsqrt(vec2 w) {
  const float r = inversesqrt(w.x);
  const vec2 h = two_product(r, r);
  const vec2 wh = two_product(w.x, h.x);
  precise float residual = (((1.0 - wh.x) - wh.y) - w.x * h.y) - w.y * h.x;
  return fast_two_sum(r, 0.5 * r * residual);
}

// The float nearest (within a little over 0.5 ulp) to (x − mean) / √(var + eps), all pairs: the
// InstanceNorm of one value, rounded once as the CPU reference rounds it.
float pair_normalized(float x, vec2 mean, vec2 var, vec2 eps) {
  const vec2 d = pair_add(vec2(x, 0.0), vec2(-mean.x, -mean.y));
  const vec2 v = pair_mul(d, pair_rsqrt(pair_add(var, eps)));
  precise float rounded = v.x + v.y;
  return rounded;
}

#endif
