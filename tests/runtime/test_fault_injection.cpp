// Fault injection (runtime/fault_injection.h): each OANET_FAULT kind fails exactly the event it
// names, with the error type the CLI maps to an exit code, and a lost device stays lost. Each test
// makes a Context of its own (the fault counters are per Context), under validation.
#include <gtest/gtest.h>

#include "base/error.h"
#include "runtime/context.h"
#include "runtime/errors.h"
#include "runtime/graph.h"
#include "tests/support/expect_error.h"
#include "tests/support/vulkan_test_context.h"

namespace oanet::test {
namespace {

rt::ContextOptions with_fault(const std::string& fault) {
  rt::ContextOptions options = rt::ContextOptions::from_environment();
  options.validation = true;
  options.echo_validation = false;
  options.fault = fault;
  return options;
}

// One submission: a fill of |buffer|.
void submit_once(rt::Context& ctx, const rt::Buffer& buffer) {
  rt::Graph graph(ctx);
  graph.fill(rt::whole(buffer), 0);
  graph.run();
}

TEST(FaultInjection, SubmitFailsOnlyTheNamedSubmission) {
  rt::Context ctx(with_fault("submit@2"));
  rt::Buffer buffer = ctx.allocate(256);
  EXPECT_NO_THROW(submit_once(ctx, buffer));
  try {
    submit_once(ctx, buffer);
    ADD_FAILURE() << "the second submission did not fail";
  } catch (const rt::DeviceUnavailable&) {
    ADD_FAILURE() << "a failed submit is not a lost device";
  } catch (const rt::VulkanError& e) {
    EXPECT_NE(std::string(e.what()).find("vkQueueSubmit"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("OANET_FAULT=submit@2"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(submit_once(ctx, buffer)) << "only the second submission fails";
  expect_no_validation_messages(ctx);
}

TEST(FaultInjection, ALostDeviceStaysLost) {
  rt::Context ctx(with_fault("device_lost@1"));
  rt::Buffer buffer = ctx.allocate(256);
  EXPECT_THROW(submit_once(ctx, buffer), rt::DeviceLost);
  EXPECT_THROW(submit_once(ctx, buffer), rt::DeviceLost) << "later submissions must fail too";
  expect_no_validation_messages(ctx);
}

TEST(FaultInjection, OomFailsTheNamedAllocation) {
  rt::Context ctx(with_fault("oom@1"));
  expect_error_naming([&] { (void)ctx.allocate(256); },
                      {"VK_ERROR_OUT_OF_DEVICE_MEMORY", "OANET_FAULT=oom@1"});
  EXPECT_THROW((void)rt::Context(with_fault("oom")).allocate(256), rt::OutOfDeviceMemory);
  rt::Buffer buffer = ctx.allocate(256);  // the next one succeeds
  EXPECT_NO_THROW(submit_once(ctx, buffer));
  expect_no_validation_messages(ctx);
}

TEST(FaultInjection, AMalformedSpecIsRejectedNamingTheVariable) {
  for (const char* spec : {"banana", "oom@0", "submit@", "device_lost@3x", "oom@-1"})
    expect_error_naming([&] { rt::Context ctx(with_fault(spec)); }, {"OANET_FAULT", spec});
}

}  // namespace
}  // namespace oanet::test
