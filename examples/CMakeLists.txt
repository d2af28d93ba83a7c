# A separate project that uses an installed oanet-vk:
#   cmake --install build --prefix /opt/oanet
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=/opt/oanet && cmake --build build-examples
cmake_minimum_required(VERSION 3.16)
project(oanet_examples LANGUAGES CXX)

find_package(oanet_vk REQUIRED)

add_executable(match_pair match_pair.cpp)
target_link_libraries(match_pair PRIVATE oanet_vk::oanet)
