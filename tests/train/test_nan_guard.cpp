// The NaN guard: a batch whose gradient is not finite (here: one NaN coordinate) is skipped —
// the weights and Adam state stay as they were — counted, and training goes on.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "host/data/batching.h"
#include "host/train/parameter_init.h"
#include "host/train/trainer.h"
#include "tests/train/train_test_util.h"

namespace oanet {
namespace {

Batch first_batch(const TrainOptions& o) {
  const Dataset data(o.train_sets[0].path, o.data);
  return make_batch({data.pair(0), data.pair(1), data.pair(2)}, 1);
}

TEST(NanGuard, NonFiniteGradientSkipsTheStepAndCountsIt) {
  test::TempDir dir;
  const TrainOptions o = test::small_run(dir);
  Trainer trainer(o, test::cpu_backend(o), nullptr);
  trainer.backend().set_state(initial_model_state(o.model, o.seed));
  const Batch good = first_batch(o);
  Batch poisoned = good;
  poisoned.xs[4 * 5 + 1] = std::numeric_limits<float>::quiet_NaN();  // sample 0, point 5, y1

  const StepReport first = trainer.train_on(good);
  EXPECT_FALSE(first.skipped);
  const ModelState<float> before = trainer.backend().state();
  const AdamState adam_before = trainer.backend().adam_state();

  const StepReport skipped = trainer.train_on(poisoned);
  EXPECT_TRUE(skipped.skipped);
  EXPECT_EQ(trainer.skipped(), 1);
  EXPECT_EQ(trainer.step(), 2);  // the step is spent (as in the published loop), not retried
  const ModelState<float> after = trainer.backend().state();
  EXPECT_EQ(after.parameters, before.parameters);
  EXPECT_EQ(trainer.backend().adam_state().step, adam_before.step);
  EXPECT_EQ(trainer.backend().adam_state().m, adam_before.m);
  for (float w : after.parameters) ASSERT_TRUE(std::isfinite(w));

  const StepReport next = trainer.train_on(good);
  EXPECT_FALSE(next.skipped);
  EXPECT_TRUE(std::isfinite(next.loss_total));
  EXPECT_EQ(trainer.skipped(), 1);
  EXPECT_NE(trainer.backend().state().parameters, before.parameters);
}

}  // namespace
}  // namespace oanet
