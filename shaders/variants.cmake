# Shader variants: the same source compiled with other -D defines (one build rule each).
oanet_add_shader(matmul_bias ${CMAKE_CURRENT_SOURCE_DIR}/matmul.comp DEFINES HAS_BIAS=1)
oanet_add_shader(matmul_compensated ${CMAKE_CURRENT_SOURCE_DIR}/matmul.comp DEFINES COMPENSATED=1)
oanet_add_shader(matmul_compensated_divided ${CMAKE_CURRENT_SOURCE_DIR}/matmul.comp
                 DEFINES COMPENSATED=1 COL_DIVISOR=1)
oanet_add_shader(matmul_compensated_bias ${CMAKE_CURRENT_SOURCE_DIR}/matmul.comp
                 DEFINES COMPENSATED=1 HAS_BIAS=1)
