// The kernels of shaders/variants.txt and their variants: one embedded SPIR-V module per set of
// features. cmake/shaders.cmake generates the tables: runtime_kernels.h (the runtime's kernels,
// oanet_shaders), net_kernels.h (the network's, oanet_net_shaders, linked by layers/ only), and the
// variants marked testing, which add themselves to the kernel of their stem in the test binaries.
#pragma once
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>

#include "shader_features.h"

namespace oanet::shaders {

struct ShaderModule {
  const char* name;  // module_name() of its variant
  const std::uint32_t* words;
  std::size_t size_bytes;
};

// A set of features.
class Features {
 public:
  constexpr Features() = default;
  constexpr Features(std::initializer_list<Feature> features) {
    for (Feature f : features) bits_ |= bit(f);
  }
  static constexpr Features from_bits(std::uint32_t bits) {
    Features f;
    f.bits_ = bits;
    return f;
  }
  constexpr Features with(Feature f, bool on = true) const {
    return from_bits(on ? bits_ | bit(f) : bits_ & ~bit(f));
  }
  constexpr bool has(Feature f) const { return (bits_ & bit(f)) != 0; }
  constexpr std::uint32_t bits() const { return bits_; }
  constexpr bool operator==(const Features&) const = default;

 private:
  static constexpr std::uint32_t bit(Feature f) { return 1u << static_cast<std::uint32_t>(f); }
  std::uint32_t bits_ = 0;
};

struct Variant {
  Features features;
  const ShaderModule* module;
};

struct Kernel {
  const char* stem;
  std::span<const Feature> order;     // its features, in the order they are named
  std::span<const Variant> variants;  // those built into every binary that links the table
};

// <stem>_<feature>_...: |kernel|'s stem, then each of |features| in the kernel's order (the name
// cmake/shaders.cmake gives the module; features the kernel does not declare are named too, so
// that a lookup of one fails with a legible name).
std::string module_name(const Kernel& kernel, Features features);

// |kernel|'s module with exactly |features|, among its variants and those added for its stem; null
// where this binary has none.
const ShaderModule* find_module(const Kernel& kernel, Features features);

// Makes the variants of |extra| (a table of the same stem, built into some binaries only) found
// for the kernel of that stem. Called by static initializers, before any lookup.
void add_variants(const Kernel& extra);

}  // namespace oanet::shaders
