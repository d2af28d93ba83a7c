# The installed library: oanet_vk::oanet, libraries/header include/oanet/matcher.h. One shared
# library with every internal static library linked in and their symbols kept local
# (--exclude-libs), so a consumer needs no other package and sees only the public header.
# It uses the CLI's model opening (tools/cli/match_model.h, backend_factory.h) so that a Matcher
# opens and runs a model exactly as `oanet match` does.
add_library(oanet_api SHARED matcher.cpp devices.cpp)
add_library(oanet_vk::oanet ALIAS oanet_api)
set_target_properties(oanet_api PROPERTIES OUTPUT_NAME oanet_vk EXPORT_NAME oanet
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_include_directories(oanet_api PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_compile_features(oanet_api PUBLIC cxx_std_17)
target_link_libraries(oanet_api PRIVATE oanet_cli oanet_match)
# --as-needed: the library never starts ranks, so MPI (linked by oanet_cli) stays out of it.
target_link_options(oanet_api PRIVATE LINKER:--exclude-libs,ALL LINKER:--no-undefined LINKER:--as-needed)
