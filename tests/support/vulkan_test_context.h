// The Vulkan context every Vulkan test uses, with validation on, and a fixture that fails the test
// on any validation message (VK_LAYER_KHRONOS_validation + synchronization validation). Include from
// any tests/<area>/ test: derive the test from oanet::test::VulkanTest and use ctx().
// When the layer is not installed (Debian package vulkan-validationlayers), the tests still run and
// print a note once.
#pragma once
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "runtime/context.h"
#include "runtime/errors.h"

namespace oanet::test {

inline rt::Context& vulkan_context() {
  static rt::Context context([] {
    rt::ContextOptions options = rt::ContextOptions::from_environment();
    options.validation = true;
    options.echo_validation = false;  // the fixture reports them as test failures
    return options;
  }());
  static const bool noted = [] {
    std::fprintf(stderr, "[ vulkan   ] device %s, validation %s\n", context.device().name.c_str(),
                 context.validation_active()
                     ? "on (VK_LAYER_KHRONOS_validation + synchronization validation)"
                     : "NOT AVAILABLE: install vulkan-validationlayers; tests run unvalidated");
    return true;
  }();
  (void)noted;
  return context;
}

// The shared context, or null with |why| set where there is no Vulkan device, for tests that skip
// then: `if (!context) GTEST_SKIP() << "no Vulkan device: " << why;`.
inline rt::Context* vulkan_context_if_any(std::string& why) {
  try {
    return &vulkan_context();
  } catch (const rt::DeviceUnavailable& e) {
    why = e.what();
    return nullptr;
  }
}

// Fails the test when the validation layer reported anything during it.
inline void expect_no_validation_messages(rt::Context& context) {
  for (const std::string& m : context.validation_log().take()) ADD_FAILURE() << "validation: " << m;
}

class VulkanTest : public ::testing::Test {
 protected:
  rt::Context& ctx() { return vulkan_context(); }
  // Messages of context creation count against the first test: nothing is discarded.
  void SetUp() override { vulkan_context(); }
  void TearDown() override { expect_no_validation_messages(vulkan_context()); }
};

}  // namespace oanet::test
