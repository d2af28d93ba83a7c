# Every shaders/<owner>/*.comp is compiled: runtime/ holds the runtime's generic kernels (matmul, the
# device ceiling), net/ the OANet kernels recorded by layers/; common/ and net/ hold the GLSL they
# include. Variants (the same source with other -D defines) are listed below. The result is the
# oanet_shaders library (embedded SPIR-V + ShaderId enum; stems are unique across folders).
foreach(owner IN ITEMS runtime net)
  file(GLOB shader_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${owner}/*.comp)
  foreach(src IN LISTS shader_sources)
    get_filename_component(stem ${src} NAME_WE)
    oanet_add_shader(${stem} ${src})
  endforeach()
endforeach()

set(matmul_source ${CMAKE_CURRENT_SOURCE_DIR}/runtime/matmul.comp)
oanet_add_shader(matmul_bias ${matmul_source} DEFINES HAS_BIAS=1)
oanet_add_shader(matmul_bias_affine_relu ${matmul_source} DEFINES HAS_BIAS=1 B_AFFINE_RELU=1)
oanet_add_shader(matmul_compensated ${matmul_source} DEFINES COMPENSATED=1)
oanet_add_shader(matmul_compensated_divided ${matmul_source} DEFINES COMPENSATED=1 COL_DIVISOR=1)
oanet_add_shader(matmul_compensated_bias ${matmul_source} DEFINES COMPENSATED=1 HAS_BIAS=1)

oanet_write_shader_registry()
get_property(shader_headers GLOBAL PROPERTY OANET_SHADER_HEADERS)
add_library(oanet_shaders STATIC ${OANET_SHADER_GEN_DIR}/shader_registry.cpp ${shader_headers})
target_include_directories(oanet_shaders PUBLIC ${OANET_SHADER_GEN_DIR})
