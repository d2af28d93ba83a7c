// A read-only float map of a kernel, read as single elements and as aligned quads:
//   READ_ONLY_MAP(name, at)        declares it at binding |at|
//   ELEMENT(name, i)               element i of the bound range
//   QUAD(name, q)                  elements 4q … 4q+3 (the range 16-byte aligned; the host checks)
// With TEXEL_OPERANDS (the *_texel twins of a shader) the map is a uniform texel buffer of RGBA32F
// quads, read by texelFetch, an element as a component of its quad (the host views float16 maps as
// RGBA16F, read as floats just the same); otherwise a storage buffer, of float16 elements in the
// HALF_MAPS variants (common/map_element.glsl), read as floats.
// On CPU devices a texel fetch is a vector gather, where a storage-buffer load inside a loop is a
// loop over the lanes with a bounds check per lane (docs/PERFORMANCE.md); the host binds the twin
// only where the device can read such texel buffers (runtime/graph.h: texel_bindable).
#ifndef OANET_READ_ONLY_MAP_GLSL
#define OANET_READ_ONLY_MAP_GLSL

#include "common/map_element.glsl"

#ifdef TEXEL_OPERANDS
#define READ_ONLY_MAP(name, at) layout(set = 0, binding = at) uniform samplerBuffer name##_texels;
#define QUAD(name, q) texelFetch(name##_texels, int(q))
#define ELEMENT(name, i) QUAD(name, (i) / 4u)[(i) % 4u]
#else
#define READ_ONLY_MAP(name, at)                                                      \
  layout(set = 0, binding = at) readonly buffer name##_elements { map_t name##_1[]; }; \
  layout(set = 0, binding = at) readonly buffer name##_quads { map4_t name##_4[]; };
#define QUAD(name, q) vec4(name##_4[q])
#define ELEMENT(name, i) float(name##_1[i])
#endif

#endif
