# libFuzzer harnesses, one per reader of untrusted files (tools/fuzz.sh builds and runs them).
add_library(oanet_fuzz_input STATIC fuzz_input_file.cpp)
target_include_directories(oanet_fuzz_input PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(oanet_fuzz_input PUBLIC oanet_core)

function(oanet_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE oanet_fuzz_input ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

oanet_fuzzer(fuzz_dump_reader oanet_data)
oanet_fuzzer(fuzz_checkpoint_reader oanet_core)
oanet_fuzzer(fuzz_pairs_file oanet_data)
oanet_fuzzer(fuzz_image_file oanet_data)
oanet_fuzzer(fuzz_parity_fixture oanet_reference)
