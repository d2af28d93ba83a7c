#include "layers/workspace.h"

#include <algorithm>

#include "base/error.h"

namespace oanet::layers {

WorkspaceSizes workspace_sizes(const ModelConfig& config, std::uint32_t batch, std::uint32_t points,
                               Precision precision) {
  const std::uint64_t b = batch, n = points, c = config.net_channels, k = config.clusters;
  const std::uint64_t cin =
      static_cast<std::uint64_t>(config.stage_input_channels(config.iter_num));
  WorkspaceSizes s;
  s.activation = b * std::max(2 * c * n, c * k);
  s.activated = precision == Precision::kExact ? s.activation : 1;
  s.weight_grad = b * std::max({2 * c * c, k * k, k * c, c * cin});
  s.embed = b * k * n;
  s.normalizer = 2 * b * std::max(k, n);
  s.point_grad = b * c * n;
  s.cluster = b * c * k;
  return s;
}

Workspace::Workspace(rt::Context& context, const WorkspaceSizes& sizes, rt::Element maps)
    : maps_(maps) {
  activated = allocate_floats(context, sizes.activated);
  d_activated = allocate_floats(context, sizes.activation);
  d_weight = allocate_floats(context, sizes.weight_grad);
  normalizer = allocate_floats(context, sizes.normalizer);
  d_hidden = allocate_floats(context, sizes.point_grad);
  pool_first_ = allocate_floats(context, sizes.embed);
  pool_second_ = allocate_floats(context, sizes.embed);
  oafilter_first_ = allocate_floats(context, sizes.cluster);
  for (rt::Buffer& b : oafilter_maps_) b = allocate_floats(context, sizes.cluster);
}

FeatureMap Workspace::view(const rt::Buffer& buffer, std::uint32_t batch, std::uint32_t channels,
                           std::uint32_t length, rt::Element element, std::uint32_t pitch) {
  const FeatureMap shape{{}, batch, channels, length, pitch};
  const std::uint64_t n = shape.count();
  OANET_CHECK(pitch == 0 || pitch >= length, "workspace: rows of ", length, " elements cannot be ",
              pitch, " apart");
  OANET_CHECK(n * rt::element_bytes(element) <= buffer.size_bytes(), "workspace: a ", batch, "×",
              channels, "×", length, " map (rows ", shape.row_pitch(),
              " apart) does not fit its scratch buffer of ", buffer.size_bytes(),
              " bytes (workspace_sizes is too small for this layer)");
  return {rt::element_range(buffer, element, 0, n), batch, channels, length, pitch};
}

FeatureMap Workspace::pool_logits(std::uint32_t b, std::uint32_t k, std::uint32_t n,
                                  std::uint32_t pitch) const {
  return view(pool_first_, b, k, n, rt::Element::kFloat32, pitch);
}
FeatureMap Workspace::pool_exp_lo(std::uint32_t b, std::uint32_t k, std::uint32_t n,
                                  std::uint32_t pitch) const {
  return view(pool_second_, b, k, n, rt::Element::kFloat32, pitch);
}
FeatureMap Workspace::pool_d_assignment(std::uint32_t b, std::uint32_t k, std::uint32_t n) const {
  return view(pool_second_, b, k, n);
}
FeatureMap Workspace::pool_d_logits(std::uint32_t b, std::uint32_t k, std::uint32_t n) const {
  return view(pool_first_, b, k, n);
}

FeatureMap Workspace::oafilter_t2(std::uint32_t b, std::uint32_t c, std::uint32_t k) const {
  return view(oafilter_first_, b, k, c, maps_);
}
FeatureMap Workspace::oafilter_d_v(std::uint32_t b, std::uint32_t c, std::uint32_t k) const {
  return view(oafilter_first_, b, c, k);
}
FeatureMap Workspace::oafilter_d_t2(std::uint32_t b, std::uint32_t c, std::uint32_t k) const {
  return view(oafilter_maps_[0], b, k, c);
}
FeatureMap Workspace::oafilter_d_t(std::uint32_t b, std::uint32_t c, std::uint32_t k) const {
  return view(oafilter_maps_[1], b, k, c);
}
FeatureMap Workspace::oafilter_d_h(std::uint32_t b, std::uint32_t c, std::uint32_t k) const {
  return view(oafilter_maps_[2], b, c, k);
}

std::uint64_t Workspace::bytes() const {
  std::uint64_t total = activated.size_bytes() + d_activated.size_bytes() + d_weight.size_bytes() +
                        normalizer.size_bytes() + d_hidden.size_bytes() + pool_first_.size_bytes() +
                        pool_second_.size_bytes() + oafilter_first_.size_bytes();
  for (const rt::Buffer& b : oafilter_maps_) total += b.size_bytes();
  return total;
}

}  // namespace oanet::layers
