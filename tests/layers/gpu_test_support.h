// Helpers of the GPU-versus-CPU-reference tests: device buffers from host vectors and back, a
// Recorder on the shared validated context, and the relative-error check the tests state their
// tolerances in (max|gpu − ref| / max|ref|, tests/support/compare.h).
#pragma once
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "host/core/float16.h"
#include "layers/feature_map.h"
#include "layers/recorder.h"
#include "runtime/graph.h"
#include "tests/support/compare.h"
#include "tests/support/vulkan_test_context.h"

namespace oanet::test {

class GpuLayerTest : public VulkanTest {
 protected:
  void SetUp() override {
    VulkanTest::SetUp();
    tuning_ = layers::tuning_for(ctx().device());
    placeholder_ = ctx().allocate_array<float>(4);
    use_precision(layers::Precision::kExact);
  }
  // A fresh graph whose recorder picks the kernels of |precision| (exact unless a test says).
  void use_precision(layers::Precision precision) {
    recorder_.reset();
    graph_ = std::make_unique<rt::Graph>(ctx());
    recorder_ = std::make_unique<layers::Recorder>(*graph_, tuning_, placeholder_, precision);
  }
  void TearDown() override {
    recorder_.reset();
    graph_.reset();
    VulkanTest::TearDown();
  }

  template <class T>
  rt::Buffer device(const std::vector<T>& values) {
    rt::Buffer b = ctx().allocate(std::max<std::size_t>(values.size(), 1) * sizeof(float));
    std::vector<float> f(values.begin(), values.end());
    if (!f.empty()) ctx().upload(b, f);
    return b;
  }
  rt::Buffer zeros(std::size_t n) { return device(std::vector<float>(n, 0.0f)); }
  std::vector<float> host(const rt::Buffer& b) { return ctx().download<float>(b); }
  // Float16 maps (--precision half): |values| rounded to float16 in place and uploaded as such;
  // the first |n| elements of a float16 buffer as floats.
  rt::Buffer device_half(std::vector<double>& values) {
    std::vector<std::uint16_t> bits(std::max<std::size_t>(values.size(), 1));
    for (std::size_t i = 0; i < values.size(); ++i) {
      bits[i] = float_to_float16(static_cast<float>(values[i]));
      values[i] = float16_to_float(bits[i]);
    }
    rt::Buffer b = ctx().allocate((bits.size() * 2 + 15) / 16 * 16);
    ctx().upload(b, bits.data(), bits.size() * 2);
    return b;
  }
  std::vector<float> host_half(const rt::Buffer& b, std::size_t n) {
    std::vector<std::uint16_t> bits(n);
    ctx().download(b, bits.data(), n * 2);
    std::vector<float> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = float16_to_float(bits[i]);
    return out;
  }
  static layers::FeatureMap map(const rt::Buffer& b, std::uint32_t batch, std::uint32_t channels,
                                std::uint32_t length) {
    return {rt::whole(b), batch, channels, length};
  }

  rt::Graph& graph() { return *graph_; }
  const layers::Recorder& rec() { return *recorder_; }
  // Runs what was recorded.
  void run() { graph_->run(); }

  layers::KernelTuning tuning_;
  rt::Buffer placeholder_;
  std::unique_ptr<rt::Graph> graph_;
  std::unique_ptr<layers::Recorder> recorder_;
};

// The first |n| values of |v| (downloads round sizes up).
inline std::vector<double> head(const std::vector<float>& v, std::size_t n) {
  return std::vector<double>(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n));
}

}  // namespace oanet::test
