# The shipped models (docs/models.md), defined here alone. The default is what `oanet match`,
# `oanet eval` and oanet::Matcher run without a checkpoint (host/match/default_model.cpp, whose
# paths host/CMakeLists.txt builds from it); every shipped model is installed beside it
# (cmake/install.cmake), so that `oanet match` finds the fundamental-mode one in the default's
# folder for the pairs without K; the tests check each (tests/CMakeLists.txt).
set(OANET_DEFAULT_MODEL oanet_v2_essential.h5)
set(OANET_SHIPPED_MODELS oanet_v2_essential.h5 oanet_v2_fundamental.h5)
if(NOT OANET_DEFAULT_MODEL IN_LIST OANET_SHIPPED_MODELS)
  message(FATAL_ERROR "OANET_DEFAULT_MODEL ${OANET_DEFAULT_MODEL} is not in OANET_SHIPPED_MODELS")
endif()
foreach(model IN LISTS OANET_SHIPPED_MODELS)
  if(NOT EXISTS ${CMAKE_SOURCE_DIR}/models/${model})
    message(FATAL_ERROR "the shipped model models/${model} is missing (cmake/models.cmake)")
  endif()
endforeach()
