#include "host/data/dump_file.h"

#include <cmath>
#include <vector>

#include "base/error.h"
#include "host/data/rotation_check.h"

namespace oanet {
namespace {

std::string dataset_path(const char* group, std::int64_t index) {
  return std::string("/") + group + "/" + std::to_string(index);
}

// -1 when the product does not fit (a crafted extent): it then matches no expected count.
std::int64_t element_count(const std::vector<std::int64_t>& shape) {
  std::int64_t n = 1;
  for (auto d : shape)
    if (__builtin_mul_overflow(n, d, &n)) return -1;
  return n;
}

// Reads one field of one pair; names the file, pair and field in every error.
class PairReader {
 public:
  PairReader(const Hdf5File& file, std::int64_t index) : file_(file), index_(index) {}

  std::vector<std::int64_t> shape(const char* group) const {
    OANET_CHECK(file_.exists(std::string("/") + group), where(group),
                ": group is missing (not an OANet dump, or written by an incomplete tool)");
    const std::string path = dataset_path(group, index_);
    OANET_CHECK(file_.exists(path), where(group), ": dataset is missing");
    return file_.shape(path);
  }

  // Reads |group| after checking it holds |elements| values; |expected| says what in errors.
  std::vector<float> read(const char* group, std::int64_t elements,
                          const std::string& expected) const {
    const std::vector<std::int64_t> found = shape(group);
    OANET_CHECK(element_count(found) == elements, where(group), ": shape ", shape_to_string(found),
                ", expected ", expected);
    try {
      return file_.read<float>(dataset_path(group, index_)).data;
    } catch (const Error& e) {
      throw Error(where(group) + ": " + e.what());
    }
  }

  void check_finite(const char* group, const std::vector<float>& values, bool allow_inf) const {
    for (std::size_t i = 0; i < values.size(); ++i) {
      const bool bad = std::isnan(values[i]) || (!allow_inf && std::isinf(values[i]));
      OANET_CHECK(!bad, where(group), ": element ", i, " is ", values[i],
                  " (the dump is corrupt: regenerate this pair)");
    }
  }

  std::string where(const char* group) const {
    return file_.path() + ": pair " + std::to_string(index_) + ", field '" + group + "'";
  }

