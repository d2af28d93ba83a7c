// --compare-cpu: the comparison is real (two CPU backends agree exactly, a backend that is off by
// 1% in its logits is caught and stops training with ComparisonFailure) and it does not change
// the trajectory of the run it checks.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "host/core/checkpoint.h"
#include "host/data/batching.h"
#include "host/train/parameter_init.h"
#include "host/train/trainer.h"
#include "tests/train/train_test_util.h"

namespace oanet {
namespace {

// A CPU backend whose forward logits are 1% too large: what a subtly wrong kernel looks like.
class OffByOnePercent final : public ModelBackend {
 public:
  explicit OffByOnePercent(const ModelConfig& config) : inner_(config) {}
  std::string name() const override { return "off-by-1%"; }
  const ModelConfig& config() const override { return inner_.config(); }
  void set_state(const ModelState<float>& s) override { inner_.set_state(s); }
  ModelState<float> state() const override { return inner_.state(); }
  void set_adam_state(const AdamState& a) override { inner_.set_adam_state(a); }
  AdamState adam_state() const override { return inner_.adam_state(); }
  ForwardResult forward(const Batch& batch, bool training) override {
    ForwardResult r = inner_.forward(batch, training);
    for (StageOutput& s : r.stages)
      for (double& l : s.logits) l *= 1.01;
    return r;
  }
  StepReport train_step(const Batch& batch, std::int64_t step, const LossConfig& loss,
                        const AdamConfig& adam) override {
    return inner_.train_step(batch, step, loss, adam);
  }
  std::vector<float> gradients() const override { return inner_.gradients(); }

 private:
  reference::CpuBackend inner_;
};

TEST(CompareCpu, TwoCpuBackendsAgreeOnEveryQuantity) {
  test::TempDir dir;
  const TrainOptions o = test::small_run(dir);
  reference::CpuBackend primary(o.model), reference(o.model);
  primary.set_state(initial_model_state(o.model, 3));
  reference.set_state(initial_model_state(o.model, 4));  // overwritten by the comparison
  const Dataset data(o.train_sets[0].path);
  const Batch batch = make_batch({data.pair(0), data.pair(1), data.pair(2), data.pair(3)}, 9);
  StepReport report;
  // Step 5: past loss_essential_init_iter, so the geometry term is compared too.
  const ComparisonResult r =
      compare_training_step(primary, &reference, batch, 5, o.loss, o.adam, report);
  EXPECT_FALSE(report.skipped);
  EXPECT_GT(report.stages[0].geo, 0);
  // The same code on the same data with the same thread count: identical to the last bit.
  EXPECT_EQ(r.losses, 0);
  EXPECT_EQ(r.logits, 0);
  EXPECT_EQ(r.gradients, 0);
  EXPECT_EQ(r.gradients_median, 0);
  EXPECT_EQ(r.weights, 0);
  // And the reference really took the step: its weights moved from the primary's start.
  EXPECT_EQ(reference.state().parameters, primary.state().parameters);
  EXPECT_NE(primary.state().parameters, initial_model_state(o.model, 3).parameters);
}

TEST(CompareCpu, CatchesABackendThatDisagreesAndStopsTraining) {
  test::TempDir dir;
  TrainOptions o = test::small_run(dir);
  o.compare_every = 2;
  o.compare_tolerance = 1e-3;
  Trainer trainer(o, std::make_unique<OffByOnePercent>(o.model),
                  std::make_unique<reference::CpuBackend>(o.model));
  try {
    trainer.run();
    ADD_FAILURE() << "expected ComparisonFailure";
  } catch (const ComparisonFailure& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("logits 1.0"), std::string::npos) << what;  // 1.00e-02
    EXPECT_NE(what.find("tolerance"), std::string::npos) << what;
  }
  EXPECT_EQ(trainer.step(), 0);  // it stopped at the first comparison, step 0
}

TEST(CompareCpu, DoesNotChangeTheTrajectoryAndIsLogged) {
  test::TempDir dir;
  TrainOptions plain = test::small_run(dir);
  plain.out_dir = dir.file("plain");
  Trainer(plain, test::cpu_backend(plain), nullptr).run();

  TrainOptions compared = plain;
  compared.out_dir = dir.file("compared");
  compared.compare_every = 2;
  Trainer trainer(compared, test::cpu_backend(compared),
                  std::make_unique<reference::CpuBackend>(compared.model));
  const TrainingSummary summary = trainer.run();

  const Checkpoint a = load_checkpoint(last_checkpoint_path(plain.out_dir));
  const Checkpoint b = load_checkpoint(last_checkpoint_path(compared.out_dir));
  EXPECT_EQ(a.state.parameters, b.state.parameters);
  EXPECT_EQ(a.state.buffers, b.state.buffers);
  EXPECT_EQ(a.state.num_batches_tracked, b.state.num_batches_tracked);
  EXPECT_EQ(a.adam.m, b.adam.m);

  std::ifstream log(summary.compare_path);
  std::string line;
  int rows = -1;  // header
  while (std::getline(log, line)) ++rows;
  EXPECT_EQ(rows, 3);  // steps 0, 2, 4 of 6
}

}  // namespace
}  // namespace oanet
