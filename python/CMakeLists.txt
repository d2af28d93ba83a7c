# The Python module oanet_vk (docs/python.md): pybind11 on the installed library oanet_vk::oanet.
# -DOANET_PYTHON=AUTO (default) builds it where pybind11 and the Python development files are
# found, ON requires them, OFF skips it. The interpreter is /usr/bin/python3 where it exists (the
# one Debian's python3-pybind11 and python3-numpy serve, whatever python3 is first on PATH);
# -DPython_EXECUTABLE=... picks another. The build tree's module is build/python/ (PYTHONPATH);
# cmake --install puts it in OANET_PYTHON_INSTALL_DIR under the prefix.
set(OANET_PYTHON AUTO CACHE STRING "Build the Python module oanet_vk: ON, OFF or AUTO")
set_property(CACHE OANET_PYTHON PROPERTY STRINGS AUTO ON OFF)
if(OANET_PYTHON STREQUAL "OFF")
  return()
endif()
if(OANET_PYTHON STREQUAL "ON")
  set(required REQUIRED)
endif()
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The interpreter the module is built for")
endif()
find_package(Python 3.8 COMPONENTS Interpreter Development.Module ${required})
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG ${required})
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "Python module oanet_vk: off (needs pybind11-dev, python3-pybind11 and "
                 "python3-dev; -DOANET_PYTHON=ON to require them)")
  return()
endif()
message(STATUS "Python module oanet_vk: on, for ${Python_EXECUTABLE} (${Python_VERSION})")

pybind11_add_module(oanet_python MODULE NO_EXTRAS module.cpp numpy_inputs.cpp results.cpp)
set_target_properties(oanet_python PROPERTIES OUTPUT_NAME oanet_vk
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(oanet_python PRIVATE oanet_vk::oanet)

# Where cmake --install puts it, relative to the prefix: lib/python3.X/dist-packages on Debian (on
# sys.path for the default prefix /usr/local), lib/python3.X/site-packages elsewhere. It finds
# liboanet_vk.so by a relative RPATH, so any --prefix works with PYTHONPATH=<prefix>/<this>.
execute_process(COMMAND ${Python_EXECUTABLE} -c
  "import sysconfig; print('dist' if 'dist-packages' in sysconfig.get_path('platlib') else 'site')"
  OUTPUT_VARIABLE packages OUTPUT_STRIP_TRAILING_WHITESPACE)
set(OANET_PYTHON_INSTALL_DIR
  ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/${packages}-packages
  CACHE STRING "Where cmake --install puts the Python module, relative to the prefix")
file(RELATIVE_PATH to_lib /${OANET_PYTHON_INSTALL_DIR} /${CMAKE_INSTALL_LIBDIR})
set_target_properties(oanet_python PROPERTIES INSTALL_RPATH "$ORIGIN/${to_lib}")

execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy, pytest"
  RESULT_VARIABLE no_pytest OUTPUT_QUIET ERROR_QUIET)
if(OANET_BUILD_TESTS AND no_pytest)
  message(STATUS "Python module tests: off (${Python_EXECUTABLE} lacks numpy or pytest: Debian "
                 "packages python3-numpy, python3-pytest)")
elseif(OANET_BUILD_TESTS)
  enable_testing()  # the top level enables it after this folder
  add_executable(parity_case tests/parity_case.cpp)  # test_filter_parity.py's fixture runs
  target_link_libraries(parity_case PRIVATE oanet_backends nlohmann_json::nlohmann_json)
  set_target_properties(parity_case PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
  # python/tests/test_*.py, each one ctest test run by pytest; a file with tests marked vulkan is
  # a second test labelled vulkan (run under the validation layer), the rest labelled cpu.
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  set(environment
    PYTHONPATH=${CMAKE_BINARY_DIR}/python
    PYTHONDONTWRITEBYTECODE=1  # no __pycache__ in the source tree
    OANET_CLI=$<TARGET_FILE:oanet>
    OANET_PARITY_CASE=$<TARGET_FILE:parity_case>
    OANET_BUILD_DIR=${CMAKE_BINARY_DIR}
    OANET_CMAKE_COMMAND=${CMAKE_COMMAND}
    OANET_CACHE_DIR=${CMAKE_BINARY_DIR}/test_cache)
  foreach(test IN LISTS tests)
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME python.${name}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider -m "not vulkan" ${test})
    set_tests_properties(python.${name} PROPERTIES LABELS cpu ENVIRONMENT "${environment}"
      SKIP_RETURN_CODE 5)  # pytest: no test collected
    file(STRINGS ${test} vulkan_marks REGEX "pytest\\.mark\\.vulkan")
    if(vulkan_marks)
      add_test(NAME python.${name}.vulkan
        COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider -m vulkan ${test})
      set_tests_properties(python.${name}.vulkan PROPERTIES LABELS vulkan
        ENVIRONMENT "${environment};OANET_VALIDATION=1")
    endif()
  endforeach()
endif()
