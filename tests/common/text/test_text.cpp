// The text formats of the tools: CSV traces, HTML and URL escaping.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "vigil/text/csv.hpp"
#include "vigil/text/html.hpp"

namespace vt = vigil::text;

TEST(Csv, ParsesAndRejectsRaggedRows) {
  auto t = vt::parse_csv("a,b\n1,2\n3,x\n", "t.csv");
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->column({"z", "b"}), 1);
  EXPECT_EQ(t->column({"z"}), -1);
  const auto b = t->numbers(1);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_DOUBLE_EQ(b[0], 2.0);
  EXPECT_TRUE(std::isnan(b[1]));
  auto bad = vt::parse_csv("a,b\n1,2\n3\n", "t.csv");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("t.csv:3"), std::string::npos);
  EXPECT_EQ(bad.error().code, vt::CsvError::Parse);
  auto empty = vt::parse_csv("", "e.csv");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().code, vt::CsvError::Parse);
}

TEST(Csv, SkipsCommentsQuotesAndBlanksAroundCells) {
  auto t = vt::parse_csv("# a trace\nname, value\n\"a,b\" , 1.5\r\n", "q.csv");
  ASSERT_TRUE(t.ok()) << t.error().message;
  ASSERT_EQ(t->columns.size(), 2u);
  EXPECT_EQ(t->columns[1], "value");
  ASSERT_EQ(t->rows.size(), 1u);
  EXPECT_EQ(t->texts(0), std::vector<std::string>{"a,b"});
  EXPECT_DOUBLE_EQ(t->numbers(t->column({"value"}))[0], 1.5);
  EXPECT_TRUE(t->numbers(-1).empty());
  EXPECT_TRUE(t->texts(-1).empty());
}

TEST(Csv, ReadsAFileAndNamesAMissingOne) {
  const auto dir = std::filesystem::temp_directory_path() / "vigil_test_text";
  std::filesystem::create_directories(dir);
  const auto file = dir / "t.csv";
  std::ofstream(file) << "a\n7\n";
  auto t = vt::read_csv(file);
  ASSERT_TRUE(t.ok()) << t.error().message;
  EXPECT_DOUBLE_EQ(t->numbers(0)[0], 7.0);
  auto missing = vt::read_csv(dir / "none.csv");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, vt::CsvError::FileNotFound);
  EXPECT_NE(missing.error().message.find("none.csv"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(Html, EscapesTheFiveCharacters) {
  EXPECT_EQ(vt::html_escape("a<b>&\"c'd"), "a&lt;b&gt;&amp;&quot;c&#39;d");
  EXPECT_EQ(vt::html_escape("plain text 1.5"), "plain text 1.5");
  EXPECT_EQ(vt::html_escape(""), "");
}

TEST(Html, UrlPathKeepsSafeBytesAndEncodesTheRest) {
  EXPECT_EQ(vt::url_path_escape("runs/a_b-c.d~e/with"), "runs/a_b-c.d~e/with");
  EXPECT_EQ(vt::url_path_escape("a b#?%&"), "a%20b%23%3F%25%26");
  EXPECT_EQ(vt::url_path_escape("\xc3\xa9"), "%C3%A9");
}
