// The network's predictions of an evaluation, one HDF5 file (oanet eval --save-predictions;
// layout documented in docs/data.md, "Predictions"). Like the dump, one group per field and one
// dataset per pair named by the pair's decimal index in the dump:
//   /                 attributes format = "oanet-vk predictions", format_version = 1,
//                     data, checkpoint (paths), use_fundamental (0/1), stages (S)
//   /logits/<i>       S×N float64: every stage's logits, stage 0 first
//   /e_hat/<i>        S×9 float64: every stage's eight-point output, row-major (E; in fundamental
//                     mode the F of the Hartley frames)
//   /E/<i>            3×3 float64: the final essential matrix (last stage; in fundamental mode
//                     K2ᵀ T2ᵀ F_n T1 K1), unit norm
//   /F/<i>            3×3 float64, fundamental mode only: the final F in pixels, T2ᵀ F_n T1,
//                     unit norm
//   /rows/<i>         N int64: the row of xs/<i> in the dump of each correspondence (the
//                     ratio/mutual filters drop rows)
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "base/atomic_file.h"
#include "host/core/hdf5_file.h"
#include "host/core/model_api.h"
#include "host/data/dataset.h"

namespace oanet {

struct PredictionFileInfo {
  std::string data_path, checkpoint_path;
  bool use_fundamental = false;
  std::int64_t stages = 0;
};

// One pair's record of the file.
struct SavedPrediction {
  std::int64_t index = 0;             // the pair's index in the dump
  std::int64_t points = 0;            // N
  std::vector<double> logits;         // S×N
  std::vector<double> e_hat;          // S×9
  std::array<double, 9> E{};          // final essential matrix
  std::optional<std::array<double, 9>> F;  // final pixel F (fundamental mode)
  std::vector<std::int64_t> rows;     // N
};

// The record of |pair| (batch size 1) from the model's |result|.
SavedPrediction make_saved_prediction(const Sample& pair, const ForwardResult& result);

// Writes pairs into a file that replaces |path| on commit() (base/atomic_file.h): until
// then |path| is untouched, and an uncommitted writer leaves it as it was.
class PredictionWriter {
 public:
  PredictionWriter(const std::string& path, const PredictionFileInfo& info);
  // Throws oanet::Error when |prediction| has another stage count than the file or sizes that
  // disagree with its N, or when its pair index was written before.
  void append(const SavedPrediction& prediction);
  void commit();

 private:
  AtomicFile output_;
  Hdf5File file_;
  PredictionFileInfo info_;
};

// Reading a predictions file back. Errors name the file, the pair and the field.
PredictionFileInfo read_prediction_info(const Hdf5File& file);
std::vector<std::int64_t> saved_pair_indices(const Hdf5File& file);  // ascending
SavedPrediction read_saved_prediction(const Hdf5File& file, std::int64_t index);

}  // namespace oanet
