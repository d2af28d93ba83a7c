# The kernels and their variants are listed in variants.txt (cmake/shaders.cmake compiles them):
# runtime/ holds the runtime's generic kernels (matmul, the device ceiling), net/ the OANet kernels
# recorded by layers/; common/ and net/ hold the GLSL they include. Libraries:
#   oanet_shader_table    the table types and lookup (kernel_table.h), the Feature enum
#   oanet_shaders         the runtime's kernels (runtime_kernels.h), linked by runtime/
#   oanet_net_shaders     the network's kernels (net_kernels.h), linked by layers/ only
#   oanet_testing_shaders the variants marked testing: objects linked into test binaries only
oanet_shader_tables(${CMAKE_CURRENT_SOURCE_DIR}/variants.txt)

add_library(oanet_shader_table STATIC kernel_table.cpp)
target_include_directories(oanet_shader_table PUBLIC ${OANET_SHADER_GEN_DIR} ${CMAKE_SOURCE_DIR})
add_library(oanet_shaders STATIC ${OANET_SHADER_SOURCES_runtime})
target_link_libraries(oanet_shaders PUBLIC oanet_shader_table)
add_library(oanet_net_shaders STATIC ${OANET_SHADER_SOURCES_net})
target_link_libraries(oanet_net_shaders PUBLIC oanet_shader_table)
add_library(oanet_testing_shaders OBJECT ${OANET_SHADER_SOURCES_testing})
target_link_libraries(oanet_testing_shaders PUBLIC oanet_shader_table)
