#include "vigil/planner/map_image.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "bitmap_font.hpp"

namespace vigil::planner {
namespace {

constexpr int kGapPx = 40;  // between the flat map and the cylinder view
constexpr int kLeftPx = 78, kTopPx = 64, kBottomPx = 76, kBarPx = 200;
constexpr int kScale = 2;  // font pixels per glyph pixel
using Rgb = std::array<std::uint8_t, 3>;
constexpr Rgb kInk{30, 30, 30}, kAxis{90, 90, 90}, kHatch{175, 175, 175};

Scalar wrap_2pi(Scalar a) noexcept {
  a = std::fmod(a, 2.0 * kPi);
  return a < 0.0 ? a + 2.0 * kPi : a;
}

Scalar wrap_pi(Scalar a) noexcept {
  a = wrap_2pi(a);
  return a > kPi ? a - 2.0 * kPi : a;
}

void put(RgbImage& img, int x, int y, const Rgb& c) noexcept {
  if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
  const std::size_t i = (static_cast<std::size_t>(y) * img.width + x) * 3;
  img.rgb[i] = c[0];
  img.rgb[i + 1] = c[1];
  img.rgb[i + 2] = c[2];
}

void rect(RgbImage& img, int x, int y, int w, int h, const Rgb& c) noexcept {
  for (int yy = y; yy < y + h; ++yy)
    for (int xx = x; xx < x + w; ++xx) put(img, xx, yy, c);
}

void frame(RgbImage& img, int x, int y, int w, int h, const Rgb& c) noexcept {
  rect(img, x - 1, y - 1, w + 2, 1, c);
  rect(img, x - 1, y + h, w + 2, 1, c);
  rect(img, x - 1, y - 1, 1, h + 2, c);
  rect(img, x + w, y - 1, 1, h + 2, c);
}

int text_width(const std::string& t) noexcept {
  return static_cast<int>(t.size()) * (font::kGlyphW + 1) * kScale;
}

/// Text with its top-left corner at (x, y); align -1 left, 0 centre, 1 right of x.
void text(RgbImage& img, int x, int y, const std::string& t, const Rgb& c,
          int align = -1) noexcept {
  if (align == 0) x -= text_width(t) / 2;
  if (align == 1) x -= text_width(t);
  for (char ch : t) {
    const auto g = font::glyph(ch);
    for (int r = 0; r < font::kGlyphH; ++r)
      for (int col = 0; col < font::kGlyphW; ++col)
        if (g[static_cast<std::size_t>(r)] & (1U << (font::kGlyphW - 1 - col)))
          rect(img, x + col * kScale, y + r * kScale, kScale, kScale, c);
    x += (font::kGlyphW + 1) * kScale;
  }
}

/// Text turned 90 degrees counter-clockwise (reads bottom to top), centred on (x, y).
void text_up(RgbImage& img, int x, int y, const std::string& t, const Rgb& c) noexcept {
  int yy = y + text_width(t) / 2;
  for (char ch : t) {
    const auto g = font::glyph(ch);
    for (int r = 0; r < font::kGlyphH; ++r)
      for (int col = 0; col < font::kGlyphW; ++col)
        if (g[static_cast<std::size_t>(r)] & (1U << (font::kGlyphW - 1 - col)))
          rect(img, x + r * kScale, yy - (col + 1) * kScale, kScale, kScale, c);
    yy -= (font::kGlyphW + 1) * kScale;
  }
}

std::string num(Scalar v) {
  char b[32];
  if (std::abs(v - std::round(v)) < 1e-9)
    std::snprintf(b, sizeof b, "%.0f", v);
  else
    std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

Scalar nice_step(Scalar span, int ticks) {
  const Scalar raw = span / std::max(1, ticks);
  const Scalar mag = std::pow(10.0, std::floor(std::log10(std::max(raw, 1e-12))));
  for (Scalar m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (raw <= m * mag) return m * mag;
  return 10.0 * mag;
}

/// Line of width 3 px, clipped to [x_lo, x_hi).
void line(RgbImage& img, Scalar x0, Scalar y0, Scalar x1, Scalar y1, const Rgb& c, int x_lo,
          int x_hi) noexcept {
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

Rgb shaded(const Rgb& c, Scalar shade) noexcept {
  Rgb o{};
  for (std::size_t i = 0; i < 3; ++i)
    o[i] = static_cast<std::uint8_t>(
        std::clamp(std::lround(c[i] * std::clamp<Scalar>(shade, 0.0, 1.0)), 0L, 255L));
  return o;
}

}  // namespace

std::array<std::uint8_t, 3> map_color(float f) noexcept {
  if (!(f > 0.0F)) return {215, 215, 215};  // forbidden: light grey (hatched in the picture)
  const Scalar x = std::clamp<Scalar>(f, 0.0, 1.0);
  // Pale yellow (255, 240, 170) -> green (120, 190, 90) -> dark green (20, 100, 50).
  const auto mix = [](Scalar a, Scalar b, Scalar t) {
    return static_cast<std::uint8_t>(std::clamp(std::lround(a + (b - a) * t), 0L, 255L));
  };
  if (x < 0.5) {
    const Scalar t = x / 0.5;
    return {mix(255, 120, t), mix(240, 190, t), mix(170, 90, t)};
  }
  const Scalar t = (x - 0.5) / 0.5;
  return {mix(120, 20, t), mix(190, 100, t), mix(90, 50, t)};
}

MapLayout map_layout(const MapImageOptions& o) noexcept {
  MapLayout l;
  const int wf = std::max(16, o.flat_width_px), h = std::max(32, o.height_px),
            wc = std::max(16, o.cylinder_width_px);
  l.flat_x = kLeftPx;
  l.flat_y = kTopPx;
  l.cylinder_x = kLeftPx + wf + kGapPx;
  l.cylinder_y = kTopPx;
  l.colorbar_x = l.cylinder_x + wc + 30;
  l.colorbar_y = kTopPx - 22;
  l.width = l.colorbar_x + kBarPx;
  l.height = kTopPx + h + kBottomPx;
  return l;
}

const char* to_string(ImageError e) noexcept {
  switch (e) {
    case ImageError::OpenFailed:
      return "OpenFailed";
    case ImageError::EncodeFailed:
      return "EncodeFailed";
    case ImageError::EmptyImage:
      return "EmptyImage";
  }
  return "?";
}

namespace {

/// Where the panels of one picture lie, in pixels, and the map's extent.
struct Panels {
  int wf = 0, h = 0, wc = 0;  ///< flat map width, height of both, cylinder width
  MapLayout L;
  int x0 = 0;  ///< cylinder's left edge
  Scalar radius = 0.0;
  std::array<Scalar, 2> centre_y{};
  std::array<Scalar, 2> theta_c{0.0, kPi};  ///< the cylinder views face these angles
  Scalar rows = 0.0, cols = 0.0;
};

Panels panels(const ConfigMap& map, const MapImageOptions& options) {
  Panels p;
  p.wf = std::max(16, options.flat_width_px);
  p.h = std::max(32, options.height_px);
  p.wc = std::max(16, options.cylinder_width_px);
  p.L = map_layout(options);
  p.x0 = p.L.cylinder_x;
  p.radius = 0.5 * (0.5 * p.h - 12.0);
  p.centre_y = {p.L.cylinder_y + 0.25 * p.h, p.L.cylinder_y + 0.75 * p.h};
  p.rows = static_cast<Scalar>(map.rows());
  p.cols = static_cast<Scalar>(map.cols());
  return p;
}

/// Row r is centred on theta = r * dtheta (as in TableLattice::row_of).
std::size_t map_row(const ConfigMap& map, const Panels& p, Scalar theta) {
  const auto r = static_cast<std::size_t>(std::floor(wrap_2pi(theta) / (2.0 * kPi) * p.rows + 0.5));
  return r % map.rows();
}

Rgb cell_color(float f, int x, int y, Scalar shade) {
  // Forbidden cells get a diagonal hatch so that they read as "blocked", not as a value.
  Rgb c = map_color(f);
  if (!(f > 0.0F) && ((x + y) % 8) < 2) c = kHatch;
  return shaded(c, shade);
}

/// Flat map (theta = 0 at the bottom row of pixels) and the cylinder, two views: facing
/// theta_c = 0 (upper) and theta_c = pi (lower).
void draw_maps(RgbImage& img, const ConfigMap& map, const Panels& p) {
  for (int y = 0; y < p.h; ++y) {
    const Scalar theta = (static_cast<Scalar>(p.h - 1 - y) + 0.5) / p.h * 2.0 * kPi;
    const std::size_t r = map_row(map, p, theta);
    for (int x = 0; x < p.wf; ++x) {
      const auto c = std::min(static_cast<std::size_t>(x * p.cols / p.wf), map.cols() - 1);
      put(img, p.L.flat_x + x, p.L.flat_y + y, cell_color(map.at(r, c), x, y, 1.0));
    }
  }
  for (int v = 0; v < 2; ++v) {
    for (int y = p.L.cylinder_y; y < p.L.cylinder_y + p.h; ++y) {
      const Scalar s =
          (static_cast<Scalar>(y) + 0.5 - p.centre_y[static_cast<std::size_t>(v)]) / p.radius;
      if (std::abs(s) > 1.0) continue;
      const Scalar phi = std::asin(-s);
      const std::size_t r = map_row(map, p, p.theta_c[static_cast<std::size_t>(v)] + phi);
      const Scalar shade = 0.55 + 0.45 * std::cos(phi);
      for (int x = 0; x < p.wc; ++x) {
        const auto c = std::min(static_cast<std::size_t>(x * p.cols / p.wc), map.cols() - 1);
        put(img, p.x0 + x, y, cell_color(map.at(r, c), x, y, shade));
      }
    }
  }
}

/// One step of a path, t -> t+1 from angle a to b: on the flat map (split where it wraps
/// through 0 / 2 pi) and on the cylinder's half facing the viewer.
void draw_path_step(RgbImage& img, const Panels& p, std::size_t t, Scalar a, Scalar b,
                    const Rgb& rgb) {
  const MapLayout& L = p.L;
  const int flat_right = L.flat_x + p.wf;
  const Scalar xa = L.flat_x + (static_cast<Scalar>(t) + 0.5) * p.wf / p.cols;
  const Scalar xb = L.flat_x + (static_cast<Scalar>(t) + 1.5) * p.wf / p.cols;
  const Scalar ua = wrap_2pi(a);
  const Scalar ub = ua + (b - a);
  auto fy = [&](Scalar u) { return L.flat_y + p.h - 1 - u / (2.0 * kPi) * p.h; };
  if (ub >= 0.0 && ub < 2.0 * kPi) {
    line(img, xa, fy(ua), xb, fy(ub), rgb, L.flat_x, flat_right);
  } else {
    const Scalar edge = ub < 0.0 ? 0.0 : 2.0 * kPi;
    const Scalar s = (edge - ua) / (ub - ua);
    const Scalar xm = xa + s * (xb - xa);
    line(img, xa, fy(ua), xm, fy(edge), rgb, L.flat_x, flat_right);
    line(img, xm, fy(2.0 * kPi - edge), xb, fy(ub - edge + (2.0 * kPi - edge)), rgb, L.flat_x,
         flat_right);
  }
  for (int v = 0; v < 2; ++v) {
    const auto vi = static_cast<std::size_t>(v);
    const Scalar pa = wrap_pi(a - p.theta_c[vi]);
    const Scalar pb = pa + (b - a);
    if (std::abs(pa) >= kPi / 2 || std::abs(pb) >= kPi / 2) continue;
    line(img, p.x0 + (static_cast<Scalar>(t) + 0.5) * p.wc / p.cols,
         p.centre_y[vi] - p.radius * std::sin(pa),
         p.x0 + (static_cast<Scalar>(t) + 1.5) * p.wc / p.cols,
         p.centre_y[vi] - p.radius * std::sin(pb), rgb, p.x0, p.x0 + p.wc);
  }
}

/// Axes of the flat map (theta in degrees, 0 at the bottom; t in s or steps), the title and
/// the panels' labels (outside the panels: nothing drawn over the map).
void draw_axes(RgbImage& img, const Panels& p, const MapImageOptions& options) {
  const MapLayout& L = p.L;
  frame(img, L.flat_x, L.flat_y, p.wf, p.h, kAxis);
  const int bottom = L.flat_y + p.h;
  for (int deg = 0; deg <= 360; deg += 90) {
    const int y = static_cast<int>(std::lround(bottom - 1 - deg / 360.0 * (p.h - 1)));
    rect(img, L.flat_x - 6, y, 6, 1, kAxis);
    text(img, L.flat_x - 9, y - font::kGlyphH * kScale / 2, num(deg), kInk, 1);
  }
  text_up(img, 14, L.flat_y + p.h / 2, "table angle theta [deg]", kInk);
  const Scalar t_end = options.dt_s > 0.0 ? options.dt_s * p.cols : p.cols;
  const Scalar step = nice_step(t_end, std::max(2, p.wf / 110));
  for (Scalar t = 0.0; t <= t_end + 1e-9; t += step) {
    const int x = static_cast<int>(std::lround(L.flat_x + t / t_end * p.wf));
    rect(img, x, bottom + 1, 1, 6, kAxis);
    text(img, x, bottom + 10, num(t), kInk, 0);
  }
  text(img, L.flat_x + p.wf / 2, bottom + 34, options.dt_s > 0.0 ? "scan time t [s]" : "scan step",
       kInk, 0);
  text(img, L.flat_x, 8, options.title.empty() ? "configuration map f(theta, t)" : options.title,
       kInk);
  text(img, L.flat_x, L.flat_y - 22, "flat map", kInk);
  frame(img, p.x0, L.cylinder_y, p.wc, p.h, kAxis);
  text(img, p.x0, L.cylinder_y - 22, "cylinder: 0 deg above, 180 deg below", kInk);
  text(img, p.x0 + p.wc / 2, bottom + 10, "t along the axis", kInk, 0);
}

/// Colour bar: f from 0 (bottom) to 1 (top), and the forbidden swatch under it.
void draw_colorbar(RgbImage& img, const Panels& p) {
  const int bar_h = std::max(20, p.h - 70), bar_w = 22;
  const int bx = p.L.colorbar_x, by = p.L.colorbar_y + 16;
  text(img, bx, p.L.colorbar_y, "f", kInk);
  for (int y = 0; y < bar_h; ++y) {
    const float f =
        std::max(1e-3F, static_cast<float>(bar_h - 1 - y) / static_cast<float>(bar_h - 1));
    rect(img, bx, by + y, bar_w, 1, map_color(f));
  }
  frame(img, bx, by, bar_w, bar_h, kAxis);
  for (const Scalar f : {0.0, 0.5, 1.0}) {
    const int y = static_cast<int>(std::lround(by + (1.0 - f) * (bar_h - 1)));
    rect(img, bx + bar_w, y, 5, 1, kAxis);
    text(img, bx + bar_w + 8, y - font::kGlyphH * kScale / 2, num(f), kInk);
  }
  const int sy = by + bar_h + 12;
  for (int y = 0; y < 14; ++y)
    for (int x = 0; x < bar_w; ++x) put(img, bx + x, sy + y, cell_color(0.0F, x, y, 1.0));
  frame(img, bx, sy, bar_w, 14, kAxis);
  text(img, bx + bar_w + 8, sy, "0: blocked", kInk);
}

/// Legend of the paths, under the flat map's time label.
void draw_legend(RgbImage& img, const Panels& p, const std::vector<MapOverlay>& paths) {
  int lx = p.L.flat_x;
  const int ly = p.L.flat_y + p.h + 56;
  for (const MapOverlay& path : paths) {
    if (path.label.empty()) continue;
    rect(img, lx, ly + 5, 28, 4, path.rgb);
    text(img, lx + 36, ly, path.label, kInk);
    lx += 36 + text_width(path.label) + 30;
  }
}

}  // namespace

RgbImage render_map(const ConfigMap& map, const std::vector<MapOverlay>& paths,
                    const MapImageOptions& options) {
  RgbImage img;
  if (map.empty()) return img;
  const Panels p = panels(map, options);
  img.width = p.L.width;
  img.height = p.L.height;
  img.rgb.assign(static_cast<std::size_t>(img.width) * img.height * 3, 255);
  draw_maps(img, map, p);
  for (const MapOverlay& path : paths) {
    const std::size_t n = std::min(path.theta_rad.size(), map.cols());
    for (std::size_t t = 0; t + 1 < n; ++t)
      draw_path_step(img, p, t, path.theta_rad[t], path.theta_rad[t + 1], path.rgb);
  }
  draw_axes(img, p, options);
  draw_colorbar(img, p);
  draw_legend(img, p, paths);
  return img;
}

namespace {

/// The libpng calls under its setjmp error channel, apart from anything with a destructor (no
/// local may be clobbered by the longjmp).
[[gnu::noinline]] bool encode_png(png_structp png, png_infop info, FILE* fp, int width, int height,
                                  png_bytepp rows) noexcept {
  if (setjmp(png_jmpbuf(png))) return false;  // NOLINT(cert-err52-cpp): libpng's error channel
  png_init_io(png, fp);
  png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  return true;
}

}  // namespace

Status<Error<ImageError>> write_png(const std::filesystem::path& file, const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
    return Error<ImageError>{ImageError::EmptyImage, file.string() + ": empty image"};
  }
  std::unique_ptr<FILE, int (*)(FILE*)> fp(std::fopen(file.c_str(), "wb"), &std::fclose);
  if (!fp)
    return Error<ImageError>{ImageError::OpenFailed, file.string() + ": cannot open for writing"};
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    return Error<ImageError>{ImageError::EncodeFailed, file.string() + ": libpng init failed"};
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  for (int y = 0; y < image.height; ++y) {
    rows[y] =
        const_cast<png_bytep>(image.rgb.data() + static_cast<std::size_t>(y) * image.width * 3);
  }
  const bool encoded = encode_png(png, info, fp.get(), image.width, image.height, rows.data());
  png_destroy_write_struct(&png, &info);
  if (!encoded)
    return Error<ImageError>{ImageError::EncodeFailed, file.string() + ": libpng write failed"};
  if (std::fflush(fp.get()) != 0) {
    return Error<ImageError>{ImageError::EncodeFailed, file.string() + ": write failed"};
  }
  return {};
}

}  // namespace vigil::planner
