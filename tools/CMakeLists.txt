# The oanet command-line tool; the README's build puts it at build/oanet.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(oanet ${cli_sources})
target_link_libraries(oanet PRIVATE oanet_layers oanet_reference oanet_data oanet_eval
  oanet_train)
set_target_properties(oanet PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
