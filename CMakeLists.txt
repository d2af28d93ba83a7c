cmake_minimum_required(VERSION 3.25)
project(oanet_vk VERSION 0.2.0 LANGUAGES C CXX)  # `oanet --version` (cmake/version.cmake)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Every internal static library is linked into the installed shared library oanet_vk (api/).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(OANET_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(OANET_BUILD_TESTS "Build the test suite (needs GoogleTest)" ON)
add_compile_options(-Wall -Wextra -Wpedantic)
if(OANET_WERROR)
  add_compile_options(-Werror)
endif()
# GCC 12's -Wrestrict misfires inside libstdc++'s std::string at -O3 (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()

# Sanitized builds (tools/sanitize.sh, tools/fuzz.sh): every library instrumented, so a report
# points into our code and not only at the harness.
option(OANET_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(OANET_FUZZ "Also build the libFuzzer harnesses in fuzz/ (needs clang)" OFF)
if(OANET_SANITIZE OR OANET_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(OANET_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Threads REQUIRED)
find_package(Vulkan REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)  # CRC-32 of the HDF5 files written (host/core/hdf5_checksum.h)
find_package(PNG REQUIRED)   # images checked before decoding (host/data/image_file.h)
find_package(JPEG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBEXIF REQUIRED IMPORTED_TARGET libexif)  # a photo's focal (host/match)
if(OANET_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
find_package(CLI11 2.1 REQUIRED)          # the oanet command line (tools/cli/args.h)
find_package(nlohmann_json 3.11 REQUIRED)  # tests parse every JSON output
find_package(SQLite3 REQUIRED)             # COLMAP's feature database (host/colmap)
# Data-parallel training (`mpirun -np R oanet train`, docs/parallel.md): AUTO uses MPI when found.
set(OANET_MPI AUTO CACHE STRING "Build with MPI for multi-rank training: ON, OFF or AUTO")
if(OANET_MPI STREQUAL "ON")
  find_package(MPI REQUIRED COMPONENTS C)
elseif(NOT OANET_MPI STREQUAL "OFF")
  find_package(MPI QUIET COMPONENTS C)
endif()
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

include(cmake/shaders.cmake)
include(cmake/models.cmake)  # OANET_DEFAULT_MODEL, OANET_SHIPPED_MODELS

# One library per folder; dependencies run one way (see docs/architecture.md).
add_subdirectory(base)
add_subdirectory(shaders)
add_subdirectory(runtime)
add_subdirectory(host)
add_subdirectory(layers)
add_subdirectory(backends)
add_subdirectory(tools)
add_subdirectory(api)
add_subdirectory(python)  # the Python module (-DOANET_PYTHON)
if(OANET_FUZZ)
  add_subdirectory(fuzz)
endif()

include(cmake/install.cmake)

if(OANET_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
