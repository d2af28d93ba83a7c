# The OANet network on the Vulkan runtime. Holds no raw Vk* handles.
oanet_folder_library(oanet_layers layers DEPS oanet_runtime oanet_net_shaders oanet_geometry
  oanet_parallel)
