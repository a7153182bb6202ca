#include "vigil/planner/map_image.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

namespace vigil::planner {
namespace {

constexpr int kGapPx = 10;
constexpr std::array<std::uint8_t, 3> kBackground{40, 44, 60};

Scalar wrap_2pi(Scalar a) noexcept {
  a = std::fmod(a, 2.0 * kPi);
  return a < 0.0 ? a + 2.0 * kPi : a;
}

Scalar wrap_pi(Scalar a) noexcept {
  a = wrap_2pi(a);
  return a > kPi ? a - 2.0 * kPi : a;
}

void put(RgbImage& img, int x, int y, const std::array<std::uint8_t, 3>& c) noexcept {
  if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
  const std::size_t i = (static_cast<std::size_t>(y) * img.width + x) * 3;
  img.rgb[i] = c[0];
  img.rgb[i + 1] = c[1];
  img.rgb[i + 2] = c[2];
}

/// Line of width 3 px, clipped to [x_lo, x_hi).
void line(RgbImage& img, Scalar x0, Scalar y0, Scalar x1, Scalar y1,
          const std::array<std::uint8_t, 3>& c, int x_lo, int x_hi) noexcept {
  const Scalar len = std::max(std::abs(x1 - x0), std::abs(y1 - y0));
  const int n = std::max(1, static_cast<int>(std::ceil(len)));
  for (int i = 0; i <= n; ++i) {
    const Scalar s = static_cast<Scalar>(i) / n;
    const int x = static_cast<int>(std::lround(x0 + s * (x1 - x0)));
    const int y = static_cast<int>(std::lround(y0 + s * (y1 - y0)));
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (x + dx >= x_lo && x + dx < x_hi) put(img, x + dx, y + dy, c);
      }
    }
  }
}

}  // namespace

const char* to_string(ImageError e) noexcept {
  switch (e) {
    case ImageError::OpenFailed: return "OpenFailed";
    case ImageError::EncodeFailed: return "EncodeFailed";
    case ImageError::EmptyImage: return "EmptyImage";
  }
  return "?";
}

