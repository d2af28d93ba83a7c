// Error-free transformations (Knuth's TwoSum, Dekker's TwoProduct by Veltkamp splitting; no FMA,
// whose fusion Vulkan does not guarantee) and Ogita–Rump–Oishi's Dot2: dot products as accurate as
// if computed in twice float32's precision, then rounded. Needed where float32 cancels
// catastrophically: the epipolar constraint x2ᵀ E x1 is ≈ 0 for inliers while its nine terms are
// O(1). `precise` stops the compiler from reassociating or fusing these operations.
#ifndef OANET_COMPENSATED_GLSL
#define OANET_COMPENSATED_GLSL

// a + b = s + err exactly.
vec2 two_sum(float a, float b) {
  precise float s = a + b;
  precise float bb = s - a;
  precise float err = (a - (s - bb)) + (b - bb);
  return vec2(s, err);
}

// a = hi + lo with hi holding the upper 12 bits of the significand.
vec2 veltkamp_split(float a) {
  precise float c = 4097.0 * a;
  precise float hi = c - (c - a);
  precise float lo = a - hi;
  return vec2(hi, lo);
}

// a · b = p + err exactly.
vec2 two_product(float a, float b) {
  precise float p = a * b;
  const vec2 as = veltkamp_split(a), bs = veltkamp_split(b);
  precise float err = ((as.x * bs.x - p) + as.x * bs.y + as.y * bs.x) + as.y * bs.y;
  return vec2(p, err);
}

// Running compensated sum: .x the float sum, .y the accumulated rounding errors.
vec2 dot2_add(vec2 acc, vec2 term) {
  const vec2 s = two_sum(acc.x, term.x);
  precise float c = acc.y + (s.y + term.y);
  return vec2(s.x, c);
}

// a + b exactly, for |a| ≥ |b| (Dekker's Fast2Sum): renormalizes a pair, or turns a compensated
// sum (s, accumulated error) into a float pair hi + lo with hi = s + err rounded.
vec2 fast_two_sum(float a, float b) {
  precise float s = a + b;
  precise float err = b - (s - a);
  return vec2(s, err);
}

// x2ᵀ E x1 = Σ_j X_j e_j with X = [x2·x1, x2·y1, x2, y2·x1, y2·y1, y2, x1, y1, 1] (E row-major),
// every product and sum compensated, as a float pair.
vec2 epipolar_constraint_pair(vec4 p, float e[9]) {
  const float x1 = p.x, y1 = p.y, x2 = p.z, y2 = p.w;
  const vec2 row[9] = vec2[9](two_product(x2, x1), two_product(x2, y1), vec2(x2, 0.0),
                              two_product(y2, x1), two_product(y2, y1), vec2(y2, 0.0),
                              vec2(x1, 0.0), vec2(y1, 0.0), vec2(1.0, 0.0));
  vec2 acc = vec2(0.0);
  for (int j = 0; j < 9; ++j) {
    const vec2 t = two_product(e[j], row[j].x);
    precise float small_term = t.y + e[j] * row[j].y;
    acc = dot2_add(acc, vec2(t.x, small_term));
  }
  return fast_two_sum(acc.x, acc.y);
}

float epipolar_constraint(vec4 p, float e[9]) { return epipolar_constraint_pair(p, e).x; }

// a·x + b·y + c, compensated (one row of E times a homogeneous point), as a float pair.
vec2 dot3_pair(float a, float b, float c, float x, float y) {
  vec2 acc = two_product(a, x);
  acc = dot2_add(acc, two_product(b, y));
  acc = dot2_add(acc, vec2(c, 0.0));
  return fast_two_sum(acc.x, acc.y);
}

#endif
