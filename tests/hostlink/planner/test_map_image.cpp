// Map pictures: gray levels, the cylinder view and the path overlay; PNG round trip.
#include <gtest/gtest.h>

#include <png.h>

#include <cstdio>
#include <filesystem>

#include "vigil/planner/map_image.hpp"

namespace vigil::planner {
namespace {

TEST(MapImage, ColoursFollowFAndThePathIsDrawn) {
  ConfigMap m(36, 10, 1.0F);
  for (std::size_t c = 0; c < 10; ++c) m.at(0, c) = 0.0F;  // theta = 0 forbidden
  MapImageOptions o;
  o.flat_width_px = 100;
  o.height_px = 72;
  o.cylinder_width_px = 60;
  MapOverlay path;
  path.theta_rad.assign(10, kPi / 4);  // 45 deg: flat y = 71 - 72 / 8 = 62
  path.rgb = {255, 0, 0};
  path.label = "ray shooting";
  const RgbImage img = render_map(m, {path}, o);
  const MapLayout L = map_layout(o);
  ASSERT_EQ(img.width, L.width);
  ASSERT_EQ(img.height, L.height);
  EXPECT_GT(L.cylinder_x, L.flat_x + 100);
  // Bottom pixel row is theta ~ 0: forbidden (grey or its hatch), the middle is f = 1.
  const auto forbidden = img.pixel(L.flat_x + 51, L.flat_y + 71);
  EXPECT_TRUE(forbidden == map_color(0.0F) || forbidden[0] == forbidden[1]) << int(forbidden[0]);
  EXPECT_EQ(img.pixel(L.flat_x + 50, L.flat_y + 40), map_color(1.0F));
  EXPECT_NE(map_color(0.0F), map_color(0.01F));
  EXPECT_NE(map_color(0.5F), map_color(1.0F));
  // The path (red) at 45 deg in the flat panel.
  const auto red = img.pixel(L.flat_x + 50, L.flat_y + 72 - 1 - 9);
  EXPECT_EQ(red[0], 255);
  EXPECT_EQ(red[1], 0);
  // 45 deg on the upper cylinder (centre 18, radius 12): y = 18 - 12 sin 45 deg ~ 9.5.
  bool red_on_cylinder = false;
  for (int y = 0; y < 36; ++y) {
    const auto p = img.pixel(L.cylinder_x + 30, L.cylinder_y + y);
    red_on_cylinder |= p[0] == 255 && p[1] == 0;
  }
  EXPECT_TRUE(red_on_cylinder);
  // Text and axes in the margins: dark pixels left of the flat map (tick labels) and under it
  // (time axis, legend); the picture is mostly light, not mostly black.
  int dark_left = 0, dark_below = 0;
  std::size_t dark = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const auto p = img.pixel(x, y);
      const bool d = p[0] < 80 && p[1] < 80 && p[2] < 80;
      dark += d ? 1 : 0;
      if (d && x < L.flat_x - 8) ++dark_left;
      if (d && y > L.flat_y + 72 + 8) ++dark_below;
    }
  EXPECT_GT(dark_left, 50);
  EXPECT_GT(dark_below, 100);
  EXPECT_LT(static_cast<double>(dark) / (img.width * img.height), 0.2);
}

TEST(MapImage, WritesAPngLibpngReadsBack) {
  ConfigMap m(8, 4, 0.5F);
  const RgbImage img = render_map(m, {}, {});
  const auto file = std::filesystem::temp_directory_path() / "vigil_test_map.png";
  ASSERT_TRUE(write_png(file, img).ok());
  FILE* fp = std::fopen(file.c_str(), "rb");
  ASSERT_NE(fp, nullptr);
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, fp);
  png_read_info(png, info);
  EXPECT_EQ(static_cast<int>(png_get_image_width(png, info)), img.width);
  EXPECT_EQ(static_cast<int>(png_get_image_height(png, info)), img.height);
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(fp);
  std::filesystem::remove(file);
  auto bad = write_png("/nonexistent-dir/x.png", img);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, ImageError::OpenFailed);
  EXPECT_NE(bad.error().message.find("/nonexistent-dir/x.png"), std::string::npos);
}

}  // namespace
}  // namespace vigil::planner
