// Fault injection for data-parallel training: makes one rank die or hang at a chosen step, so that
// the other ranks' way out (a named rank, a non-zero exit, checkpoint_last.h5 intact) can be
// tested (tests/parallel).
//
//   OANET_RANK_FAULT=exit@K:R   rank R kills itself (SIGKILL) before step K
//   OANET_RANK_FAULT=hang@K:R   rank R stops before step K and never answers again
//   OANET_RANK_FAULT=term@K:R   rank R receives SIGTERM before step K, as from `kill` of that rank
//
// Unset or empty: nothing happens.
#pragma once
#include <cstdint>

#include "host/parallel/communicator.h"

namespace oanet::parallel {

// Called before each step; an oanet::Error when OANET_RANK_FAULT is malformed.
void inject_rank_fault(const Communicator& ranks, std::int64_t step);

}  // namespace oanet::parallel
