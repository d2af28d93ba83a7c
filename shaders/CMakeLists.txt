# Every shaders/<owner>/*.comp is compiled: runtime/ holds the runtime's generic kernels (matmul, the
# device ceiling), net/ the OANet kernels recorded by layers/; common/ and net/ hold the GLSL they
# include. Variants (the same source with other -D defines) are listed below. The result is the
# oanet_shaders library (embedded SPIR-V + ShaderId enum; stems are unique across folders).
foreach(owner IN ITEMS runtime net)
  file(GLOB shader_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${owner}/*.comp)
  list(FILTER shader_sources EXCLUDE REGEX "/matmul_cooperative\\.comp$")  # variants only, below
  foreach(src IN LISTS shader_sources)
    get_filename_component(stem ${src} NAME_WE)
    oanet_add_shader(${stem} ${src})
  endforeach()
endforeach()

# matmul: each variant, its twin for the register-blocked family that shares A through subgroup
# shuffles (matmul*_subgroup: needs subgroup ballot, vote and shuffle, so a separate module), and
# the texel twins of both (matmul*_texel: operands bound as uniform texel buffers).
set(matmul_source ${CMAKE_CURRENT_SOURCE_DIR}/runtime/matmul.comp)
foreach(variant IN ITEMS "" "bias;HAS_BIAS=1" "affine_relu;B_AFFINE_RELU=1"
                         "bias_affine_relu;HAS_BIAS=1;B_AFFINE_RELU=1"
                         "bias_affine_relu_residual;HAS_BIAS=1;B_AFFINE_RELU=1;ADDEND=1"
                         "compensated;COMPENSATED=1" "divided;COL_DIVISOR=1"
                         "compensated_divided;COMPENSATED=1;COL_DIVISOR=1"
                         "compensated_bias;COMPENSATED=1;HAS_BIAS=1")
  set(suffix "")
  list(POP_FRONT variant suffix)
  set(name matmul)
  if(suffix)
    set(name matmul_${suffix})
    oanet_add_shader(${name} ${matmul_source} DEFINES ${variant})
  endif()
  oanet_add_shader(${name}_subgroup ${matmul_source} DEFINES ${variant} SUBGROUP_A=1)
  oanet_add_shader(${name}_texel ${matmul_source} DEFINES ${variant} TEXEL_OPERANDS=1)
  oanet_add_shader(${name}_subgroup_texel ${matmul_source}
                   DEFINES ${variant} SUBGROUP_A=1 TEXEL_OPERANDS=1)
endforeach()

# The writers of --precision half's float16 maps (HALF_C: the forward convs and pooling products),
# texel twins only: half mode reads every float16 operand through RGBA16F views.
foreach(variant IN ITEMS "bias;HAS_BIAS=1" "bias_affine_relu;HAS_BIAS=1;B_AFFINE_RELU=1"
                         "bias_affine_relu_residual;HAS_BIAS=1;B_AFFINE_RELU=1;ADDEND=1"
                         "divided;COL_DIVISOR=1")
  list(POP_FRONT variant suffix)
  oanet_add_shader(matmul_${suffix}_half_texel ${matmul_source}
                   DEFINES ${variant} HALF_C=1 TEXEL_OPERANDS=1)
  oanet_add_shader(matmul_${suffix}_half_subgroup_texel ${matmul_source}
                   DEFINES ${variant} HALF_C=1 SUBGROUP_A=1 TEXEL_OPERANDS=1)
endforeach()

# The cooperative-matrix twins of those writers (runtime/matmul_cooperative.h; not the divided
# one): on VK_NV_cooperative_matrix fragments, and emulated in plain GLSL for testing anywhere.
foreach(variant IN ITEMS "bias" "bias_affine_relu;B_AFFINE_RELU=1"
                         "bias_affine_relu_residual;B_AFFINE_RELU=1;ADDEND=1")
  list(POP_FRONT variant suffix)
  set(cooperative_source ${CMAKE_CURRENT_SOURCE_DIR}/runtime/matmul_cooperative.comp)
  oanet_add_shader(matmul_${suffix}_half_cooperative ${cooperative_source}
                   DEFINES ${variant} NV_FRAGMENTS=1)
  oanet_add_shader(matmul_${suffix}_half_cooperative_emulated ${cooperative_source}
                   DEFINES ${variant})
endforeach()

# The row kernels whose loops read maps, the block transpose and the pooling softmaxes: texel twins
# (TEXEL_OPERANDS, common/read_only_map.glsl).
foreach(stem IN ITEMS norm_relu_backward_input norm_relu_backward_params norm_affine_forward
                     instance_norm_moments_forward
                     conv_backward_bias transpose_blocks_forward diff_pool_softmax_forward
                     diff_pool_softmax_backward_input diff_unpool_softmax_forward
                     diff_unpool_softmax_backward_input)
  oanet_add_shader(${stem}_texel ${CMAKE_CURRENT_SOURCE_DIR}/net/${stem}.comp
                   DEFINES TEXEL_OPERANDS=1)
endforeach()

# The copies of --precision half's float16 maps (HALF_MAPS, common/map_element.glsl).
foreach(stem IN ITEMS transpose_forward transpose_blocks_forward concat_forward)
  oanet_add_shader(${stem}_half ${CMAKE_CURRENT_SOURCE_DIR}/net/${stem}.comp DEFINES HALF_MAPS=1)
endforeach()

oanet_write_shader_registry()
get_property(shader_headers GLOBAL PROPERTY OANET_SHADER_HEADERS)
add_library(oanet_shaders STATIC ${OANET_SHADER_GEN_DIR}/shader_registry.cpp ${shader_headers})
target_include_directories(oanet_shaders PUBLIC ${OANET_SHADER_GEN_DIR})
