// Strict YAML reader: consumption, typed getters, ranges, located errors.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>

#include "vigil/config/reader.hpp"

namespace vigil::config {
namespace {

Reader parse(const std::string& text) {
  auto r = Reader::from_string(text, "t.yaml");
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  return std::move(r).value();
}

TEST(ConfigReader, ReadsTypedValuesAndFinishesClean) {
  auto r = parse("controller:\n  cycle_ms: 16\n  on: true\n  name: abc\n  list: [1, 2.5, 3]\n");
  auto c = r.section("controller");
  EXPECT_EQ(c.integer("cycle_ms", 0, {1, 100}), 16);
  EXPECT_TRUE(c.boolean("on", false));
  EXPECT_EQ(c.text("name", ""), "abc");
  const auto v = c.numbers("list", 3, 3, {0, 10}, {});
  ASSERT_EQ(v.size(), 3u);
  EXPECT_DOUBLE_EQ(v[1], 2.5);
  EXPECT_DOUBLE_EQ(c.number("absent", 7.5, {0, 10}), 7.5);
  EXPECT_TRUE(r.finish().ok());
}

TEST(ConfigReader, UnknownKeyNamesKeyAndLine) {
  auto r = parse("controller:\n  cycle_ms: 16\n  cylce_ms: 3\n");
  auto c = r.section("controller");
  (void)c.integer("cycle_ms", 0, {1, 100});
  auto st = r.finish();
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, ConfigError::UnknownKey);
  EXPECT_NE(st.error().message.find("t.yaml:3:3"), std::string::npos) << st.error().message;
  EXPECT_NE(st.error().message.find("controller.cylce_ms"), std::string::npos);
}

TEST(ConfigReader, UnknownTopLevelSectionIsAnError) {
  auto r = parse("watchdog:\n  x: 1\nplaner:\n  y: 2\n");
  r.skip_known_sections();
  auto st = r.finish();
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, ConfigError::UnknownKey);
  EXPECT_NE(st.error().message.find("t.yaml:3:1: planer"), std::string::npos) << st.error().message;
}

TEST(ConfigReader, KnownSectionsAreSkippedWithoutLookingInside) {
  auto r = parse("watchdog:\n  anything: [1, 2]\nplanner: {a: 1}\n");
  r.skip_known_sections();
  EXPECT_TRUE(r.finish().ok());
}

TEST(ConfigReader, OutOfRangeNamesValueRangeAndUnit) {
  auto r = parse("heartbeat:\n  late_ms: 5000\n");
  auto h = r.section("heartbeat");
  (void)h.number("late_ms", 100, {1, 1000, "ms"});
  auto st = r.finish();
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, ConfigError::OutOfRange);
  EXPECT_NE(st.error().message.find("t.yaml:2:3: heartbeat.late_ms: 5000 is outside [1, 1000] ms"),
            std::string::npos)
      << st.error().message;
}

TEST(ConfigReader, WrongTypes) {
  {
    auto r = parse("a: hello\n");
    (void)r.number("a", 0, {});
    ASSERT_FALSE(r.finish().ok());
    EXPECT_EQ(r.finish().error().code, ConfigError::WrongType);
  }
  {
    auto r = parse("a: 1.5\n");
    (void)r.integer("a", 0, {});
    EXPECT_EQ(r.finish().error().code, ConfigError::WrongType);
  }
  {
    auto r = parse("a: maybe\n");
    (void)r.boolean("a", false);
    EXPECT_EQ(r.finish().error().code, ConfigError::WrongType);
  }
  {
    auto r = parse("a: [1, 2]\n");
    (void)r.section("a");
    EXPECT_EQ(r.finish().error().code, ConfigError::WrongType);
  }
  {
    auto r = parse("a: .nan\n");
    (void)r.number("a", 0, {});
    EXPECT_EQ(r.finish().error().code, ConfigError::WrongType);
  }
  {
    auto r = parse("a: [1, x, 3]\n");
    (void)r.numbers("a", 3, 3, {}, {});
    auto st = r.finish();
    EXPECT_EQ(st.error().code, ConfigError::WrongType);
    EXPECT_NE(st.error().message.find("a[1]"), std::string::npos);
  }
}

