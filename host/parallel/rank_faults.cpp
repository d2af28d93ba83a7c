#include "host/parallel/rank_faults.h"

#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <string>

namespace oanet::parallel {
namespace {

struct RankFault {
  std::string kind;  // "exit" | "hang" | "term"
  std::int64_t step = 0;
  int rank = 0;
};

RankFault parse_rank_fault(const std::string& spec) {
  const std::size_t at = spec.find('@'), colon = spec.find(':');
  RankFault fault;
  try {
    OANET_CHECK(at != std::string::npos && colon != std::string::npos && colon > at, "");
    fault.kind = spec.substr(0, at);
    std::size_t used = 0;
    const std::string step = spec.substr(at + 1, colon - at - 1), rank = spec.substr(colon + 1);
    fault.step = std::stoll(step, &used);
    OANET_CHECK(used == step.size(), "");
    fault.rank = std::stoi(rank, &used);
    OANET_CHECK(used == rank.size() &&
                    (fault.kind == "exit" || fault.kind == "hang" || fault.kind == "term"),
                "");
  } catch (const std::exception&) {
    throw Error("OANET_RANK_FAULT='" + spec +
                "' is not exit@STEP:RANK, hang@STEP:RANK or term@STEP:RANK");
  }
  return fault;
}

}  // namespace

void inject_rank_fault(const Communicator& ranks, std::int64_t step) {
  const char* spec = std::getenv("OANET_RANK_FAULT");
  if (!spec || !*spec) return;
  const RankFault fault = parse_rank_fault(spec);
  if (fault.rank != ranks.rank() || fault.step != step) return;
  if (fault.kind == "exit") std::raise(SIGKILL);
  if (fault.kind == "term") {
    std::raise(SIGTERM);
    return;
  }
  for (;;) pause();  // a hang: alive, silent, until a signal ends the process
}

}  // namespace oanet::parallel
