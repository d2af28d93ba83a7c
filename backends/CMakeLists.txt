# What runs a model, for the CLI and the installed library alike: the backend factory (device and
# precision → ModelBackend) with device auto's timing, a checkpoint loaded to match with, the
# devices document and the Vulkan parity run. Throws the project's errors; only tools/cli maps
# them to exit codes.
oanet_folder_library(oanet_backends backends DEPS oanet_layers oanet_reference oanet_cpu oanet_match
  oanet_train nlohmann_json::nlohmann_json)