TEST(ConfigReader, ListLengthAndElementRange) {
  {
    auto r = parse("q: [1, 2]\n");
    (void)r.numbers("q", 3, 3, {}, {});
    EXPECT_EQ(r.finish().error().code, ConfigError::OutOfRange);
  }
  {
    auto r = parse("q: [1, 200, 3]\n");
    (void)r.numbers("q", 3, 3, {0, 100}, {});
    auto st = r.finish();
    EXPECT_EQ(st.error().code, ConfigError::OutOfRange);
    EXPECT_NE(st.error().message.find("t.yaml:1:8: q[1]"), std::string::npos) << st.error().message;
  }
}

TEST(ConfigReader, MissingRequiredKey) {
  auto r = parse("s:\n  a: 1\n");
  auto s = r.section("s");
  (void)s.number("a", 0, {});
  (void)s.number("b", 0, {}, true);
  auto st = r.finish();
  EXPECT_EQ(st.error().code, ConfigError::MissingKey);
  EXPECT_NE(st.error().message.find("s.b"), std::string::npos);
}

TEST(ConfigReader, DuplicateKey) {
  auto r = parse("a: 1\na: 2\n");
  (void)r.number("a", 0, {});
  auto st = r.finish();
  EXPECT_EQ(st.error().code, ConfigError::DuplicateKey);
  EXPECT_NE(st.error().message.find("t.yaml:2:1"), std::string::npos) << st.error().message;
}

TEST(ConfigReader, ChoiceAndListOfMaps) {
  auto r = parse("obs:\n  - kind: box\n  - kind: cone\n");
  auto items = r.list("obs", 0, 4);
  ASSERT_EQ(items.size(), 2u);
  constexpr std::array<std::string_view, 2> kinds{"box", "sphere"};
  EXPECT_EQ(items[0].choice("kind", kinds, 1), 0u);
  (void)items[1].choice("kind", kinds, 1);
  auto st = r.finish();
  EXPECT_EQ(st.error().code, ConfigError::InvalidValue);
  EXPECT_NE(st.error().message.find("obs[1].kind"), std::string::npos) << st.error().message;
  EXPECT_NE(st.error().message.find("t.yaml:3:5"), std::string::npos) << st.error().message;
}

TEST(ConfigReader, TooManyListEntries) {
  auto r = parse("obs: [{a: 1}, {a: 1}, {a: 1}]\n");
  (void)r.list("obs", 0, 2);
  EXPECT_EQ(r.finish().error().code, ConfigError::OutOfRange);
}

TEST(ConfigReader, FirstErrorWins) {
  auto r = parse("a: x\nb: 1000\n");
  (void)r.number("a", 0, {});
  (void)r.number("b", 0, {0, 1});
  auto st = r.finish();
  EXPECT_EQ(st.error().code, ConfigError::WrongType);
  EXPECT_NE(st.error().message.find(":1:"), std::string::npos);
}

