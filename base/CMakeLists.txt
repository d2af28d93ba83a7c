# Below runtime/ and host/: the error types and checks every library throws, the durable write
# every file goes through, and the version of the build.
oanet_folder_library(oanet_base base)
include(${CMAKE_SOURCE_DIR}/cmake/version.cmake)
target_include_directories(oanet_base PRIVATE ${OANET_VERSION_DIR})
