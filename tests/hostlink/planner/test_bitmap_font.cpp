// The map pictures' 5x7 font: one entry a character, lower case drawn as upper case.
#include <gtest/gtest.h>

#include <set>

#include "bitmap_font.hpp"

namespace vigil::planner::font {
namespace {

TEST(BitmapFont, LooksUpGlyphsByCharacter) {
  EXPECT_EQ(glyph('0'), (GlyphRows{0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e}));
  EXPECT_EQ(glyph('Z'), (GlyphRows{0x1f, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1f}));
  EXPECT_EQ(glyph('\''), (GlyphRows{0x04, 0x04, 0x00, 0x00, 0x00, 0x00, 0x00}));
  static_assert(glyph('-')[3] == 0x1f, "the table is usable at compile time");
}

TEST(BitmapFont, LowerCaseIsUpperCaseAndUnknownIsBlank) {
  for (char c = 'a'; c <= 'z'; ++c) {
    const char up = static_cast<char>(c - 'a' + 'A');
    EXPECT_EQ(glyph(c), glyph(up)) << c;
    EXPECT_NE(glyph(up), GlyphRows{}) << up;
  }
  EXPECT_EQ(glyph('~'), GlyphRows{});
  EXPECT_EQ(glyph('\0'), GlyphRows{});
  EXPECT_EQ(glyph(' '), GlyphRows{});
}

TEST(BitmapFont, EveryCharacterOnceAndFiveColumnsWide) {
  std::set<char> seen;
  for (const Glyph& g : kGlyphs) {
    EXPECT_TRUE(seen.insert(g.c).second) << "twice: " << g.c;
    for (const std::uint8_t row : g.rows) EXPECT_EQ(row >> kGlyphW, 0) << g.c;
  }
  EXPECT_EQ(seen.size(), 53u);  // 10 digits, 26 letters, the blank and 16 punctuation marks
}

}  // namespace
}  // namespace vigil::planner::font
