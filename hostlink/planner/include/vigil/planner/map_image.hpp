// Pictures of a configuration map (paper Figs. 7 and 8): the flat grayscale map (theta_R
// vertical, t horizontal) with its cylindrical view beside it and paths drawn over both.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "vigil/core/result.hpp"
#include "vigil/core/types.hpp"
#include "vigil/planner/config_map.hpp"

namespace vigil::planner {

struct MapOverlay {
  std::vector<Scalar> theta_rad;          ///< table angle per column (any unwrapping)
  std::array<std::uint8_t, 3> rgb{255, 0, 0};
};

struct MapImageOptions {
  int flat_width_px = 900;      ///< flat map panel (t axis)
  int height_px = 360;          ///< both panels (theta axis of the flat map)
  int cylinder_width_px = 600;  ///< cylindrical panel (t along the cylinder's axis)
};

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

/// Left panel: f as gray (0 black, 1 white), theta = 0 at the bottom, increasing upwards.
/// Right panel: the map wrapped on a cylinder whose axis is t, seen from two sides
/// (upper half: theta around 0 facing the viewer; lower half: theta around 180 deg), shaded.
[[nodiscard]] RgbImage render_map(const ConfigMap& map, const std::vector<MapOverlay>& paths,
                                  const MapImageOptions& options = {});

enum class ImageError : std::uint8_t { OpenFailed, EncodeFailed, EmptyImage };
const char* to_string(ImageError e) noexcept;

/// Writes an RGB PNG with libpng; errors name the file.
[[nodiscard]] Status<Error<ImageError>> write_png(const std::filesystem::path& file,
                                                  const RgbImage& image);

}  // namespace vigil::planner
