# What `oanet --version` prints: project(VERSION) and the git commit of the source tree when cmake
# configured it ("unknown" outside a git checkout, "-dirty" when tracked files differ from HEAD).
# Re-run cmake to refresh the commit. Sets OANET_VERSION_DIR, the folder of oanet_version.h.
set(OANET_GIT_COMMIT unknown)
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short HEAD
                  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                  RESULT_VARIABLE not_a_checkout OUTPUT_VARIABLE commit
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT not_a_checkout)
    set(OANET_GIT_COMMIT ${commit})
    execute_process(COMMAND ${GIT_EXECUTABLE} diff --quiet HEAD
                    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} RESULT_VARIABLE dirty ERROR_QUIET)
    if(dirty)
      string(APPEND OANET_GIT_COMMIT -dirty)
    endif()
  endif()
endif()
set(OANET_VERSION_DIR ${CMAKE_BINARY_DIR}/generated/version)
configure_file(${CMAKE_CURRENT_LIST_DIR}/oanet_version.h.in ${OANET_VERSION_DIR}/oanet_version.h
               @ONLY)
