// The fast mode's [InstanceNorm →] BatchNorm → ReLU chain of one (b, g) row as the affine map
// y = relu(a·x + s): included by norm_affine_forward.comp and instance_norm_moments_forward.comp
// (the map of an eval forward, with the row's statistics), so that both write the same floats;
// `precise` keeps a compiler from fusing either one's products into its sums differently.
#ifndef OANET_CHAIN_AFFINE_GLSL
#define OANET_CHAIN_AFFINE_GLSL

// (a, s) from the BatchNorm statistics (mu_bn, var_bn: the batch's, or the running ones) and, with
// |has_in|, the row's InstanceNorm mean and biased variance.
vec2 chain_affine(float gamma, float beta, float mu_bn, float var_bn, float bn_eps, bool has_in,
                  float in_mean, float in_var, float in_eps) {
  precise float scale_bn = gamma * inversesqrt(var_bn + bn_eps);
  precise float a = scale_bn, s = beta - scale_bn * mu_bn;
  if (has_in) {
    a = scale_bn * inversesqrt(in_var + in_eps);
    s -= a * in_mean;
  }
  return vec2(a, s);
}

#endif
