// Recording of the training step's tail: the NaN guard over the gradient arena and one Adam update
// of the whole parameter arena (skipped on the device when the guard fired).
#pragma once
#include "layers/recorder.h"

namespace oanet::layers {

// flag (1 uint, cleared first by a fill) = any gradient non-finite.
void record_finite_check(const Recorder& rec, rt::BufferRange gradients, std::uint64_t count,
                         rt::BufferRange flag);
// |hyper|: [lr, β1, β2, eps, 1 − β1^t, √(1 − β2^t)] (float, written by the host before the run).
void record_adam(const Recorder& rec, rt::BufferRange parameters, rt::BufferRange gradients,
                 rt::BufferRange m, rt::BufferRange v, rt::BufferRange hyper,
                 rt::BufferRange flag, std::uint64_t count);

}  // namespace oanet::layers
