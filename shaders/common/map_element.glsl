// The element type of a kernel's stored maps: float, or float16 in the *_float16 variants
// (HALF_MAPS: the --precision half maps, read and written as float16_t storage; the including
// shader enables GL_EXT_shader_16bit_storage). Arithmetic stays float: convert with float() /
// vec4() as a value is loaded and with map_t() / map4_t() as it is stored (no-ops in float).
#ifndef OANET_MAP_ELEMENT_GLSL
#define OANET_MAP_ELEMENT_GLSL

#ifdef HALF_MAPS
#define map_t float16_t
#define map4_t f16vec4
#else
#define map_t float
#define map4_t vec4
#endif

#endif
