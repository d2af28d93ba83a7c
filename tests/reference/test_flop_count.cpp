// The analytic FLOP count of `oanet bench model` against hand counts of its dominant terms.
#include <gtest/gtest.h>

#include "host/reference/flop_count.h"

namespace oanet::reference {
namespace {

TEST(FlopCount, LinearInBatchAndBackwardAboutTwiceForward) {
  const ModelConfig config;  // defaults
  const ModelFlops one = count_model_flops(config, 1, 2000);
  const ModelFlops eight = count_model_flops(config, 8, 2000);
  EXPECT_DOUBLE_EQ(eight.forward, 8 * one.forward);
  EXPECT_DOUBLE_EQ(eight.backward, 8 * one.backward);
  EXPECT_GT(one.backward, 1.8 * one.forward);
  EXPECT_LT(one.backward, 2.2 * one.forward);
}

TEST(FlopCount, ForwardIsDominatedByTheMatrixProducts) {
  const ModelConfig config;
  const double n = 2000, c = 128, k = 500;
  // Per stage: 6 PointCN of two C×C convs (+ the first l1_2 block's 2C input and shortcut),
  // two C→K embeddings and two C×K×N products, three OAFilters (two C×C over K, one K×K over C).
  const double pointcn = 6 * 2 * (2 * c * c * n) + 2 * (2 * c * c * n);
  const double pools = 2 * (2 * c * k * n) + 2 * (2 * c * k * n);
  const double filters = 3 * (2 * (2 * c * c * k) + 2 * k * k * c);
  const double products = 2 * (pointcn + pools + filters);  // two stages
  const double forward = count_model_flops(config, 1, 2000).forward;
  EXPECT_GT(forward, products);
  EXPECT_LT(forward, 1.1 * products);  // the rest: convs 1 and output, norms, softmax, adds
}

}  // namespace
}  // namespace oanet::reference
