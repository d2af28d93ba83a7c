// Every `oanet <command>`: one cmd_<verb>.cpp each. main.cpp's table is the only registry.
#pragma once
#include <string>
#include <vector>

namespace oanet::cli {

using Args = std::vector<std::string>;

int cmd_devices(const Args& args);       // cmd_devices.cpp
int cmd_bench(const Args& args);         // cmd_bench.cpp: matmul | model
int cmd_check_parity(const Args& args);  // cmd_check_parity.cpp
int cmd_synth(const Args& args);         // cmd_synth.cpp
int cmd_dump(const Args& args);          // cmd_dump.cpp
int cmd_stats(const Args& args);         // cmd_stats.cpp
int cmd_train(const Args& args);         // cmd_train.cpp
int cmd_eval(const Args& args);          // cmd_eval.cpp
int cmd_demo(const Args& args);          // cmd_demo.cpp
int cmd_match(const Args& args);         // cmd_match.cpp: one pair, or --pairs
int cmd_tune(const Args& args);          // cmd_tune.cpp
int cmd_colmap_compare(const Args& args);  // cmd_colmap_compare.cpp
int cmd_colmap_verify(const Args& args); // cmd_colmap_verify.cpp

}  // namespace oanet::cli
