// Scalar activations shared by the network kernels, written for accuracy over the whole float
// range (the GLSL built-ins' precision is implementation-defined, and tanh(x) by (e^x − e^−x)/(…)
// overflows on some drivers).
#ifndef OANET_ACTIVATIONS_GLSL
#define OANET_ACTIVATIONS_GLSL

// tanh(x) for x ≥ 0 with a small relative error everywhere: a Taylor series near 0 (where
// 1 − e^{−2x} cancels), (1 − e^{−2x}) / (1 + e^{−2x}) beyond (e^{−2x} cannot overflow).
float tanh_nonnegative(float x) {
  if (x < 0.0625) {
    const float x2 = x * x;
    return x * (1.0 + x2 * (-1.0 / 3.0 + x2 * (2.0 / 15.0 + x2 * (-17.0 / 315.0))));
  }
  const float e = exp(-2.0 * x);
  return (1.0 - e) / (1.0 + e);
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
