# The Vulkan runtime. Knows nothing about OANet.
oanet_folder_library(oanet_runtime runtime DEPS oanet_shaders Vulkan::Vulkan Threads::Threads)
