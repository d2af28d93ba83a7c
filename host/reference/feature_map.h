// Shapes and Eigen views of the CPU reference's feature maps.
//
// Legend: B (batch), C (channels), N (points), K (clusters). A feature map is B×C×P row-major
// (sample, channel, point) — the PyTorch B×C×P×1 tensor without its trailing 1 — where P is N for
// point features and K for cluster features. Every layer works on flat buffers of that layout
// viewed through Eigen::Map, so nothing is copied or re-laid out between layers.
#pragma once
#include <Eigen/Core>
#include <cstdint>

namespace oanet::reference {

// Loops over fewer values than this run on one thread: a parallel region costs more than the work
// (and far more on a loaded machine, where OpenMP's spinning threads compete with it).
inline constexpr std::int64_t kParallelMinValues = std::int64_t{1} << 15;

struct FeatureShape {
  std::int64_t batch = 0;     // B
  std::int64_t channels = 0;  // C
  std::int64_t points = 0;    // P (N or K)
  std::int64_t sample_size() const { return channels * points; }
  std::int64_t size() const { return batch * channels * points; }
};

template <class T>
using MatrixRM = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <class T>
using MapRM = Eigen::Map<MatrixRM<T>>;
template <class T>
using ConstMapRM = Eigen::Map<const MatrixRM<T>>;
template <class T>
using VectorX = Eigen::Matrix<T, Eigen::Dynamic, 1>;

// Sample |b| of a B×C×P map as a C×P matrix.
template <class T>
MapRM<T> sample_matrix(T* data, const FeatureShape& s, std::int64_t b) {
  return MapRM<T>(data + b * s.sample_size(), s.channels, s.points);
}
template <class T>
ConstMapRM<T> sample_matrix(const T* data, const FeatureShape& s, std::int64_t b) {
  return ConstMapRM<T>(data + b * s.sample_size(), s.channels, s.points);
}

}  // namespace oanet::reference