TEST(ConfigReader, SyntaxErrorHasLineAndColumn) {
  auto r = Reader::from_string("a: 1\nb: [1, 2\nc: 3\n", "bad.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ConfigError::Syntax);
  EXPECT_NE(r.error().message.find("bad.yaml:"), std::string::npos) << r.error().message;
}

TEST(ConfigReader, TopLevelMustBeAMapping) {
  auto r = Reader::from_string("- 1\n- 2\n", "list.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ConfigError::WrongType);
}

TEST(ConfigReader, EmptyDocumentGivesDefaults) {
  auto r = parse("");
  EXPECT_DOUBLE_EQ(r.section("x").number("y", 3.0, {}), 3.0);
  EXPECT_TRUE(r.finish().ok());
}

TEST(ConfigReader, EmptyOrCommentOnlyFileIsAnError) {
  // A params file that says nothing would silently mean "every default": no native obstacles.
  for (const char* text : {"", "# only a comment\n\n"}) {
    const auto p = std::filesystem::temp_directory_path() / "vigil_cfg_empty.yaml";
    std::ofstream(p, std::ios::trunc) << text;
    auto r = Reader::from_file(p);
    ASSERT_FALSE(r.ok()) << "'" << text << "'";
    EXPECT_EQ(r.error().code, ConfigError::MissingKey);
    EXPECT_NE(r.error().message.find(p.string() + ": the parameter file is empty"),
              std::string::npos)
        << r.error().message;
    std::filesystem::remove(p);
  }
}

TEST(ConfigReader, DirectoryAndDeviceAreRefused) {
  for (const char* path : {"/tmp", "/dev/zero", "/dev/urandom"}) {
    auto r = Reader::from_file(path);
    ASSERT_FALSE(r.ok()) << path;
    EXPECT_EQ(r.error().code, ConfigError::FileNotFound);
    EXPECT_NE(r.error().message.find("expected a regular file"), std::string::npos)
        << r.error().message;
  }
}

TEST(ConfigReader, HugeListIsRefusedBeforeTheTreeIsBuilt) {
  // 1 M items under a section nobody reads took 6-9 s and 920 MB before its error.
  std::string text = "planner:\n  big: [";
  for (int i = 0; i < 1000000; ++i) text += "0,";
  text += "0]\n";
  auto r = Reader::from_string(text, "big.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ConfigError::OutOfRange);
  EXPECT_NE(r.error().message.find("big.yaml:2:"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("kMaxYamlNodes = 20000"), std::string::npos)
      << r.error().message;
}

TEST(ConfigReader, DeepNestingIsRefused) {
  std::string text = "planner:\n  x: ";
  for (int i = 0; i < 100; ++i) text += "[";
  for (int i = 0; i < 100; ++i) text += "]";
  auto r = Reader::from_string(text + "\n", "deep.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("kMaxYamlDepth = 32"), std::string::npos) << r.error().message;
}

TEST(ConfigReader, NumbersAreStrict) {
  for (const char* v : {".inf", "-.inf", ".nan", "0x10", "1e999", "5abc", "1_000"}) {
    auto r = parse(std::string("s:\n  x: ") + v + "\n");
    auto s = r.section("s");
    (void)s.number("x", 0.0, {});
    EXPECT_FALSE(r.finish().ok()) << v;
  }
  auto r = parse("s:\n  n: 0x10\n  m: 3\n");
  auto s = r.section("s");
  (void)s.integer("n", 0, {});
  EXPECT_FALSE(r.finish().ok());
}

TEST(ConfigReader, MissingFile) {
  auto r = Reader::from_file("/nonexistent/dir/params.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ConfigError::FileNotFound);
  EXPECT_NE(r.error().message.find("/nonexistent/dir/params.yaml"), std::string::npos);
}

TEST(ConfigReader, FromFileUsesPathInMessages) {
  const auto p = std::filesystem::temp_directory_path() / "vigil_cfg_test.yaml";
  { std::ofstream(p) << "link:\n  bogus: 1\n"; }
  auto r = Reader::from_file(p);
  ASSERT_TRUE(r.ok());
  (void)r->section("link");
  auto st = r->finish();
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find(p.string() + ":2:3: link.bogus"), std::string::npos)
      << st.error().message;
  std::filesystem::remove(p);
}

TEST(ConfigReader, FailRecordsCallerError) {
  auto r = parse("h:\n  late_ms: 300\n  lost_ms: 100\n");
  auto h = r.section("h");
  const double late = h.number("late_ms", 0, {});
  const double lost = h.number("lost_ms", 0, {});
  if (lost <= late) h.fail("lost_ms", ConfigError::InvalidValue, "must exceed late_ms");
  auto st = r.finish();
  EXPECT_EQ(st.error().code, ConfigError::InvalidValue);
  EXPECT_NE(st.error().message.find("t.yaml:3:3: h.lost_ms: must exceed late_ms"),
            std::string::npos)
      << st.error().message;
}

TEST(ConfigReader, ErrorCodesHaveNames) {
  for (int i = 0; i <= static_cast<int>(ConfigError::InvalidValue); ++i) {
    EXPECT_STRNE(to_string(static_cast<ConfigError>(i)), "unknown config error");
  }
}

}  // namespace
}  // namespace vigil::config
