// Configuration map f(theta_R, t) of the paper's section IV: one revolution of the table by
// the scan's discrete time steps, values in [0, 1] (0: forbidden).
#pragma once

#include <cstddef>
#include <vector>

#include "vigil/core/types.hpp"

namespace vigil::planner {

/// Row r holds the table angle theta_r = r * dtheta (r = 0..rows-1, dtheta = 2 pi / rows),
/// column c the scan time step c. The geometry repeats every revolution, so the map is
/// periodic in theta; the table's own joint limits are the planner's business.
class ConfigMap {
 public:
  ConfigMap() = default;
  ConfigMap(std::size_t rows, std::size_t cols, float fill = 0.0F)
      : rows_(rows), cols_(cols), f_(rows * cols, fill) {}

  [[nodiscard]] std::size_t rows() const noexcept { return rows_; }
  [[nodiscard]] std::size_t cols() const noexcept { return cols_; }
  [[nodiscard]] bool empty() const noexcept { return f_.empty(); }
  /// Row spacing, rad.
  [[nodiscard]] Scalar dtheta_rad() const noexcept {
    return rows_ ? 2.0 * kPi / static_cast<Scalar>(rows_) : 0.0;
  }

  [[nodiscard]] float at(std::size_t row, std::size_t col) const noexcept {
    return f_[row * cols_ + col];
  }
  float& at(std::size_t row, std::size_t col) noexcept { return f_[row * cols_ + col]; }

  /// Smallest and largest value, and the share of cells with f = 0.
  [[nodiscard]] float min_value() const noexcept;
  [[nodiscard]] float max_value() const noexcept;
  [[nodiscard]] double forbidden_fraction() const noexcept;

  /// Cell-wise maximum of maps of the same size (the best of several IK branches).
  [[nodiscard]] static ConfigMap max_of(const std::vector<ConfigMap>& maps);

 private:
  std::size_t rows_ = 0;
  std::size_t cols_ = 0;
  std::vector<float> f_;
};

}  // namespace vigil::planner
