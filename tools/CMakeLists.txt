# The oanet command-line tool; the README's build puts it at build/oanet. Every tools/cli/*.cpp but
# main.cpp is the oanet_cli library, so the tests link the code the tool runs.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
list(REMOVE_ITEM cli_sources ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cpp)
add_library(oanet_cli STATIC ${cli_sources})
target_include_directories(oanet_cli PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(oanet_cli PUBLIC oanet_backends oanet_layers oanet_reference oanet_data
  oanet_eval oanet_train oanet_match CLI11::CLI11)
target_link_libraries(oanet_cli PUBLIC oanet_colmap)  # dump --colmap, colmap-compare, colmap-verify
if(MPI_C_FOUND)
  target_link_libraries(oanet_cli PUBLIC MPI::MPI_C)
  # The C API only: mpi.h would otherwise pull in the removed C++ bindings.
  target_compile_definitions(oanet_cli PRIVATE OANET_HAVE_MPI=1 OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()

add_executable(oanet cli/main.cpp)
target_link_libraries(oanet PRIVATE oanet_cli)
set_target_properties(oanet PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
