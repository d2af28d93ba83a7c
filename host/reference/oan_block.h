// One OANet stage (OANBlock), B×C_in×N → logits B×N:
//   conv1 (C_in → C) → l1_1: `half` PointCN(C) → x1_1
//   down1: diff_pool(x1_1) → B×C×K → l2: `half` OAFilter(C, K) → x2
//   up1:   diff_unpool(x1_1, x2) → x_up, B×C×N
//   [x1_1, x_up] (B×2C×N) → l1_2: PointCN(2C → C), then `half − 1` PointCN(C)
//   output: conv C → 1 → logits.
// with half = ModelConfig::blocks_per_part(). Gradient contract: parameter gradients accumulate;
// d_in overwrites (skipped when null: a stage input is data or detached).
#pragma once
#include <vector>

#include "host/core/config.h"
#include "host/reference/diff_pool.h"
#include "host/reference/diff_unpool.h"
#include "host/reference/oafilter.h"
#include "host/reference/pointcn.h"

namespace oanet::reference {

struct OanBlock {
  ConvSlots conv1;
  std::vector<PointCN> l1_1;
  DiffPool down1;
  std::vector<OAFilter> l2;
  DiffUnpool up1;
  std::vector<PointCN> l1_2;
  ConvSlots output;
  // The block of stage |stage| of the model described by |config| and |tables|.
  static OanBlock find(const ModelTables& tables, const ModelConfig& config, int stage);
  std::int64_t channels() const { return conv1.c_out; }
  std::int64_t clusters() const { return down1.clusters(); }
};

// Every module output, named as in the fixtures' train/activations_stage0/<module>, plus what
// each layer's backward reads.
template <class T>
struct OanBlockSaved {
  std::vector<T> conv1;              // B×C×N
  std::vector<std::vector<T>> l1_1;  // per PointCN, B×C×N; the last is x1_1 ("l1_1")
  std::vector<T> down1;              // B×C×K
  std::vector<std::vector<T>> l2;    // per OAFilter, B×C×K; the last is x2 ("l2")
  std::vector<T> up1;                // B×C×N
  std::vector<T> concat;             // B×2C×N, [x1_1, up1]
  std::vector<std::vector<T>> l1_2;  // per PointCN, B×C×N; the last is "l1_2"
  std::vector<T> logits;             // B×N ("output", B×1×N)

  std::vector<PointCNSaved<T>> l1_1_saved, l1_2_saved;
  DiffPoolSaved<T> down1_saved;
  std::vector<OAFilterSaved<T>> l2_saved;
  DiffUnpoolSaved<T> up1_saved;
};

// |in|: B×C_in×N. Logits land in saved.logits.
template <class T>
void oan_block_forward(const T* in, const OanBlock& block, const Arenas<T>& arenas,
                       std::int64_t batch, std::int64_t points, bool training,
                       OanBlockSaved<T>& saved);

// |d_in|: B×C_in×N or null, |d_logits|: B×N, |in|: the forward input.
template <class T>
void oan_block_backward(T* d_in, const T* d_logits, const T* in, const OanBlock& block,
                        const Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                        const OanBlockSaved<T>& saved);

}  // namespace oanet::reference
