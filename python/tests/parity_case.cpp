// parity_case FIXTURE.h5 CHECKPOINT.h5 CASE.json cpu|vulkan: what the Python parity test
// (test_filter_parity.py) compares Matcher.filter with. Writes the fixture's model as a checkpoint
// and, as JSON, the fixture's inputs (xs, B×N×4), the published model's last-stage eval logits
// and those of the eval forward `oanet check-parity` runs on the device (the CPU reference in
// float, or the Vulkan network in exact mode, its check-parity default).
#include <cstdio>
#include <exception>
#include <nlohmann/json.hpp>
#include <string>

#include "backends/vulkan_parity.h"
#include "base/atomic_file.h"
#include "host/core/checkpoint.h"
#include "host/reference/reference_parity.h"

int main(int argc, char** argv) {
  using namespace oanet;
  if (argc != 5 || (std::string(argv[4]) != "cpu" && std::string(argv[4]) != "vulkan")) {
    std::fprintf(stderr, "usage: parity_case FIXTURE.h5 CHECKPOINT.h5 CASE.json cpu|vulkan\n");
    return 2;
  }
  try {
    const reference::ParityFixture fixture = reference::ParityFixture::load(argv[1]);
    Checkpoint checkpoint;
    checkpoint.config = fixture.config;
    checkpoint.state = fixture.state;
    save_checkpoint(argv[2], checkpoint);
    const reference::ParityRun run =
        std::string(argv[4]) == "cpu"
            ? reference::run_reference_parity<float>(fixture)
            : backends::run_vulkan_parity(fixture, layers::Precision::kExact);
    const nlohmann::json out = {{"batch", fixture.batch.batch},
                                {"points", fixture.batch.points},
                                {"xs", fixture.batch.xs},
                                {"published_logits", fixture.eval.back().logits},
                                {"logits", run.eval.stages.back().logits}};
    write_file_atomically(argv[3], out.dump() + "\n");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parity_case: %s\n", e.what());
    return 3;
  }
}
