# `cmake --install`: bin/oanet, lib/liboanet_vk.so, include/oanet/*.h, share/oanet-vk/models and the CMake package
# (lib/cmake/oanet_vk), so that find_package(oanet_vk) gives oanet_vk::oanet (examples/); the Python module.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS oanet RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS oanet_api EXPORT oanet_vkTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/api/include/oanet DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The shipped models (cmake/models.cmake, docs/models.md) in one folder: the default of `oanet
# match` and oanet::Matcher, and the fundamental-mode one `oanet match` looks for beside it.
list(TRANSFORM OANET_SHIPPED_MODELS PREPEND ${CMAKE_SOURCE_DIR}/models/
  OUTPUT_VARIABLE shipped_models)
install(FILES ${shipped_models} DESTINATION ${CMAKE_INSTALL_DATADIR}/oanet-vk/models)

set(OANET_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/oanet_vk)
install(EXPORT oanet_vkTargets NAMESPACE oanet_vk:: DESTINATION ${OANET_PACKAGE_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/oanet_vkConfig.cmake.in
  ${CMAKE_BINARY_DIR}/oanet_vkConfig.cmake INSTALL_DESTINATION ${OANET_PACKAGE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/oanet_vkConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/oanet_vkConfig.cmake ${CMAKE_BINARY_DIR}/oanet_vkConfigVersion.cmake
  DESTINATION ${OANET_PACKAGE_DIR})
# The Python module (python/CMakeLists.txt) where it is built.
if(TARGET oanet_python)
  install(TARGETS oanet_python LIBRARY DESTINATION ${OANET_PYTHON_INSTALL_DIR})
endif()
