// The outcome of tuning the matmul on one device (runtime/matmul_tuner.h): what was measured and
// which configuration won, overall and per operand-transpose class where that paid.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "runtime/matmul.h"

namespace oanet::rt {

// Which device, driver and kernels a tuning belongs to: a cached tuning is trusted only when every
// field equals the running device's.
struct MatmulTuningKey {
  std::uint32_t vendor_id = 0, device_id = 0, driver_version = 0;
  std::string driver_name;
  std::string kernel_version;  // a hash of the SPIR-V of every matmul module
  bool operator==(const MatmulTuningKey&) const = default;
};

// The key of |device| with the matmul kernels built into this binary.
MatmulTuningKey matmul_tuning_key(const DeviceInfo& device);

// The operand-transpose class of a product: 0 A·B, 1 Aᵀ·B, 2 A·Bᵀ, 3 Aᵀ·Bᵀ.
inline std::size_t transpose_class(const MatmulOp& op) {
  return (op.transpose_a ? 1u : 0u) + (op.transpose_b ? 2u : 0u);
}
const char* transpose_class_name(std::size_t cls);  // "A*B", "At*B", "A*Bt", "At*Bt"

struct MatmulCandidateTiming {
  MatmulConfig config;
  std::vector<double> gflops;  // per shape of MatmulTuning::shapes; 0 where it could not run
};

struct MatmulTuning {
  MatmulTuningKey key;
  std::vector<MatmulOp> shapes;  // m, n, k, batch and the transposes of what was timed
  std::vector<MatmulCandidateTiming> candidates;
  MatmulConfig overall;  // the best over every shape
  // A class's own best, where it beats |overall| on that class's shapes by more than 10%.
  std::array<std::optional<MatmulConfig>, 4> per_class;
  // Where the device has cooperative-matrix fragments (runtime/matmul_tuner.h: tune_cooperative):
  // The product of float16 maps (float16 B and C, a bias) on the A·B shapes of |shapes| (in order)
  // with the chosen tiles, then with the cooperative kernel; empty where that was not timed.
  std::vector<MatmulCandidateTiming> float16_products;
  bool from_cache = false;       // read from the cache file rather than measured now
  std::uint64_t timed_runs = 0;  // dispatches timed to make this choice (0 from the cache)

  // The configuration to record |op| with.
  const MatmulConfig& config_for(const MatmulOp& op) const;
};

}  // namespace oanet::rt
