#version 450
// The float64-accumulating variant of gram_forward (see net/gram_forward.glsl): chosen by the
// host when the device has shaderFloat64.
#extension GL_GOOGLE_include_directive : require
#define GRAM_DOUBLE
#include "net/gram_forward.glsl"
