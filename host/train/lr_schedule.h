// The learning rate of each training step. The published default is constant (no decay,
// oanet-implementation.md §3.6); cosine and step decay are options for short runs on small real
// data sets, where the last steps at the full rate undo what the run learnt. The rate is a pure
// function of the step, so --resume stays exact.
#pragma once
#include <cstdint>
#include <string>

namespace oanet {

enum class LrDecay { kConstant, kCosine, kStep };

struct LrSchedule {
  LrDecay decay = LrDecay::kConstant;
  double min_lr = 0;           // cosine: the rate reached at the last step
  std::int64_t step_size = 0;  // step: multiply by gamma every this many steps
  double gamma = 0.1;          // step: the factor

  // The rate of 0-based |step| of |iterations| for base rate |lr|.
  double rate(double lr, std::int64_t step, std::int64_t iterations) const;
  // Throws oanet::Error naming the option when a value is out of range for |lr|.
  void validate(double lr) const;
};

// "constant" | "cosine" | "step"; throws oanet::Error listing the names otherwise.
LrDecay parse_lr_decay(const std::string& name);
const char* lr_decay_name(LrDecay decay);

}  // namespace oanet
