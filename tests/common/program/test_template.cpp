// Template language of scenario programs and pendant scripts.
#include <gtest/gtest.h>

#include "vigil/core/limits.hpp"
#include "vigil/program/template.hpp"

namespace vs = vigil::program;

TEST(Template, ArithmeticPrecedenceAndFunctions) {
  const std::map<std::string, double> v{{"r", 100.0}, {"n", 3.0}};
  EXPECT_DOUBLE_EQ(*vs::evaluate("1 + 2 * 3", v), 7.0);
  EXPECT_DOUBLE_EQ(*vs::evaluate("(1 + 2) * 3", v), 9.0);
  EXPECT_DOUBLE_EQ(*vs::evaluate("-r / 4 + n", v), -22.0);
  EXPECT_DOUBLE_EQ(*vs::evaluate("7 % 4", v), 3.0);
  EXPECT_NEAR(*vs::evaluate("r * cos(60)", v), 50.0, 1e-9);
  EXPECT_NEAR(*vs::evaluate("r * sin(30)", v), 50.0, 1e-9);
  EXPECT_DOUBLE_EQ(*vs::evaluate("max(1, n, 2) + min(4, r)", v), 7.0);
  EXPECT_DOUBLE_EQ(*vs::evaluate("sqrt(16) + abs(-1) + floor(2.7) + ceil(0.2) + round(1.5)", v),
                   10.0);
}

TEST(Template, ExpressionErrorsSayWhy) {
  const std::map<std::string, double> v{{"r", 1.0}};
  auto e = vs::evaluate("r + q", v);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("unknown variable 'q'"), std::string::npos);
  EXPECT_NE(vs::evaluate("1 / (r - 1)", v).error().message.find("division by zero"),
            std::string::npos);
  EXPECT_NE(vs::evaluate("sqrt(-1)", v).error().message.find("negative"), std::string::npos);
  EXPECT_NE(vs::evaluate("foo(1)", v).error().message.find("unknown function"), std::string::npos);
  EXPECT_NE(vs::evaluate("(1 + 2", v).error().message.find("missing ')'"), std::string::npos);
  EXPECT_NE(vs::evaluate("1 2", v).error().message.find("unexpected"), std::string::npos);
  EXPECT_FALSE(vs::evaluate("", v).ok());
}

TEST(Template, SubstitutesAndLoops) {
  const std::string text =
      "SPEED {{speed_pct}}\n"
      "{{#for k in 0..passes}}\n"
      "MOVES {{100 + k * 10}} 0 {{z0 - k * pitch}}\n"
      "{{/for}}\n"
      "END\n";
  auto r = vs::render_template(
      text, {{"speed_pct", 50}, {"passes", 3}, {"z0", 400}, {"pitch", 12.5}}, "t.prog");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(*r, "SPEED 50\nMOVES 100 0 400\nMOVES 110 0 387.5\nMOVES 120 0 375\nEND\n");
}

TEST(Template, NestedLoopsAndScopes) {
  const std::string text =
      "{{#for i in 0..2}}\n"
      "{{#for j in i..2}}\n"
      "{{i}}{{j}}\n"
      "{{/for}}\n"
      "{{/for}}\n";
  auto r = vs::render_template(text, {}, "n");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(*r, "00\n01\n11\n");
}

TEST(Template, ErrorsNameTheLine) {
  auto r = vs::render_template("A\nB {{ x + 1 }}\n", {}, "prog.tmpl");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, vs::TemplateError::Invalid);
  EXPECT_NE(r.error().message.find("prog.tmpl:2:"), std::string::npos) << r.error().message;
  EXPECT_NE(vs::render_template("{{#for k in 0..3}}\nx\n", {}, "f")
                .error()
                .message.find("without {{/for}}"),
            std::string::npos);
  EXPECT_NE(vs::render_template("x\n{{/for}}\n", {}, "f").error().message.find("f:2:"),
            std::string::npos);
  EXPECT_NE(
      vs::render_template("{{#for k 0..3}}\n{{/for}}\n", {}, "f").error().message.find("expected"),
      std::string::npos);
  EXPECT_NE(vs::render_template("a {{ 1 + 2\n", {}, "f").error().message.find("without '}}'"),
            std::string::npos);
}

