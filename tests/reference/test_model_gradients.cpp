// The whole model's backward (every stage, both loss terms, through the eight-point eigenvector)
// against central finite differences of loss_total in double, on a small random model.
// Tolerance: 1e-6 relative per stage (max |analytic − numeric| / max |numeric|); the check lands
// at ~2e-7 (the eigenvector's 1/(λ0 − λj) terms amplify the difference quotient's rounding), and
// a wrong term in any backward gives errors of 1e-3 or more.
#include <gtest/gtest.h>

#include "host/reference/oanet_model.h"
#include "tests/reference/gradient_check.h"
#include "tests/support/random_batch.h"

namespace oanet::reference {
namespace {

// Sets every stage's output bias so that about half of the logits are positive (a usable
// eight-point problem), as the parity fixtures do. The shift is the midpoint of the two middle
// logits, so that no logit sits on relu(tanh)'s kink at 0 where finite differences fail.
void center_output_biases(OanetModel<double>& model, const ModelInputs<double>& inputs) {
  for (int stage = 0; stage < model.config().stages(); ++stage) {
    model.forward(inputs, true);
    std::vector<double> logits = model.stages()[stage].block.logits;
    std::sort(logits.begin(), logits.end());
    const std::size_t mid = logits.size() / 2;
    const TensorSpec& bias =
        model.tables().parameters.at(model.config().stage_prefix(stage) + ".output.bias");
    model.parameters()[bias.offset] -= 0.5 * (logits[mid - 1] + logits[mid]);
  }
}

TEST(OanetModelGradient, LossTotalMatchesFiniteDifferencesWithSideChannels) {
  ModelConfig config = test::tiny_config();
  config.side_channels = 1;
  OanetModel<double> model(config);
  model.parameters() = test::random_vector<double>(model.parameters().size(), 40, -0.8, 0.8);
  model.buffers() = test::random_vector<double>(model.buffers().size(), 41, 0.5, 1.5);
  const auto inputs = ModelInputs<double>::from_batch(test::random_batch(2, 40, 1, 42));
  center_output_biases(model, inputs);

  LossConfig loss;
  const std::int64_t step = loss.loss_essential_init_iter;  // both terms active
  model.forward(inputs, true);
  model.losses(inputs, step, loss);
  ASSERT_EQ(model.degenerate_samples(), 0);
  model.backward(inputs);
  const std::vector<double> analytic = model.gradients();
  // The stage inputs passed on are detached, so stage s's parameters get d loss_s / dθ_s only:
  // differentiate each stage's own loss in its own parameters, the earlier stages fixed.
  for (int stage = 0; stage < config.stages(); ++stage) {
    auto stage_loss = [&] {
      model.forward(inputs, true);
      return model.losses(inputs, step, loss)[stage].loss;
    };
    std::vector<double> a, n;
    for (const TensorSpec& spec : model.tables().parameters.specs()) {
      if (spec.stage != stage) continue;
      std::vector<double> values(model.parameters().begin() + spec.offset,
                                 model.parameters().begin() + spec.offset + spec.size);
      auto loss_of_tensor = [&] {
        std::copy(values.begin(), values.end(), model.parameters().begin() + spec.offset);
        return stage_loss();
      };
      const std::vector<double> numeric = test::numeric_gradient(loss_of_tensor, values);
      std::copy(values.begin(), values.end(), model.parameters().begin() + spec.offset);
      n.insert(n.end(), numeric.begin(), numeric.end());
      a.insert(a.end(), analytic.begin() + spec.offset, analytic.begin() + spec.offset + spec.size);
    }
    EXPECT_LT(test::relative_error(a, n), 1e-6) << "stage " << stage;
  }
}

}  // namespace
}  // namespace oanet::reference
