// The predictions file. Layout: prediction_file.h.
#include "host/eval/prediction_file.h"

#include <algorithm>

#include "base/error.h"
#include "host/eval/calibrated_pair.h"
#include "host/geometry/fundamental.h"

namespace oanet {
namespace {

constexpr const char* kFormatName = "oanet-vk predictions";
constexpr std::int64_t kFormatVersion = 1;

std::string field(const char* group, std::int64_t index) {
  return std::string("/") + group + "/" + std::to_string(index);
}

}  // namespace

SavedPrediction make_saved_prediction(const Sample& pair, const ForwardResult& result) {
  OANET_CHECK(!result.stages.empty(), "pair ", pair.index, ": the model returned no stage");
  SavedPrediction p;
  p.index = pair.index;
  p.points = pair.points;
  p.rows = pair.source_rows;
  for (const StageOutput& stage : result.stages) {
    OANET_CHECK(stage.logits.size() == static_cast<std::size_t>(pair.points) &&
                    stage.e_hat.size() == 9,
                "pair ", pair.index, ": a stage returned ", stage.logits.size(), " logits and ",
                stage.e_hat.size(), " values of E for ", pair.points,
                " correspondences (batch size 1 expected)");
    p.logits.insert(p.logits.end(), stage.logits.begin(), stage.logits.end());
    p.e_hat.insert(p.e_hat.end(), stage.e_hat.begin(), stage.e_hat.end());
  }
  std::array<double, 9> last{};
  std::copy(p.e_hat.end() - 9, p.e_hat.end(), last.begin());
  p.E = calibrated_essential(pair, last);  // the solver's E is unit norm already
  if (pair.frames) p.F = denormalize_fundamental(last, pair.frames->T1, pair.frames->T2);
  return p;
}

PredictionWriter::PredictionWriter(const std::string& path, const PredictionFileInfo& info)
    : output_(path), file_(output_.temporary(), Hdf5File::Mode::kTruncate), info_(info) {
  OANET_CHECK(info.stages >= 1, path, ": a predictions file needs at least one stage");
  file_.write_attribute("/", "format", std::string(kFormatName));
  file_.write_attribute("/", "format_version", kFormatVersion);
  file_.write_attribute("/", "data", info.data_path);
  file_.write_attribute("/", "checkpoint", info.checkpoint_path);
  file_.write_attribute("/", "use_fundamental", std::int64_t{info.use_fundamental ? 1 : 0});
  file_.write_attribute("/", "stages", info.stages);
}

void PredictionWriter::append(const SavedPrediction& p) {
  const std::int64_t s = info_.stages, n = p.points;
  const std::string where = output_.target() + ": pair " + std::to_string(p.index);
  OANET_CHECK(static_cast<std::int64_t>(p.logits.size()) == s * n &&
                  static_cast<std::int64_t>(p.e_hat.size()) == s * 9 &&
                  static_cast<std::int64_t>(p.rows.size()) == n,
              where, ": ", p.logits.size(), " logits, ", p.e_hat.size(), " values of E and ",
              p.rows.size(), " rows do not fit ", s, " stages of ", n, " correspondences");
  OANET_CHECK(p.F.has_value() == info_.use_fundamental, where, ": a pixel F is saved exactly in "
              "fundamental mode");
  OANET_CHECK(!file_.exists(field("logits", p.index)), where, ": the pair was saved before");
  file_.write(field("logits", p.index), p.logits.data(), {s, n});
  file_.write(field("e_hat", p.index), p.e_hat.data(), {s, 9});
  file_.write(field("E", p.index), p.E.data(), {3, 3});
  if (p.F) file_.write(field("F", p.index), p.F->data(), {3, 3});
  file_.write(field("rows", p.index), p.rows.data(), {n});
}

void PredictionWriter::commit() {
  file_.flush();
  file_.close();
  output_.commit();
}

PredictionFileInfo read_prediction_info(const Hdf5File& file) {
  OANET_CHECK(file.has_attribute("/", "format") &&
                  file.read_attribute_string("/", "format") == kFormatName,
              file.path(), " is not a predictions file of oanet eval --save-predictions");
  const std::int64_t version = file.read_attribute_int("/", "format_version");
  OANET_CHECK(version == kFormatVersion, file.path(), ": predictions format version ", version,
              " is not supported (this build reads ", kFormatVersion, ")");
  PredictionFileInfo info;
  info.data_path = file.read_attribute_string("/", "data");
  info.checkpoint_path = file.read_attribute_string("/", "checkpoint");
  info.use_fundamental = file.read_attribute_int("/", "use_fundamental") != 0;
  info.stages = file.read_attribute_int("/", "stages");
  return info;
}

std::vector<std::int64_t> saved_pair_indices(const Hdf5File& file) {
  std::vector<std::int64_t> indices;
  if (!file.exists("/logits")) return indices;
  for (const std::string& name : file.list("/logits")) {
    OANET_CHECK(!name.empty() && name.find_first_not_of("0123456789") == std::string::npos,
                file.path(), ": '/logits/", name, "' is not named by a pair index");
    indices.push_back(std::stoll(name));
  }
  std::sort(indices.begin(), indices.end());
  return indices;
}

SavedPrediction read_saved_prediction(const Hdf5File& file, std::int64_t index) {
  const PredictionFileInfo info = read_prediction_info(file);
  const std::string where = file.path() + ": pair " + std::to_string(index);
  OANET_CHECK(file.exists(field("logits", index)), where, ", field 'logits': missing");
  const std::vector<std::int64_t> shape = file.shape(field("logits", index));
  OANET_CHECK(shape.size() == 2 && shape[0] == info.stages, where, ", field 'logits': shape ",
              shape_to_string(shape), ", expected ", info.stages, "xN");
  SavedPrediction p;
  p.index = index;
  p.points = shape[1];
  const auto read = [&](const char* group, const std::vector<std::int64_t>& expected) {
    OANET_CHECK(file.exists(field(group, index)), where, ", field '", group, "': missing");
    return file.read<double>(field(group, index), expected).data;
  };
  p.logits = read("logits", shape);
  p.e_hat = read("e_hat", {info.stages, 9});
  const std::vector<double> E = read("E", {3, 3});
  std::copy(E.begin(), E.end(), p.E.begin());
  if (info.use_fundamental) {
    const std::vector<double> F = read("F", {3, 3});
    p.F.emplace();
    std::copy(F.begin(), F.end(), p.F->begin());
  }
  OANET_CHECK(file.exists(field("rows", index)), where, ", field 'rows': missing");
  const std::vector<std::int64_t> rows_shape = file.shape(field("rows", index));
  OANET_CHECK(rows_shape == std::vector<std::int64_t>{p.points}, where, ", field 'rows': shape ",
              shape_to_string(rows_shape), ", expected ", p.points);
  p.rows = file.read<std::int64_t>(field("rows", index)).data;
  return p;
}

}  // namespace oanet
