// Pictures of a configuration map (paper Figs. 7 and 8): the flat map (theta_R vertical, t
// horizontal) with its cylindrical view beside it, paths drawn over both, axes with ticks and
// labels, a colour bar for f and a legend (docs/tools/vigil-plan.md).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vigil/core/result.hpp"
#include "vigil/core/types.hpp"
#include "vigil/planner/config_map.hpp"

namespace vigil::planner {

struct MapOverlay {
  std::vector<Scalar> theta_rad;  ///< table angle per column (any unwrapping)
  std::array<std::uint8_t, 3> rgb{255, 0, 0};
  std::string label;  ///< legend text (empty: not in the legend)
};

struct MapImageOptions {
  int flat_width_px = 900;      ///< flat map panel (t axis)
  int height_px = 360;          ///< both panels (theta axis of the flat map)
  int cylinder_width_px = 600;  ///< cylindrical panel (t along the cylinder's axis)
  Scalar dt_s = 0.0;            ///< time per map column (0: the axis counts steps)
  std::string title;            ///< printed above the panels (empty: a default)
};

/// Where the panels sit in the picture (margins hold the axes, labels, colour bar, legend).
struct MapLayout {
  int flat_x = 0, flat_y = 0;          ///< top-left pixel of the flat map
  int cylinder_x = 0, cylinder_y = 0;  ///< top-left pixel of the cylindrical view
  int colorbar_x = 0, colorbar_y = 0;  ///< top-left pixel of the colour bar
  int width = 0, height = 0;           ///< whole picture
};
[[nodiscard]] MapLayout map_layout(const MapImageOptions& options) noexcept;

/// Colour of a map value: f = 0 (forbidden) light grey, 0 < f <= 1 pale yellow to dark green.
[[nodiscard]] std::array<std::uint8_t, 3> map_color(float f) noexcept;

/// An 8-bit RGB image held in memory.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< row-major, 3 bytes per pixel, row 0 at the top
  [[nodiscard]] std::array<std::uint8_t, 3> pixel(int x, int y) const noexcept {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

/// Left panel: f by map_color(), theta = 0 at the bottom, increasing upwards, axes in deg and
/// s (or steps). Right panel: the map wrapped on a cylinder whose axis is t, seen from two
/// sides (upper half: theta around 0 facing the viewer; lower half: around 180 deg), shaded.
[[nodiscard]] RgbImage render_map(const ConfigMap& map, const std::vector<MapOverlay>& paths,
                                  const MapImageOptions& options = {});

enum class ImageError : std::uint8_t { OpenFailed, EncodeFailed, EmptyImage };
const char* to_string(ImageError e) noexcept;

/// Writes an RGB PNG with libpng; errors name the file.
[[nodiscard]] Status<Error<ImageError>> write_png(const std::filesystem::path& file,
                                                  const RgbImage& image);

}  // namespace vigil::planner
