// The fast CPU network's OANet stage (reference::OanBlock describes its layers; the order of
// operations is the reference's, oan_block.h), on this folder's layers.
// Gradient contract: parameter gradients accumulate; d_in overwrites (skipped when null).
#pragma once
#include <vector>

#include "host/cpu/diff_pool.h"
#include "host/cpu/diff_unpool.h"
#include "host/cpu/oafilter.h"
#include "host/cpu/pointcn.h"
#include "host/reference/oan_block.h"

namespace oanet::cpu {

// Every module output (as reference::OanBlockSaved names them) and what each layer's backward
// reads.
template <class T>
struct OanBlockSaved {
  std::vector<T> conv1;              // B×C×N
  std::vector<std::vector<T>> l1_1;  // per PointCN, B×C×N; the last is x1_1
  std::vector<T> down1;              // B×C×K
  std::vector<std::vector<T>> l2;    // per OAFilter, B×C×K; the last is x2
  std::vector<T> concat;             // B×2C×N, [x1_1, up1]
  std::vector<std::vector<T>> l1_2;  // per PointCN, B×C×N
  std::vector<T> logits;             // B×N

  std::vector<PointCNSaved<T>> l1_1_saved, l1_2_saved;
  DiffPoolSaved<T> down1_saved;
  std::vector<OAFilterSaved<T>> l2_saved;
  DiffUnpoolSaved<T> up1_saved;
};

// |in|: B×C_in×N. Logits land in saved.logits.
template <class T>
void oan_block_forward(const T* in, const reference::OanBlock& block,
                       const reference::Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                       bool training, OanBlockSaved<T>& saved);

// |d_in|: B×C_in×N or null, |d_logits|: B×N, |in|: the forward input.
template <class T>
void oan_block_backward(T* d_in, const T* d_logits, const T* in, const reference::OanBlock& block,
                        const reference::Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                        const OanBlockSaved<T>& saved);

}  // namespace oanet::cpu