 private:
  const Hdf5File& file_;
  std::int64_t index_;
};

std::int64_t read_point_count(const PairReader& reader) {
  const std::vector<std::int64_t> s = reader.shape("xs");
  OANET_CHECK(s.size() == 3 && s[0] == 1 && s[2] == 4, reader.where("xs"), ": shape ",
              shape_to_string(s), ", expected 1xNx4");
  OANET_CHECK(s[1] >= kMinCorrespondences, reader.where("xs"), ": only ", s[1],
              " correspondences, at least ", kMinCorrespondences,
              " are needed (drop this pair from the dump)");
  return s[1];
}

std::vector<float> read_labels(const PairReader& reader, std::int64_t n) {
  const std::vector<std::int64_t> s = reader.shape("ys");
  OANET_CHECK(s.size() == 2 && s[0] == n && s[1] >= 1, reader.where("ys"), ": shape ",
              shape_to_string(s), ", expected ", n, "x1");
  std::vector<float> all = reader.read("ys", element_count(s), std::to_string(n) + "x1");
  std::vector<float> ys(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) ys[i] = all[i * s[1]];  // column 0: the episym label
  return ys;
}

template <std::size_t K>
std::array<float, K> to_array(const std::vector<float>& v) {
  std::array<float, K> a{};
  for (std::size_t i = 0; i < K; ++i) a[i] = v[i];
  return a;
}

void check_record(const PairRecord& p, const std::string& where) {
  const auto n = static_cast<std::size_t>(p.points);
  OANET_CHECK(p.points >= kMinCorrespondences, where, ": the pair has ", p.points,
              " correspondences, at least ", kMinCorrespondences, " are needed");
  OANET_CHECK(
      p.xs.size() == 4 * n && p.ys.size() == n && p.ratios.size() == n && p.mutuals.size() == n,
      where, ": the fields disagree with its ", p.points, " points: xs ", p.xs.size(), ", ys ",
      p.ys.size(), ", ratios ", p.ratios.size(), ", mutuals ", p.mutuals.size());
}

}  // namespace

DumpWriter::DumpWriter(const std::string& path)
    : output_(path), file_(output_.temporary(), Hdf5File::Mode::kTruncate) {}

void DumpWriter::append(const PairRecord& p) {
  check_record(p, output_.target() + ": pair " + std::to_string(count_));
  const std::int64_t n = p.points, i = count_;
  file_.write(dataset_path("xs", i), p.xs.data(), {1, n, 4});
  file_.write(dataset_path("ys", i), p.ys.data(), {n, 1});
  file_.write(dataset_path("Rs", i), p.R.data(), {3, 3});
  file_.write(dataset_path("ts", i), p.t.data(), {3, 1});
  file_.write(dataset_path("ratios", i), p.ratios.data(), {n});
  file_.write(dataset_path("mutuals", i), p.mutuals.data(), {n});
  file_.write(dataset_path("cx1s", i), &p.cx1, {1});
  file_.write(dataset_path("cy1s", i), &p.cy1, {1});
  file_.write(dataset_path("cx2s", i), &p.cx2, {1});
  file_.write(dataset_path("cy2s", i), &p.cy2, {1});
  file_.write(dataset_path("f1s", i), p.f1.data(), {1, 2});
  file_.write(dataset_path("f2s", i), p.f2.data(), {1, 2});
  ++count_;
}

void DumpWriter::commit() {
  file_.flush();
  file_.close();
  output_.commit();
}

std::int64_t dump_pair_count(const Hdf5File& file) {
  std::int64_t count = -1;
  for (const char* group : kDumpGroups) {
    OANET_CHECK(file.exists(std::string("/") + group), file.path(), ": group '", group,
                "' is missing: not an OANet dump (expected groups xs ys Rs ts ratios mutuals "
                "cx1s cy1s cx2s cy2s f1s f2s)");
    const auto n = static_cast<std::int64_t>(file.list(std::string("/") + group).size());
    OANET_CHECK(count < 0 || n == count, file.path(), ": group '", group, "' holds ", n,
                " pairs but 'xs' holds ", count, " (the dump is incomplete)");
    count = n;
  }
  OANET_CHECK(count > 0, file.path(), ": the dump holds no pairs");
  return count;
}

PairRecord read_pair_record(const Hdf5File& file, std::int64_t index) {
  const PairReader r(file, index);
  PairRecord p;
  p.points = read_point_count(r);
  const std::int64_t n = p.points;
  const std::string n_text = std::to_string(n);
  p.xs = r.read("xs", 4 * n, "1x" + n_text + "x4");
  r.check_finite("xs", p.xs, false);
  p.ys = read_labels(r, n);
  r.check_finite("ys", p.ys, true);
  const std::vector<float> R = r.read("Rs", 9, "3x3");
  r.check_finite("Rs", R, false);
  p.R = to_array<9>(R);
  const std::string why = why_not_a_rotation({R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8]});
  OANET_CHECK(why.empty(), r.where("Rs"), ": ", why, " (regenerate this pair)");
  const std::vector<float> t = r.read("ts", 3, "3x1");
  r.check_finite("ts", t, false);
  p.t = to_array<3>(t);
  p.ratios = r.read("ratios", n, n_text);
  r.check_finite("ratios", p.ratios, false);
  p.mutuals = r.read("mutuals", n, n_text);
  r.check_finite("mutuals", p.mutuals, false);
  p.cx1 = r.read("cx1s", 1, "1")[0];
  p.cy1 = r.read("cy1s", 1, "1")[0];
  p.cx2 = r.read("cx2s", 1, "1")[0];
  p.cy2 = r.read("cy2s", 1, "1")[0];
  p.f1 = to_array<2>(r.read("f1s", 2, "1x2"));
  p.f2 = to_array<2>(r.read("f2s", 2, "1x2"));
  return p;
}

}  // namespace oanet
