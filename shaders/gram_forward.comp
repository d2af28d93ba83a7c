#version 450
// Weighted eight-point Gram matrix XwX per sample (formula and bindings in net/gram_forward.glsl).
#extension GL_GOOGLE_include_directive : require
#include "net/gram_forward.glsl"
