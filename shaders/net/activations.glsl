// Scalar activations shared by the network kernels, written for accuracy over the whole float
// range (the GLSL built-ins' precision is implementation-defined, and tanh(x) by (e^x − e^−x)/(…)
// overflows on some drivers).
#ifndef OANET_ACTIVATIONS_GLSL
#define OANET_ACTIVATIONS_GLSL

#include "net/float_pair.glsl"

// e^(z − m) for z ≤ m as an unevaluated float pair hi + lo, accurate to about 2⁻²⁹ relative (so
// that products with it can be as accurate as in double; rounded to a float, hi is within 0.5 ulp
// plus that). Why not the built-in exp: its precision is implementation-defined (3 + 2|x| ulp in
// the GLSL spec), and in float z − m itself rounds by up to |z − m|·2⁻²⁴, which e^x turns into that
// relative error; the pooling products of later stages amplify both (docs/numerics.md).
//   z − m = d + d_err exactly (TwoSum); d = n·ln2 + r, |r| ≲ ln2/2 (Cody–Waite: ln2 split so that
//   n·ln2_hi and d − n·ln2_hi are exact, the second step's product and rounding kept by
//   TwoProduct and Fast2Sum); e^r = 1 + r + r²/2 + r³·q(r) with q the Taylor series to r⁵/8!
//   (truncation ~2e-10, q's float rounding ~4e-10), the three leading terms added error-free and
//   everything small into lo;
//   then both halves scaled by 2ⁿ. No fma: Vulkan may split it (compensated.glsl).
vec2 exp_of_difference(float z, float m) {
  const vec2 d = two_sum(z, -m);
  if (d.x < -104.0) return vec2(0.0);  // e^-104 is below the smallest float
  const float n = round(d.x * 1.4426950408889634);
  precise float r1 = d.x - n * 0.693145751953125;  // both steps exact
  const vec2 t = two_product(n, 1.428606765330187e-06);
  precise float r = r1 - t.x;
  precise float r_lo = (((r1 - r) - t.x) - t.y) + d.y;
  float q = 1.0 / 40320.0;
  q = q * r + 1.0 / 5040.0;
  q = q * r + 1.0 / 720.0;
  q = q * r + 1.0 / 120.0;
  q = q * r + 1.0 / 24.0;
  q = q * r + 1.0 / 6.0;
  const vec2 square = two_product(r, r);
  precise float p = square.x;
  precise float p_err = square.y;
  precise float half_p = 0.5 * p;
  precise float s1 = 1.0 + r;  // |r| < 1: Fast2Sum
  precise float e1 = (1.0 - s1) + r;
  precise float s2 = s1 + half_p;  // s1 > |half_p|
  precise float e2 = (s1 - s2) + half_p;
  // e^(r + r_lo) = e^r (1 + r_lo) to r_lo²/2 (< 2e-11: |r_lo| ≲ 2⁻²⁴·|z − m|, from the TwoSum).
  precise float cubic = (p * r) * q;
  precise float small_terms = cubic + 0.5 * p_err + e1 + e2 + r_lo * (s2 + cubic);
  precise float hi = s2 + small_terms;
  precise float lo = (s2 - hi) + small_terms;
  const int k = int(n);
  return vec2(ldexp(hi, k), ldexp(lo, k));
}

// tanh(x) for x ≥ 0 to about 0.5 ulp everywhere (the eight-point weights, which set E): a Taylor
// series near 0 (where 1 − e^{−2x} cancels), beyond it (1 − e^{−2x}) / (1 + e^{−2x}) in float
// pairs from exp_of_difference (e^{−2x} cannot overflow), the quotient corrected by its remainder.
float tanh_nonnegative(float x) {
  if (x < 0.0625) {
    const float x2 = x * x;
    return x * (1.0 + x2 * (-1.0 / 3.0 + x2 * (2.0 / 15.0 + x2 * (-17.0 / 315.0))));
  }
  const vec2 e = exp_of_difference(-2.0 * x, 0.0);
  const vec2 num = pair_add(vec2(1.0, 0.0), vec2(-e.x, -e.y));
  const vec2 den = pair_add(vec2(1.0, 0.0), e);
  const float q = num.x / den.x;
  const vec2 qd = pair_mul(vec2(q, 0.0), den);
  const vec2 remainder = pair_add(num, vec2(-qd.x, -qd.y));
  precise float corrected = q + remainder.x / den.x;
  return corrected;
}

// The eight-point weight w = relu(tanh(z)).
float relu_tanh(float z) { return z > 0.0 ? tanh_nonnegative(z) : 0.0; }

// dw/dz = [z > 0] · (1 − tanh²z); 0 at z = 0 (the relu subgradient PyTorch uses).
float relu_tanh_derivative(float z) {
  if (!(z > 0.0)) return 0.0;
  const float t = tanh_nonnegative(z);
  return (1.0 - t) * (1.0 + t);
}

// σ(x) = 1 / (1 + e^{−x}) without overflow for either sign.
float sigmoid(float x) {
  if (x >= 0.0) return 1.0 / (1.0 + exp(-x));
  const float e = exp(x);
  return e / (1.0 + e);
}

// softplus(x) = log(1 + e^x) without overflow.
float softplus(float x) { return max(x, 0.0) + log(1.0 + exp(-abs(x))); }

// The published per-point classification loss ℓ(z) = −log(σ(z) + ε), ε = 2.220446049250313e-16,
// evaluated as −logaddexp(log σ(z), log ε) so that σ(z) never rounds to 0 (the CPU reference's
// form: it keeps the published cap ℓ ≤ −log ε ≈ 36.04).
const float kLogClassificationEps = -36.04365338911715;
float neg_log_sigmoid_eps(float z) {
  const float a = -softplus(-z);  // log σ(z)
  const float m = max(a, kLogClassificationEps);
  return -(m + log(1.0 + exp(-abs(a - kLogClassificationEps))));
}
// dℓ/dz = −σ(z) σ(−z) / (σ(z) + ε).
float neg_log_sigmoid_eps_derivative(float z) {
  const float s = sigmoid(z);
  return -s * sigmoid(-z) / (s + 2.220446049250313e-16);
}

#endif
