# The installed library: oanet_vk::oanet, libraries/header include/oanet/matcher.h. One shared
# library with every internal static library linked in and their symbols kept local
# (--exclude-libs), so a consumer needs no other package and sees only the public header.
# It loads and runs a model through backends/ (model_loading.h), as `oanet match` does; no CLI
# code is linked.
add_library(oanet_api SHARED matcher.cpp devices.cpp)
add_library(oanet_vk::oanet ALIAS oanet_api)
set_target_properties(oanet_api PROPERTIES OUTPUT_NAME oanet_vk EXPORT_NAME oanet
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_include_directories(oanet_api PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_compile_features(oanet_api PUBLIC cxx_std_17)
target_link_libraries(oanet_api PRIVATE oanet_backends oanet_match)
target_link_options(oanet_api PRIVATE LINKER:--exclude-libs,ALL LINKER:--no-undefined)