TEST(Template, RepetitionsAreBounded) {
  auto r = vs::render_template("{{#for k in 0..1e9}}\nx\n{{/for}}\n", {}, "f");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("repetitions"), std::string::npos);
}

TEST(Template, NumberFormatting) {
  EXPECT_EQ(vs::format_number(1.0), "1");
  EXPECT_EQ(vs::format_number(-0.0000001), "0");
  EXPECT_EQ(vs::format_number(0.125), "0.125");
  EXPECT_EQ(vs::format_number(-12.5), "-12.5");
  EXPECT_EQ(vs::format_number(1.0 / 3.0), "0.333333");
}

// ---- Limits (docs/limits.md): deep or huge input gives an error, never a crash or a stall --

TEST(TemplateLimits, DeepParenthesesAreAnErrorNotAStackOverflow) {
  // 30,000 nested parentheses used to overflow the stack (SIGSEGV).
  const std::string deep = std::string(30000, '(') + "1" + std::string(30000, ')');
  auto e = vs::evaluate(deep, {});
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("kMaxExpressionChars"), std::string::npos)
      << e.error().message.substr(0, 200);
  // Within the size limit, the depth limit speaks.
  const std::string d100 = std::string(100, '(') + "1" + std::string(100, ')');
  auto d = vs::evaluate(d100, {});
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("kMaxExpressionDepth = 64"), std::string::npos)
      << d.error().message.substr(0, 200);
  // The message quotes the text before the column, not the whole expression.
  const std::string d2000 = std::string(2000, '(') + "1" + std::string(2000, ')');
  auto q = vs::evaluate(d2000, {});
  ASSERT_FALSE(q.ok());
  EXPECT_NE(q.error().message.find("at column 66 of '..." + std::string(60, '(') + "...'"),
            std::string::npos)
      << q.error().message.substr(0, 300);
  EXPECT_LT(q.error().message.size(), 200u) << q.error().message.substr(0, 300);
  std::string calls;
  for (int i = 0; i < 100; ++i) calls += "abs(";
  calls += "1" + std::string(100, ')');
  auto c = vs::evaluate(calls, {});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("kMaxExpressionDepth"), std::string::npos);
  const std::string ok64 = std::string(64, '(') + "2" + std::string(64, ')');
  EXPECT_DOUBLE_EQ(*vs::evaluate(ok64, {}), 2.0);
}

TEST(TemplateLimits, ManySignsDoNotRecurse) {
  EXPECT_DOUBLE_EQ(*vs::evaluate(std::string(4000, '-') + "3", {}), 3.0);
  EXPECT_DOUBLE_EQ(*vs::evaluate(std::string(3999, '-') + "3", {}), -3.0);
}

TEST(TemplateLimits, LongExpressionInATemplateIsAnErrorWithItsLine) {
  std::string ex = "1";
  for (int i = 0; i < 1000000; ++i) ex += "+1";
  auto r = vs::render_template("SPEED 10\nDELAY {{ " + ex + " }}\n", {}, "p.prg");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message.rfind("p.prg:2: expression of ", 0), 0u)
      << r.error().message.substr(0, 200);
  // Just under the limit: evaluated, and linear (no copy of the rest of the text per number).
  std::string ok = "1";
  while (ok.size() + 2 <= vigil::kMaxExpressionChars) ok += "+1";
  EXPECT_DOUBLE_EQ(*vs::evaluate(ok, {}), static_cast<double>((ok.size() + 1) / 2));
}

TEST(TemplateLimits, NestedLoopsAndOutputAreBounded) {
  std::string t;
  for (int i = 0; i < 9; ++i) t += "{{#for i" + std::to_string(i) + " in 0..1}}\n";
  t += "X\n";
  for (int i = 0; i < 9; ++i) t += "{{/for}}\n";
  auto r = vs::render_template(t, {}, "n.prg");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(
      r.error().message.find("n.prg:9: {{#for}} nested deeper than kMaxTemplateLoopDepth = 8"),
      std::string::npos)
      << r.error().message;
  // 10000 repetitions of a 1 KB line: 10 MB, above the program-file limit.
  auto big = vs::render_template(
      "{{#for i in 0..10000}}\n" + std::string(1000, 'x') + "\n{{/for}}\n", {}, "b.prg");
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.error().message.find("kMaxTemplateRenderedBytes"), std::string::npos)
      << big.error().message;
  auto huge = vs::render_template("{{#for i in 0..1e300}}\nX\n{{/for}}\n", {}, "h.prg");
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.error().message.find("h.prg:1: loop bounds beyond +-kMaxTemplateLoopBound"),
            std::string::npos)
      << huge.error().message;
  auto unclosed = vs::render_template("{{#for i in 0..2}}\nX\n", {}, "u.prg");
  ASSERT_FALSE(unclosed.ok());
  EXPECT_NE(unclosed.error().message.find("u.prg:1: {{#for}} without {{/for}}"), std::string::npos);
}

