#include "host/train/lr_schedule.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "base/error.h"

namespace oanet {

double LrSchedule::rate(double lr, std::int64_t step, std::int64_t iterations) const {
  switch (decay) {
    case LrDecay::kConstant:
      return lr;
    case LrDecay::kCosine: {
      const double progress =
          iterations > 1 ? std::clamp(double(step) / double(iterations - 1), 0.0, 1.0) : 1.0;
      return min_lr + 0.5 * (lr - min_lr) * (1 + std::cos(std::numbers::pi * progress));
    }
    case LrDecay::kStep:
      return lr * std::pow(gamma, static_cast<double>(step / step_size));
  }
  return lr;
}

void LrSchedule::validate(double lr) const {
  OANET_CHECK(std::isfinite(min_lr) && min_lr >= 0 && min_lr <= lr,
              "lr_min must be finite and between 0 and train_lr (", lr, "), got ", min_lr);
  if (decay != LrDecay::kStep) return;
  OANET_CHECK(step_size >= 1, "--lr_schedule step needs --lr_step_size >= 1, got ", step_size);
  OANET_CHECK(std::isfinite(gamma) && gamma > 0 && gamma <= 1, "lr_gamma must be in (0, 1], got ",
              gamma);
}

LrDecay parse_lr_decay(const std::string& name) {
  if (name == "constant") return LrDecay::kConstant;
  if (name == "cosine") return LrDecay::kCosine;
  if (name == "step") return LrDecay::kStep;
  throw Error("unknown learning-rate schedule '" + name + "': use constant, cosine or step");
}

const char* lr_decay_name(LrDecay decay) {
  switch (decay) {
    case LrDecay::kConstant:
      return "constant";
    case LrDecay::kCosine:
      return "cosine";
    case LrDecay::kStep:
      return "step";
  }
  return "constant";
}

}  // namespace oanet
