#version 450
// Float32-accumulating weighted eight-point Gram matrix (formula and bindings in
// net/gram_forward.glsl); for devices without shaderFloat64.
#extension GL_GOOGLE_include_directive : require
#include "net/gram_forward.glsl"
