// The CPU reference run on a parity fixture, in float or double: the same ParityRun a backend
// gives, plus the stage-0 activations only the reference exposes.
#pragma once
#include "host/reference/parity.h"

namespace oanet::reference {

// T = float or double. Eval forward, then the training step's forward, losses and backward from
// the fixture's state (no optimizer update: the fixture's gradients are those of that state).
template <class T>
ParityRun run_reference_parity(const ParityFixture& fixture);

}  // namespace oanet::reference
