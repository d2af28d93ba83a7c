# Every shaders/*.comp is compiled; variants (same source, other -D defines) are listed in
# variants.cmake. The result is the oanet_shaders library (embedded SPIR-V + ShaderId enum).
file(GLOB shader_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.comp)
foreach(src IN LISTS shader_sources)
  get_filename_component(stem ${src} NAME_WE)
  oanet_add_shader(${stem} ${src})
endforeach()
include(${CMAKE_CURRENT_SOURCE_DIR}/variants.cmake OPTIONAL)

oanet_write_shader_registry()
get_property(shader_headers GLOBAL PROPERTY OANET_SHADER_HEADERS)
add_library(oanet_shaders STATIC ${OANET_SHADER_GEN_DIR}/shader_registry.cpp ${shader_headers})
target_include_directories(oanet_shaders PUBLIC ${OANET_SHADER_GEN_DIR})