RgbImage render_map(const ConfigMap& map, const std::vector<MapOverlay>& paths,
                    const MapImageOptions& options) {
  RgbImage img;
  if (map.empty()) return img;
  const int wf = std::max(16, options.flat_width_px);
  const int h = std::max(32, options.height_px);
  const int wc = std::max(16, options.cylinder_width_px);
  img.width = wf + kGapPx + wc;
  img.height = h;
  img.rgb.assign(static_cast<std::size_t>(img.width) * h * 3, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < img.width; ++x) put(img, x, y, kBackground);
  }
  const auto rows = static_cast<Scalar>(map.rows());
  const auto cols = static_cast<Scalar>(map.cols());
  auto gray = [](float f, Scalar shade) {
    const auto g = static_cast<std::uint8_t>(
        std::clamp(std::lround(255.0 * std::clamp<Scalar>(f, 0.0, 1.0) * shade), 0L, 255L));
    return std::array<std::uint8_t, 3>{g, g, g};
  };
  // Row r is centred on theta = r * dtheta (as in TableLattice::row_of).
  auto row_of = [&](Scalar theta) {
    const auto r = static_cast<std::size_t>(std::floor(wrap_2pi(theta) / (2.0 * kPi) * rows + 0.5));
    return r % map.rows();
  };

  // Flat map: theta = 0 at the bottom row of pixels.
  for (int y = 0; y < h; ++y) {
    const Scalar theta = (static_cast<Scalar>(h - 1 - y) + 0.5) / h * 2.0 * kPi;
    const std::size_t r = row_of(theta);
    for (int x = 0; x < wf; ++x) {
      const auto c = std::min(static_cast<std::size_t>(x * cols / wf), map.cols() - 1);
      put(img, x, y, gray(map.at(r, c), 1.0));
    }
  }
  // Cylinder, two views: facing theta_c = 0 (upper) and theta_c = pi (lower).
  const int x0 = wf + kGapPx;
  const Scalar radius = 0.5 * (0.5 * h - 12.0);
  const std::array<Scalar, 2> centre_y{0.25 * h, 0.75 * h};
  const std::array<Scalar, 2> theta_c{0.0, kPi};
  for (int v = 0; v < 2; ++v) {
    for (int y = 0; y < h; ++y) {
      const Scalar s = (static_cast<Scalar>(y) + 0.5 - centre_y[v]) / radius;
      if (std::abs(s) > 1.0) continue;
      const Scalar phi = std::asin(-s);
      const std::size_t r = row_of(theta_c[v] + phi);
      const Scalar shade = 0.3 + 0.7 * std::cos(phi);
      for (int x = 0; x < wc; ++x) {
        const auto c = std::min(static_cast<std::size_t>(x * cols / wc), map.cols() - 1);
        put(img, x0 + x, y, gray(map.at(r, c), shade));
      }
    }
  }

  for (const MapOverlay& path : paths) {
    const std::size_t n = std::min(path.theta_rad.size(), map.cols());
    for (std::size_t t = 0; t + 1 < n; ++t) {
      const Scalar a = path.theta_rad[t];
      const Scalar b = path.theta_rad[t + 1];
      // Flat: split the segment where it wraps through 0 / 2 pi.
      const Scalar xa = (static_cast<Scalar>(t) + 0.5) * wf / cols;
      const Scalar xb = (static_cast<Scalar>(t) + 1.5) * wf / cols;
      const Scalar ua = wrap_2pi(a);
      const Scalar ub = ua + (b - a);
      auto fy = [&](Scalar u) { return h - 1 - u / (2.0 * kPi) * h; };
      if (ub >= 0.0 && ub < 2.0 * kPi) {
        line(img, xa, fy(ua), xb, fy(ub), path.rgb, 0, wf);
      } else {
        const Scalar edge = ub < 0.0 ? 0.0 : 2.0 * kPi;
        const Scalar s = (edge - ua) / (ub - ua);
        const Scalar xm = xa + s * (xb - xa);
        line(img, xa, fy(ua), xm, fy(edge), path.rgb, 0, wf);
        line(img, xm, fy(2.0 * kPi - edge), xb, fy(ub - edge + (2.0 * kPi - edge)), path.rgb, 0, wf);
      }
      // Cylinder: only the half facing the viewer.
      for (int v = 0; v < 2; ++v) {
        const Scalar pa = wrap_pi(a - theta_c[v]);
        const Scalar pb = pa + (b - a);
        if (std::abs(pa) >= kPi / 2 || std::abs(pb) >= kPi / 2) continue;
        line(img, x0 + (static_cast<Scalar>(t) + 0.5) * wc / cols, centre_y[v] - radius * std::sin(pa),
             x0 + (static_cast<Scalar>(t) + 1.5) * wc / cols, centre_y[v] - radius * std::sin(pb),
             path.rgb, x0, x0 + wc);
      }
    }
  }
  return img;
}

Status<Error<ImageError>> write_png(const std::filesystem::path& file, const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
    return Error<ImageError>{ImageError::EmptyImage, file.string() + ": empty image"};
  }
  std::unique_ptr<FILE, int (*)(FILE*)> fp(std::fopen(file.c_str(), "wb"), &std::fclose);
  if (!fp) return Error<ImageError>{ImageError::OpenFailed, file.string() + ": cannot open for writing"};
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    return Error<ImageError>{ImageError::EncodeFailed, file.string() + ": libpng init failed"};
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  for (int y = 0; y < image.height; ++y) {
    rows[y] = const_cast<png_bytep>(image.rgb.data() + static_cast<std::size_t>(y) * image.width * 3);
  }
  if (setjmp(png_jmpbuf(png))) {  // NOLINT(cert-err52-cpp): libpng's error channel
    png_destroy_write_struct(&png, &info);
    return Error<ImageError>{ImageError::EncodeFailed, file.string() + ": libpng write failed"};
  }
  png_init_io(png, fp.get());
  png_set_IHDR(png, info, image.width, image.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fflush(fp.get()) != 0) {
    return Error<ImageError>{ImageError::EncodeFailed, file.string() + ": write failed"};
  }
  return {};
}

}  // namespace vigil::planner
