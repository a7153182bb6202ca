#include "vigil/planner/config_map.hpp"

#include <algorithm>

namespace vigil::planner {

float ConfigMap::min_value() const noexcept {
  return f_.empty() ? 0.0F : *std::min_element(f_.begin(), f_.end());
}

float ConfigMap::max_value() const noexcept {
  return f_.empty() ? 0.0F : *std::max_element(f_.begin(), f_.end());
}

double ConfigMap::forbidden_fraction() const noexcept {
  if (f_.empty()) return 0.0;
  const auto zeros = std::count_if(f_.begin(), f_.end(), [](float v) { return v <= 0.0F; });
  return static_cast<double>(zeros) / static_cast<double>(f_.size());
}

ConfigMap ConfigMap::max_of(const std::vector<ConfigMap>& maps) {
  if (maps.empty()) return {};
  ConfigMap out(maps.front().rows(), maps.front().cols(), 0.0F);
  for (const ConfigMap& m : maps) {
    if (m.rows() != out.rows() || m.cols() != out.cols()) continue;
    for (std::size_t i = 0; i < out.f_.size(); ++i) out.f_[i] = std::max(out.f_[i], m.f_[i]);
  }
  return out;
}

}  // namespace vigil::planner
