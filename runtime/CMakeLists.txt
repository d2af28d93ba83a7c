# The Vulkan runtime. Knows nothing about OANet.
# libvulkan is opened at run time (runtime/vulkan_loader.cpp), not linked: a machine without the
# Vulkan loader still starts every binary, and the runtime reports which Debian package is missing.
oanet_folder_library(oanet_runtime runtime DEPS oanet_base oanet_shaders Vulkan::Headers
  ${CMAKE_DL_LIBS} Threads::Threads nlohmann_json::nlohmann_json)
# Vulkan structs are initialised as {VK_STRUCTURE_TYPE_...} with the rest zeroed, on purpose.
target_compile_options(oanet_runtime PRIVATE -Wno-missing-field-initializers)
