#include "backends/vulkan_parity.h"

namespace oanet::backends {

reference::ParityRun run_vulkan_parity(layers::VulkanBackend& backend,
                                       const reference::ParityFixture& fixture) {
  reference::ParityRun run = reference::run_backend_parity(backend, fixture);
  // The step's forward ran from the fixture's state with lr 0, so the network's stored module
  // outputs are the training-mode activations of stage 0.
  layers::VulkanNetwork& net = backend.network(static_cast<std::uint32_t>(fixture.batch.batch),
                                               static_cast<std::uint32_t>(fixture.batch.points));
  std::map<std::string, std::vector<double>> activations;
  for (const std::string& module : reference::kParityActivationModules) {
    const std::vector<float> a = net.activation(0, module);
    activations[module] = std::vector<double>(a.begin(), a.end());
  }
  run.activations = std::move(activations);
  return run;
}

reference::ParityRun run_vulkan_parity(const reference::ParityFixture& fixture,
                                       layers::Precision precision) {
  layers::NetworkOptions options;
  options.precision = precision;
  layers::VulkanBackend backend(fixture.config, options);
  return run_vulkan_parity(backend, fixture);
}

}  // namespace oanet::backends
