// Two forwards that must agree bit for bit: every stage's logits and E, and the degenerate count.
#pragma once
#include <gtest/gtest.h>

#include <string>

#include "host/core/model_api.h"

namespace oanet::test {

inline void expect_same_forward(const ForwardResult& a, const ForwardResult& b,
                                const std::string& what) {
  ASSERT_EQ(a.stages.size(), b.stages.size()) << what;
  for (std::size_t s = 0; s < a.stages.size(); ++s) {
    EXPECT_EQ(a.stages[s].logits, b.stages[s].logits) << what << ", stage " << s;
    EXPECT_EQ(a.stages[s].e_hat, b.stages[s].e_hat) << what << ", stage " << s;
  }
  EXPECT_EQ(a.degenerate_samples, b.degenerate_samples) << what;
}

}  // namespace oanet::test