TEST(TemplateLimits, RepetitionsAreCountedBeforeTheLoopRuns) {
  // An empty body costs nothing but its repetitions: only the count bounds it.
  const std::string n = std::to_string(vigil::kMaxTemplateRepetitions);
  EXPECT_TRUE(vs::render_template("{{#for k in 0.." + n + "}}\n{{/for}}\n", {}, "r.prg").ok());
  auto over = vs::render_template("A\n{{#for k in 0.." + n + " + 1}}\n{{/for}}\n", {}, "r.prg");
  ASSERT_FALSE(over.ok());
  EXPECT_NE(over.error().message.find("r.prg:2: {{#for}} of 10001 repetitions, 0 before it: above "
                                      "kMaxTemplateRepetitions = 10000"),
            std::string::npos)
      << over.error().message;
  // Checked before the first pass: the body's error (line 3) is never reached.
  auto first =
      vs::render_template("A\n{{#for k in 0..20000}}\nB {{ 1 / 0 }}\n{{/for}}\n", {}, "r.prg");
  ASSERT_FALSE(first.ok());
  EXPECT_NE(first.error().message.find("r.prg:2: {{#for}} of 20000"), std::string::npos)
      << first.error().message;
  // Nested loops: 100 outer passes of 100 inner ones fit with the outer 100; one more inner does
  // not.
  const std::string nested = "{{#for i in 0..100}}\n{{#for j in 0..INNER}}\n{{/for}}\n{{/for}}\n";
  auto fits = vs::render_template(nested, {{"INNER", 99}}, "r.prg");
  EXPECT_TRUE(fits.ok()) << fits.error().message;
  auto nested_over = vs::render_template(
      "{{#for i in 0..100}}\n{{#for j in 0..100}}\n{{/for}}\n{{/for}}\n", {}, "r.prg");
  ASSERT_FALSE(nested_over.ok());
  EXPECT_NE(
      nested_over.error().message.find("r.prg:2: {{#for}} of 100 repetitions, 10000 before it"),
      std::string::npos)
      << nested_over.error().message;
}

TEST(TemplateLimits, WorkIsBoundedEvenWhenNothingIsRendered) {
  // Inner loops of no pass render nothing, yet each outer pass processes their 4 KB lines:
  // 5000 passes x 2 x 4 KB = 40 MB of work, within the repetition and rendered-size limits.
  const std::string empty_loop = "{{#for j in 0..0" + std::string(4000, ' ') + "}}\n{{/for}}\n";
  const std::string t = "{{#for i in 0..5000}}\n" + empty_loop + empty_loop + "{{/for}}\n";
  auto r = vs::render_template(t, {}, "w.prg");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(
                "w.prg:1: template expands past kMaxTemplateWorkBytes = 16777216 bytes"),
            std::string::npos)
      << r.error().message;
  // The same body a few times is fine (and renders nothing).
  auto few = vs::render_template("{{#for i in 0..10}}\n" + empty_loop + empty_loop + "{{/for}}\n",
                                 {}, "w.prg");
  ASSERT_TRUE(few.ok()) << few.error().message;
  EXPECT_EQ(*few, "");
}

TEST(TemplateLimits, NumbersAreStrict) {
  EXPECT_FALSE(vs::evaluate("1e999", {}).ok());
  EXPECT_FALSE(vs::evaluate("1.5.5", {}).ok());
  EXPECT_DOUBLE_EQ(*vs::evaluate("1.5e1", {}), 15.0);
  EXPECT_DOUBLE_EQ(*vs::evaluate(".5 + 2.", {}), 2.5);
}
