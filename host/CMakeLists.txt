# Host-side numerics. No Vulkan here: a machine without a device builds and runs all of it.
oanet_folder_library(oanet_core host/core DEPS oanet_base Eigen3::Eigen HDF5::HDF5 Threads::Threads
  ZLIB::ZLIB)  # the checksum of HDF5 files (hdf5_checksum.h)
oanet_folder_library(oanet_geometry host/geometry DEPS oanet_core opencv_core opencv_calib3d)
oanet_folder_library(oanet_reference host/reference DEPS oanet_geometry OpenMP::OpenMP_CXX)
# The fast CPU network: the reference's model on layers whose products run on OpenBLAS (CBLAS).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OpenBLAS REQUIRED IMPORTED_TARGET openblas)
oanet_folder_library(oanet_cpu host/cpu DEPS oanet_reference PkgConfig::OpenBLAS)
# GCC will not if-convert a float comparison it must assume may trap, so the per-point loops with a
# ReLU mask would stay scalar; nothing here installs a floating-point trap handler, and the flag
# changes no result (no reassociation, no contraction).
target_compile_options(oanet_cpu PRIVATE -fno-trapping-math)
oanet_folder_library(oanet_data host/data DEPS oanet_geometry
  opencv_imgproc opencv_imgcodecs opencv_features2d PNG::PNG JPEG::JPEG)
# The ranks of data-parallel training as an interface (MPI itself is in tools/cli/mpi_ranks.cpp,
# so that only the oanet tool links it) and the replica that trains one shard.
oanet_folder_library(oanet_parallel host/parallel DEPS oanet_core)
oanet_folder_library(oanet_eval host/eval DEPS oanet_geometry opencv_calib3d)
oanet_folder_library(oanet_train host/train DEPS oanet_reference oanet_data oanet_eval oanet_parallel)
# COLMAP's camera models and sparse models: a reconstruction read into pairs and dumps; its
# feature database read and its two-view geometries written (SQLite).
oanet_folder_library(oanet_colmap host/colmap DEPS oanet_data oanet_geometry oanet_match
  SQLite::SQLite3)
# The match pipeline of `oanet match` and oanet::Matcher (api/): images or correspondences in,
# per-match scores, E/F and the pose out. It drives any ModelBackend, so it has no Vulkan either.
oanet_folder_library(oanet_match host/match DEPS oanet_data oanet_eval nlohmann_json::nlohmann_json
  PkgConfig::LIBEXIF)
# Where resolve_checkpoint looks for the default model (cmake/models.cmake): installed, then this
# source tree's.
include(GNUInstallDirs)
target_compile_definitions(oanet_match PRIVATE
  OANET_INSTALLED_MODEL="${CMAKE_INSTALL_FULL_DATADIR}/oanet-vk/models/${OANET_DEFAULT_MODEL}"
  OANET_SOURCE_MODEL="${CMAKE_SOURCE_DIR}/models/${OANET_DEFAULT_MODEL}")
