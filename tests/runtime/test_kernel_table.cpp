// The kernel tables generated from shaders/variants.txt: every module is named as
// shaders::module_name composes it, a variant is found by its features alone, the ones not built
// are refused by name, and the testing variants (the emulated cooperative matmul) are found in this
// test binary although the product's tables lack them.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "base/error.h"
#include "runtime/kernel.h"
#include "runtime_kernels.h"

namespace oanet::test {
namespace {

namespace kernels = shaders::runtime;
using rt::Feature;

TEST(KernelTable, EveryModuleIsNamedByItsFeatures) {
  std::set<std::string> names;
  for (const shaders::Kernel* k :
       {&kernels::matmul, &kernels::matmul_cooperative, &kernels::peak_fma}) {
    ASSERT_FALSE(k->variants.empty()) << k->stem;
    for (const shaders::Variant& v : k->variants) {
      EXPECT_EQ(shaders::module_name(*k, v.features), v.module->name);
      EXPECT_EQ(shaders::find_module(*k, v.features), v.module) << v.module->name;
      EXPECT_GT(v.module->size_bytes, 20u) << v.module->name;  // past the SPIR-V header
      EXPECT_TRUE(names.insert(v.module->name).second) << v.module->name << " twice";
    }
  }
  // 10 accumulation variants, each with its subgroup and texel twins, and 4 writers of a float16 C
  // (texel operands, with and without the subgroup twin).
  EXPECT_EQ(kernels::matmul.variants.size(), 10u * 4 + 4 * 2);
  EXPECT_EQ(rt::shader_module(kernels::peak_fma).name, std::string("peak_fma"));
}

TEST(KernelTable, NamesFollowTheDeclaredOrderWhateverTheSetsOrder) {
  const rt::Features features{Feature::texel, Feature::pair, Feature::compensated};
  EXPECT_EQ(shaders::module_name(kernels::matmul, features), "matmul_compensated_pair_texel");
  EXPECT_EQ(rt::shader_module(kernels::matmul, features).name,
            std::string("matmul_compensated_pair_texel"));
}

TEST(KernelTable, AVariantThatWasNotBuiltIsRefusedByName) {
  // float16 C is written by the fast forward products only; peak_fma has no variants at all.
  const rt::Features compensated_half{Feature::compensated, Feature::float16, Feature::texel};
  EXPECT_EQ(shaders::find_module(kernels::matmul, compensated_half), nullptr);
  try {
    rt::shader_module(kernels::matmul, compensated_half);
    FAIL() << "matmul_compensated_float16_texel was found";
  } catch (const oanet::Error& e) {
    EXPECT_NE(std::string(e.what()).find("matmul_compensated_float16_texel"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(rt::shader_module(kernels::peak_fma, {Feature::texel}), oanet::Error);
  EXPECT_EQ(shaders::module_name(kernels::peak_fma, {Feature::texel}), "peak_fma_texel");
}

TEST(KernelTable, TestingVariantsAreAddedToTheTestBinariesOnly) {
  for (const shaders::Variant& v : kernels::matmul_cooperative.variants)
    EXPECT_FALSE(v.features.has(Feature::emulated)) << v.module->name << " ships in the product";
  const rt::Features emulated{Feature::bias, Feature::affine_relu, Feature::emulated};
  const shaders::ShaderModule& m = rt::shader_module(kernels::matmul_cooperative, emulated);
  EXPECT_EQ(m.name, std::string("matmul_cooperative_bias_affine_relu_emulated"));
}

}  // namespace
}  // namespace oanet::test
