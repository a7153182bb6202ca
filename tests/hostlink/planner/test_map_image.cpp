// Map pictures: gray levels, the cylinder view and the path overlay; PNG round trip.
#include <gtest/gtest.h>

#include <png.h>

#include <cstdio>
#include <filesystem>

#include "vigil/planner/map_image.hpp"

namespace vigil::planner {
namespace {

TEST(MapImage, GrayLevelsFollowFAndThePathIsDrawn) {
  ConfigMap m(36, 10, 1.0F);
  for (std::size_t c = 0; c < 10; ++c) m.at(0, c) = 0.0F;  // theta = 0 forbidden
  MapImageOptions o;
  o.flat_width_px = 100;
  o.height_px = 72;
  o.cylinder_width_px = 60;
  MapOverlay path;
  path.theta_rad.assign(10, kPi / 4);  // 45 deg: flat y = 71 - 72 / 8 = 62
  path.rgb = {255, 0, 0};
  const RgbImage img = render_map(m, {path}, o);
  ASSERT_EQ(img.width, 100 + 10 + 60);
  ASSERT_EQ(img.height, 72);
  // Bottom pixel row is theta ~ 0: black. Middle is white.
  EXPECT_EQ(img.pixel(50, 71)[0], 0);
  EXPECT_EQ(img.pixel(50, 40)[0], 255);
  // The path (red) at 45 deg in the flat panel.
  const auto red = img.pixel(50, 72 - 1 - 9);
  EXPECT_EQ(red[0], 255);
  EXPECT_EQ(red[1], 0);
  // Cylinder upper view faces theta = 0: its centre line is the forbidden row, black.
  EXPECT_EQ(img.pixel(110 + 30, 18)[0], 0);
  // 45 deg on the upper cylinder (centre 18, radius 12): y = 18 - 12 sin 45 deg ~ 9.5.
  bool red_on_cylinder = false;
  for (int y = 0; y < 36; ++y) {
    const auto p = img.pixel(110 + 30, y);
    red_on_cylinder |= p[0] == 255 && p[1] == 0;
  }
  EXPECT_TRUE(red_on_cylinder);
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
