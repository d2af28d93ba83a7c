// The predictions file of oanet eval --save-predictions (host/eval/prediction_file.h): what a
// forward returned goes in and comes back bit for bit, named by the dump's pair index, in both
// modes; and the writer refuses what does not fit.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "host/data/dataset.h"
#include "host/data/synthetic_pairs.h"
#include "host/eval/prediction_file.h"
#include "host/geometry/fundamental.h"
#include "tests/support/expect_error.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

Sample sample(std::int64_t index, bool fundamental) {
  SynthOptions o;
  o.points = o.min_points = 50;
  o.seed = 5;
  DataOptions d;
  d.use_ratio = 1;  // some rows are filtered out: the file must say which remain
  d.use_fundamental = fundamental;
  return make_sample(synthesize_pair(o, index), d, index, "p");
}

// A two-stage output with values that are not round in binary.
ForwardResult forward_of(const Sample& s) {
  ForwardResult r;
  for (int stage = 0; stage < 2; ++stage) {
    StageOutput out;
    for (std::int64_t i = 0; i < s.points; ++i) out.logits.push_back(0.1 * i - 1.0 / (stage + 3));
    for (int k = 0; k < 9; ++k) out.e_hat.push_back(std::sin(1.0 + k + stage) / 3);
    r.stages.push_back(out);
  }
  return r;
}

TEST(PredictionFile, RoundTripsEveryStageBitForBitUnderTheDumpsPairIndex) {
  for (const bool fundamental : {false, true}) {
    const test::TempPath path("predictions.h5");
    const std::vector<Sample> samples = {sample(4, fundamental), sample(9, fundamental)};
    std::vector<SavedPrediction> saved;
    {
      PredictionWriter writer(path.str(), {"data.h5", "model.h5", fundamental, 2});
      for (const Sample& s : samples) {
        saved.push_back(make_saved_prediction(s, forward_of(s)));
        writer.append(saved.back());
      }
      EXPECT_FALSE(std::filesystem::exists(path.str()));  // only on commit
      writer.commit();
    }
    const Hdf5File file(path.str(), Hdf5File::Mode::kRead);
    const PredictionFileInfo info = read_prediction_info(file);
    EXPECT_EQ(info.data_path, "data.h5");
    EXPECT_EQ(info.checkpoint_path, "model.h5");
    EXPECT_EQ(info.use_fundamental, fundamental);
    EXPECT_EQ(info.stages, 2);
    EXPECT_EQ(saved_pair_indices(file), (std::vector<std::int64_t>{4, 9}));
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const SavedPrediction back = read_saved_prediction(file, samples[k].index);
      const ForwardResult f = forward_of(samples[k]);
      std::vector<double> logits = f.stages[0].logits;
      logits.insert(logits.end(), f.stages[1].logits.begin(), f.stages[1].logits.end());
      EXPECT_EQ(back.logits, logits);
      EXPECT_EQ(back.e_hat.size(), 18u);
      EXPECT_TRUE(std::equal(f.stages[1].e_hat.begin(), f.stages[1].e_hat.end(),
                             back.e_hat.begin() + 9));
      EXPECT_EQ(back.E, saved[k].E);
      EXPECT_EQ(back.rows, samples[k].source_rows);
      EXPECT_LT(back.rows.size(), 50u);
      ASSERT_EQ(back.F.has_value(), fundamental);
      std::array<double, 9> last{};
      std::copy(f.stages[1].e_hat.begin(), f.stages[1].e_hat.end(), last.begin());
      if (fundamental) {
        // E through T and K, F through T: the conversions of host/geometry/fundamental.h.
        EXPECT_EQ(back.E, essential_from_network_fundamental(last, *samples[k].frames));
        EXPECT_EQ(*back.F, denormalize_fundamental(last, samples[k].frames->T1,
                                                   samples[k].frames->T2));
      } else {
        EXPECT_EQ(back.E, last);
      }
    }
  }
}

TEST(PredictionFile, WriterRefusesWhatDoesNotFitAndAReaderNamesTheField) {
  const test::TempPath path("predictions.h5");
  const Sample s = sample(0, false);
  PredictionWriter writer(path.str(), {"d", "m", false, 2});
  SavedPrediction p = make_saved_prediction(s, forward_of(s));
  writer.append(p);
  test::expect_error_naming([&] { writer.append(p); }, {"pair 0", "saved before"});
  p.index = 1;
  p.logits.pop_back();
  test::expect_error_naming([&] { writer.append(p); }, {"pair 1", "do not fit 2 stages"});
  writer.commit();
  const Hdf5File file(path.str(), Hdf5File::Mode::kRead);
  test::expect_error_naming([&] { read_saved_prediction(file, 7); },
                            {path.str(), "pair 7", "field 'logits'", "missing"});
}

}  // namespace
}  // namespace oanet
