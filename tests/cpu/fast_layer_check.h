// The fast CPU network's layers against the reference's on the same random model: a layer's
// forward (outputs and running statistics) and backward (input and parameter gradients), each
// implementation with its own copy of the arenas, in float or double.
#pragma once
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "host/reference/parameter_slots.h"
#include "host/reference/parity.h"
#include "tests/reference/gradient_check.h"

namespace oanet::cpu::test {

using oanet::test::random_vector;
using oanet::test::relative_error;

// C 6, K 5, two PointCNs and OAFilters per part: no size a multiple of a kernel's tile.
inline ModelConfig odd_config() {
  ModelConfig config;
  config.net_channels = 6;
  config.clusters = 5;
  config.net_depth = 8;
  config.iter_num = 1;
  return config;
}

// Largest relative error between the fast and the reference results, in each precision: the
// double path differs from the reference by summation order alone; in float the reference
// accumulates every forward product in double, the fast network its convs in float.
template <class T>
struct Tolerance;
// kZeroFloor: a gradient that is zero by construction (a conv bias before an InstanceNorm or the
// pooling softmax) is rounding noise in both, judged against this fraction of the largest one.
template <>
struct Tolerance<double> {
  static constexpr double kForward = 1e-12, kBackward = 1e-11, kZeroFloor = 1e-3;
};
template <>
struct Tolerance<float> {
  static constexpr double kForward = 2e-5, kBackward = 2e-4, kZeroFloor = 1e-2;
};

// One implementation's copy of a model's arenas, in T.
template <class T>
struct ArenaCopy {
  std::vector<T> parameters, gradients, buffers;
  explicit ArenaCopy(const oanet::test::RandomModel& model)
      : parameters(model.parameters.begin(), model.parameters.end()),
        gradients(model.gradients.size(), T(0)),
        buffers(model.buffers.begin(), model.buffers.end()) {}
  reference::Arenas<T> arenas() { return {parameters.data(), gradients.data(), buffers.data()}; }
};

// Per parameter tensor, each against at least 1e-3 of the largest gradient (kZeroFloor for one
// that is zero by construction), as the parity fixtures judge them.
template <class T>
void expect_gradients_close(const ModelTables& tables, const std::vector<T>& fast,
                            const std::vector<T>& ref, double tolerance) {
  double largest = 0;
  for (T g : ref) largest = std::max(largest, std::abs(double(g)));
  for (const TensorSpec& spec : tables.parameters.specs()) {
    const std::vector<T> f(fast.begin() + spec.offset, fast.begin() + spec.offset + spec.size);
    const std::vector<T> r(ref.begin() + spec.offset, ref.begin() + spec.offset + spec.size);
    const double floor =
        reference::gradient_is_structurally_zero(spec.name) ? Tolerance<T>::kZeroFloor : 1e-3;
    EXPECT_LE(relative_error(f, r, floor * largest), tolerance) << spec.name;
  }
}

template <class T>
using Forward = std::function<void(bool fast, reference::Arenas<T>, std::vector<T>& out)>;
template <class T>
using Backward = std::function<void(bool fast, reference::Arenas<T>, const std::vector<T>& d_out,
                                    std::vector<std::vector<T>>& d_in)>;

// Runs |forward| and |backward| for both implementations; |d_in_sizes| are the inputs' sizes.
template <class T>
void expect_fast_layer_matches(const oanet::test::RandomModel& model, std::int64_t out_size,
                               const std::vector<std::int64_t>& d_in_sizes,
                               const Forward<T>& forward, const Backward<T>& backward,
                               std::uint32_t seed) {
  ArenaCopy<T> ref(model), fast(model);
  std::vector<T> out_ref(out_size), out_fast(out_size);
  forward(false, ref.arenas(), out_ref);
  forward(true, fast.arenas(), out_fast);
  EXPECT_LE(relative_error(out_fast, out_ref), Tolerance<T>::kForward) << "forward";
  EXPECT_LE(relative_error(fast.buffers, ref.buffers), Tolerance<T>::kForward)
      << "running statistics";
  const std::vector<T> d_out = random_vector<T>(out_size, seed);
  std::vector<std::vector<T>> d_ref, d_fast;
  for (std::int64_t size : d_in_sizes) {
    d_ref.emplace_back(size, T(0));
    d_fast.emplace_back(size, T(7));  // overwritten
  }
  backward(false, ref.arenas(), d_out, d_ref);
  backward(true, fast.arenas(), d_out, d_fast);
  for (std::size_t i = 0; i < d_in_sizes.size(); ++i)
    EXPECT_LE(relative_error(d_fast[i], d_ref[i]), Tolerance<T>::kBackward) << "input " << i;
  expect_gradients_close(model.tables, fast.gradients, ref.gradients, Tolerance<T>::kBackward);
}

}  // namespace oanet::cpu::test
