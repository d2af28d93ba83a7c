// The fundamental mode of a sample as the published loader prepares it (core/data.py,
// oanet-implementation.md §5.3): the K-normalised points back to pixels with K built from the
// dump's f and c, each image Hartley-normalised over the pair's (filtered) points, and the
// ground truth E taken into those frames, F_n = T2⁻ᵀ K2⁻ᵀ E K1⁻¹ T1⁻¹, for the virtual points.
#pragma once
#include <string>

#include "host/core/pair_frames.h"
#include "host/data/pair_record.h"

namespace oanet {

// Whether |record|'s focal lengths are finite and positive and its principal points finite: what
// pair_intrinsics accepts.
bool has_intrinsics(const PairRecord& record);

// K1, K2 from |record|'s f1s/cx1s/cy1s and f2s/cx2s/cy2s. Throws oanet::Error naming |where| and
// the field when a focal length is not finite and positive or a principal point is not finite
// (a dump written without intrinsics cannot be used in fundamental mode).
PairFrames pair_intrinsics(const PairRecord& record, const std::string& where);

// Rewrites |xs| (n×4, K-normalised) in place into the Hartley frames of |frames| (K1, K2 given)
// and fills frames.T1, frames.T2 from the pixel points. Throws oanet::Error naming |where| and
// field 'xs' when the points of an image all coincide.
void to_hartley_frames(std::vector<float>& xs, PairFrames& frames, const std::string& where);

}  // namespace oanet
