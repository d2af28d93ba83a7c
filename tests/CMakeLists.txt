include(GoogleTest)

# Shared test helpers (seeded random data, relative-error comparison, fixture paths).
file(GLOB support_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(oanet_test_support STATIC ${support_sources})
list(JOIN OANET_SHIPPED_MODELS "," shipped_model_names)  # a ';' would split the definition
target_include_directories(oanet_test_support PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(oanet_test_support PUBLIC oanet_core GTest::gtest)
target_compile_definitions(oanet_test_support PUBLIC
  OANET_TEST_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  OANET_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
  OANET_MODELS_DIR="${CMAKE_SOURCE_DIR}/models"
  OANET_DEFAULT_MODEL="${OANET_DEFAULT_MODEL}"  # names in OANET_MODELS_DIR (cmake/models.cmake)
  OANET_SHIPPED_MODELS="${shipped_model_names}"
  OANET_TOOLS_DIR="${CMAKE_SOURCE_DIR}/tools"
  OANET_FUZZ_REGRESSIONS_DIR="${CMAKE_SOURCE_DIR}/fuzz/regressions"
  OANET_CLI_PATH="$<TARGET_FILE:oanet>")

set(OANET_TEST_CACHE_DIR ${CMAKE_BINARY_DIR}/test_cache)

# oanet_test_suite(<folder> LABEL cpu|vulkan LIBS ...): tests/<folder>/test_*.cpp -> one binary.
function(oanet_test_suite folder)
  cmake_parse_arguments(ARG "" "LABEL" "LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/test_*.cpp)
  if(NOT sources)
    return()
  endif()
  set(target test_${folder})
  add_executable(${target} ${sources})
  target_link_libraries(${target} PRIVATE oanet_test_support ${ARG_LIBS} GTest::gtest_main)
  # Vulkan suites run under VK_LAYER_KHRONOS_validation with synchronization validation
  # (runtime/context.h); tests/support/vulkan_test_context.h fails a test on any message. The
  # matmul tuning cache of every suite (oanet bench matmul tunes) lives in the build tree.
  # (Two properties, each with one value: gtest_discover_tests splits a list value.)
  set(environment ENVIRONMENT_MODIFICATION OANET_CACHE_DIR=set:${OANET_TEST_CACHE_DIR})
  if(ARG_LABEL STREQUAL "vulkan")
    list(APPEND environment ENVIRONMENT OANET_VALIDATION=1)
  endif()
  gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${ARG_LABEL} ${environment})
endfunction()

oanet_test_suite(base      LABEL cpu    LIBS oanet_base)
oanet_test_suite(core      LABEL cpu    LIBS oanet_core)
oanet_test_suite(geometry  LABEL cpu    LIBS oanet_geometry oanet_reference)  # fixture losses need the classification loss
oanet_test_suite(reference LABEL cpu    LIBS oanet_reference)
oanet_test_suite(cpu       LABEL cpu    LIBS oanet_cpu)
oanet_test_suite(data      LABEL cpu    LIBS oanet_data oanet_eval)  # RealDump checks a pose
oanet_test_suite(colmap    LABEL cpu    LIBS oanet_colmap)
oanet_test_suite(eval      LABEL cpu    LIBS oanet_eval oanet_data oanet_train)
oanet_test_suite(runtime   LABEL vulkan LIBS oanet_runtime)
oanet_test_suite(layers    LABEL vulkan LIBS oanet_layers oanet_reference)
# The backend factory, device auto and model loading, and the Vulkan network's parity on the
# fixtures.
oanet_test_suite(backends  LABEL vulkan LIBS oanet_backends oanet_train nlohmann_json::nlohmann_json)
# The variants built for tests only (shaders/variants.txt: the emulated cooperative matmul), as
# objects, so that their static initializers register them.
foreach(suite IN ITEMS test_runtime test_layers test_backends)
  if(TARGET ${suite})
    target_link_libraries(${suite} PRIVATE oanet_testing_shaders)
  endif()
endforeach()
oanet_test_suite(cli       LABEL cpu    LIBS oanet_cli nlohmann_json::nlohmann_json)
oanet_test_suite(match LABEL cpu LIBS oanet_match oanet_train oanet_layers)  # tiny models; Vulkan skips without a device
oanet_test_suite(train     LABEL cpu    LIBS oanet_train oanet_layers nlohmann_json::nlohmann_json)  # Vulkan tests skip without a device; eval JSON parsed
# Data-parallel training: unit tests, and mpirun-launched oanet train on lavapipe (skipped in a build
# without MPI).
oanet_test_suite(parallel  LABEL vulkan LIBS oanet_parallel oanet_data nlohmann_json::nlohmann_json)
if(TARGET test_parallel)
  add_dependencies(test_parallel oanet)
  if(MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
    target_compile_definitions(test_parallel PRIVATE OANET_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
endif()
# oanet::Matcher through the shared library, and the installed package built against by
# examples/ (the install test runs cmake --install on this build tree).
oanet_test_suite(api       LABEL cpu    LIBS oanet_api oanet_train nlohmann_json::nlohmann_json
  PkgConfig::LIBEXIF)  # tests/support/exif_jpeg.h writes EXIF with libexif
if(TARGET test_api)
  add_dependencies(test_api oanet oanet_api)
  target_compile_definitions(test_api PRIVATE OANET_BUILD_DIR="${CMAKE_BINARY_DIR}"
    OANET_SOURCE_DIR="${CMAKE_SOURCE_DIR}" OANET_CMAKE_COMMAND="${CMAKE_COMMAND}")
endif()
if(TARGET test_train)
  add_dependencies(test_train oanet)  # the kill-at-any-moment checkpoint test runs oanet train
endif()
foreach(suite IN ITEMS test_cli test_backends)  # these run oanet (commands, device auto's choice)
  if(TARGET ${suite})
    add_dependencies(${suite} oanet)
  endif()
endforeach()
if(TARGET test_colmap)
  target_link_libraries(test_colmap PRIVATE oanet_train)  # tiny checkpoints
endif()
foreach(suite IN ITEMS test_data test_eval test_colmap)  # these run oanet (DataCommands, eval, colmap)
  if(TARGET ${suite})
    add_dependencies(${suite} oanet)
    target_link_libraries(${suite} PRIVATE nlohmann_json::nlohmann_json)  # JSON reports parsed
  endif()
endforeach()

# The runtime suite once more with lavapipe's 128-bit vectors, i.e. subgroup size 4 instead of 8:
# kernels must not assume a subgroup size (other drivers ignore the variable).
if(TARGET test_runtime)
  add_test(NAME runtime_suite_subgroup_4 COMMAND test_runtime)
  set_tests_properties(runtime_suite_subgroup_4 PROPERTIES LABELS vulkan
    ENVIRONMENT "LP_NATIVE_VECTOR_WIDTH=128;OANET_VALIDATION=1;OANET_CACHE_DIR=${OANET_TEST_CACHE_DIR}")
endif()

# The layer kernels and the tiny parity fixture once more with lavapipe's 512- and 1024-bit vectors,
# i.e. subgroups 16 and 32, nearer the sizes GPUs run (32, 64). They share the suite's tuning cache
# (the device's key does not change with the width, and a cached choice the width cannot run is
# re-tuned), so no run times the matmul again. With them the forward over rows padded to quads
# against packed rows (test_padded_rows.cpp), which holds only while the kernels' splits agree.
set(layer_kernel_tests "*Kernels.*:*LayerTest.*:ChannelCopyElements.*:*PaddedRows*")
foreach(subgroup IN ITEMS 16 32)
  math(EXPR vector_bits "${subgroup} * 32")
  set(environment
      "LP_NATIVE_VECTOR_WIDTH=${vector_bits};OANET_VALIDATION=1;OANET_CACHE_DIR=${OANET_TEST_CACHE_DIR}")
  if(TARGET test_layers)
    add_test(NAME layer_kernels_subgroup_${subgroup}
             COMMAND test_layers --gtest_filter=${layer_kernel_tests})
    set_tests_properties(layer_kernels_subgroup_${subgroup} PROPERTIES LABELS vulkan
                         ENVIRONMENT "${environment}")
  endif()
  if(TARGET test_backends)
    # The fast mode to its noise floor: its train/grads/weights_iter.0 missed the strict 3x rule
    # at subgroup 32 (7.82e-2 against 6.94e-2, inside the one-ulp floor of 7.84e-2; measured
    # 2026-12-24/25); with DiffPool's product on e's float, 3.19e-2 at 8, 16 and 32 and 2.49e-3
    # at 4 (2026-12-25): inside the rule, which another rounding order can still cross.
    add_test(NAME parity_tiny_subgroup_${subgroup}
             COMMAND test_backends
                     --gtest_filter=VulkanTest.ParityTinyFixture:VulkanTest.ParityTinyFixtureHalf*:VulkanTest.ParityTinyFixtureFastWithinTheNoiseFloor)
    set_tests_properties(parity_tiny_subgroup_${subgroup} PROPERTIES LABELS vulkan
                         ENVIRONMENT "${environment}")
  endif()
endforeach()

# `oanet check-parity --device vulkan` on the shipped tiny fixture (the Vulkan network vs the
# published model's float64 answers, tolerances as the fixture README states).
add_test(NAME cli.check_parity_vulkan_tiny
         COMMAND oanet check-parity ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/tiny_C32_K16_seed2_B2_N200.h5
                 --device vulkan)
set_tests_properties(cli.check_parity_vulkan_tiny PROPERTIES LABELS vulkan
                     ENVIRONMENT "OANET_VALIDATION=1;OANET_CACHE_DIR=${OANET_TEST_CACHE_DIR}")
