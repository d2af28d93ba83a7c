#include "host/reference/model_inputs.h"

#include "base/error.h"
#include "host/geometry/geometry_loss.h"

namespace oanet::reference {

template <class T>
ModelInputs<T> ModelInputs<T>::from_batch(const Batch& batch) {
  const std::int64_t b_count = batch.batch, n = batch.points, s = batch.side_channels;
  const auto expect = [](const std::vector<float>& v, std::int64_t size, const char* name) {
    OANET_CHECK(static_cast<std::int64_t>(v.size()) == size, "batch field '", name, "' has ",
                v.size(), " values; expected ", size, " for its B, N and side channels");
  };
  expect(batch.xs, b_count * n * 4, "xs");
  expect(batch.ys, b_count * n, "ys");
  expect(batch.sides, b_count * n * s, "sides");
  expect(batch.Rs, b_count * 9, "Rs");
  expect(batch.ts, b_count * 3, "ts");
  expect(batch.virt, b_count * kVirtualPoints * 4, "virt");
  OANET_CHECK(batch.frames.empty() || static_cast<std::int64_t>(batch.frames.size()) == b_count,
              "batch field 'frames' has ", batch.frames.size(), " entries; expected 0 or ",
              b_count);

  ModelInputs in;
  in.batch = b_count;
  in.points = n;
  in.side_channels = s;
  in.xs.assign(batch.xs.begin(), batch.xs.end());
  in.ys.assign(batch.ys.begin(), batch.ys.end());
  in.virt.assign(batch.virt.begin(), batch.virt.end());
  in.frames = batch.frames;
  const std::int64_t c_in = 4 + s;
  in.features.resize(b_count * c_in * n);
  for (std::int64_t b = 0; b < b_count; ++b)
    for (std::int64_t i = 0; i < n; ++i) {
      for (std::int64_t c = 0; c < 4; ++c)
        in.features[(b * c_in + c) * n + i] = T(batch.xs[(b * n + i) * 4 + c]);
      for (std::int64_t c = 0; c < s; ++c)
        in.features[(b * c_in + 4 + c) * n + i] = T(batch.sides[(b * n + i) * s + c]);
    }
  in.e_gt.resize(b_count * 9);
  for (std::int64_t b = 0; b < b_count; ++b) {
    const std::vector<T> rotation(batch.Rs.begin() + b * 9, batch.Rs.begin() + b * 9 + 9);
    const std::vector<T> translation(batch.ts.begin() + b * 3, batch.ts.begin() + b * 3 + 3);
    essential_from_pose(rotation.data(), translation.data(), in.e_gt.data() + b * 9);
  }
  return in;
}

template struct ModelInputs<float>;
template struct ModelInputs<double>;

}  // namespace oanet::reference
