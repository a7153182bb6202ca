// Template rendering and the small expression language of program and pendant templates.
#include "vigil/program/template.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include "vigil/core/limits.hpp"
#include "vigil/core/parse_number.hpp"

namespace vigil::program {
namespace {

/// Recursive descent over + - * / %, unary signs, () and calls: linear in the text, one
/// level of recursion per nesting level, at most kMaxExpressionDepth levels.
class Parser {
 public:
  Parser(const std::string& s, const std::map<std::string, double>& vars) : s_(s), vars_(vars) {}

  bool parse(double& out) {
    if (s_.size() > kMaxExpressionChars) {
      ok_ = false;
      err_ = "expression of " + std::to_string(s_.size()) +
             " characters, above kMaxExpressionChars = " + std::to_string(kMaxExpressionChars);
      return false;
    }
    out = expr();
    skip();
    if (ok_ && pos_ != s_.size()) fail("unexpected '" + s_.substr(pos_, 1) + "'");
    return ok_;
  }
  const std::string& error() const { return err_; }

 private:
  void skip() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  void fail(const std::string& why) {
    if (ok_) {
      ok_ = false;
      err_ = why + " at column " + std::to_string(pos_ + 1) + " of '" + excerpt() + "'";
    }
  }
  /// The expression for a message: whole up to kQuoteChars, else the kQuoteChars before the
  /// error column (a 4 KB expression would otherwise fill the terminal).
  std::string excerpt() const {
    constexpr std::size_t kQuoteChars = 60;
    if (s_.size() <= kQuoteChars) return s_;
    const std::size_t end = std::min(s_.size(), pos_ + 1);
    const std::size_t begin = end > kQuoteChars ? end - kQuoteChars : 0;
    return (begin > 0 ? "..." : "") + s_.substr(begin, end - begin) +
           (end < s_.size() ? "..." : "");
  }
  /// One nesting level deeper; false (and an error) past kMaxExpressionDepth.
  bool enter() {
    if (++depth_ > kMaxExpressionDepth) {
      fail("expression nested deeper than kMaxExpressionDepth = " +
           std::to_string(kMaxExpressionDepth));
      return false;
    }
    return true;
  }
  /// Length of the decimal literal at pos_: digits [. digits] [e [+-] digits].
  std::size_t literal_length() const {
    std::size_t i = pos_;
    const auto digits = [&] {
      while (i < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i]))) ++i;
    };
    digits();
    if (i < s_.size() && s_[i] == '.') {
      ++i;
      digits();
    }
    if (i < s_.size() && (s_[i] == 'e' || s_[i] == 'E')) {
      std::size_t j = i + 1;
      if (j < s_.size() && (s_[j] == '+' || s_[j] == '-')) ++j;
      if (j < s_.size() && std::isdigit(static_cast<unsigned char>(s_[j]))) {
        i = j;
        digits();
      }
    }
    return i - pos_;
  }
  bool eat(char c) {
    skip();
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  double expr() {
    double v = term();
    while (ok_) {
      if (eat('+'))
        v += term();
      else if (eat('-'))
        v -= term();
      else
        break;
    }
    return v;
  }
  double term() {
    double v = unary();
    while (ok_) {
      if (eat('*')) {
        v *= unary();
      } else if (eat('/')) {
        const double d = unary();
        if (d == 0.0)
          fail("division by zero");
        else
          v /= d;
      } else if (eat('%')) {
        const double d = unary();
        if (d == 0.0)
          fail("modulo by zero");
        else
          v = std::fmod(v, d);
      } else {
        break;
      }
    }
    return v;
  }
  double unary() {
    // Signs loop instead of recursing: "- - - -1" costs no stack.
    bool negative = false;
    while (ok_) {
      if (eat('-'))
        negative = !negative;
      else if (!eat('+'))
        break;
    }
    const double v = primary();
    return negative ? -v : v;
  }
  double primary() {
    skip();
    if (!ok_) return 0.0;
    if (pos_ >= s_.size()) {
      fail("expression ends early");
      return 0.0;
    }
    if (eat('(')) {
      if (!enter()) return 0.0;
      const double v = expr();
      --depth_;
      if (!eat(')')) fail("missing ')'");
      return v;
    }
    const char c = s_[pos_];
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      const std::size_t used = literal_length();
      const auto v = parse_double(std::string_view(s_).substr(pos_, used));
      if (!v) {
        fail(std::string("bad number (") + to_string(v.error()) + ")");
        return 0.0;
      }
      pos_ += used;
      return *v;
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      const std::size_t start = pos_;
      while (pos_ < s_.size() &&
             (std::isalnum(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_'))
        ++pos_;
      const std::string id = s_.substr(start, pos_ - start);
      if (eat('(')) {
        if (!enter()) return 0.0;
        const double v = call(id);
        --depth_;
        return v;
      }
      const auto it = vars_.find(id);
      if (it == vars_.end()) {
        fail("unknown variable '" + id + "'");
        return 0.0;
      }
      return it->second;
    }
    fail("unexpected '" + std::string(1, c) + "'");
    return 0.0;
  }
  double call(const std::string& fn) {
    std::vector<double> args;
    if (!eat(')')) {
      do {
        args.push_back(expr());
      } while (ok_ && eat(','));
      if (!eat(')')) fail("missing ')' after arguments of " + fn);
    }
    if (!ok_) return 0.0;
    const auto one = [&](auto f) {
      if (args.size() != 1) {
        fail(fn + " takes 1 argument");
        return 0.0;
      }
      return static_cast<double>(f(args[0]));
    };
    constexpr double kDeg = 3.14159265358979323846 / 180.0;
    if (fn == "sin") return one([&](double x) { return std::sin(x * kDeg); });
    if (fn == "cos") return one([&](double x) { return std::cos(x * kDeg); });
    if (fn == "tan") return one([&](double x) { return std::tan(x * kDeg); });
    if (fn == "abs") return one([](double x) { return std::fabs(x); });
    if (fn == "floor") return one([](double x) { return std::floor(x); });
    if (fn == "ceil") return one([](double x) { return std::ceil(x); });
    if (fn == "round") return one([](double x) { return std::round(x); });
    if (fn == "sqrt") {
      if (args.size() == 1 && args[0] < 0.0) {
        fail("sqrt of a negative number");
        return 0.0;
      }
      return one([](double x) { return std::sqrt(x); });
    }
    if (fn == "min" || fn == "max") {
      if (args.empty()) {
        fail(fn + " needs arguments");
        return 0.0;
      }
      double v = args[0];
      for (double a : args) v = fn == "min" ? std::min(v, a) : std::max(v, a);
      return v;
    }
    fail("unknown function '" + fn + "'");
    return 0.0;
  }

  std::string s_;  // a copy: callers pass temporaries
  const std::map<std::string, double>& vars_;
  std::size_t pos_ = 0;
  std::size_t depth_ = 0;
  bool ok_ = true;
  std::string err_;
};

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

struct Renderer {
  const std::vector<std::string>& lines;
  const std::string& origin;
  std::string out;
  std::string err;
  std::size_t repetitions = 0;
  std::size_t work = 0;
  std::vector<std::size_t> close_of;  ///< for each {{#for}} line, its {{/for}}; else lines.size()
  std::vector<std::size_t> prefix;    ///< prefix[i]: bytes (with newlines) of lines [0, i)

  TemplateErr error(std::size_t line, const std::string& why) const {
    return {TemplateError::Invalid, origin + ":" + std::to_string(line + 1) + ": " + why};
  }
  TemplateErr work_error(std::size_t line) const {
    return error(line, "template expands past " + std::string(kMaxTemplateWorkBytes.name) + " = " +
                           std::to_string(kMaxTemplateWorkBytes.bytes) +
                           " bytes of lines processed (loops too large)");
  }

  /// Matches every {{#for}} with its {{/for}} in one pass; bounds the nesting.
  bool match_blocks(TemplateErr& e) {
    close_of.assign(lines.size(), lines.size());
    prefix.assign(lines.size() + 1, 0);
    for (std::size_t i = 0; i < lines.size(); ++i) prefix[i + 1] = prefix[i] + lines[i].size() + 1;
    std::vector<std::size_t> open;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const std::string t = trim(lines[i]);
      if (t.rfind("{{#for", 0) == 0) {
        if (open.size() >= kMaxTemplateLoopDepth) {
          e = error(i, "{{#for}} nested deeper than kMaxTemplateLoopDepth = " +
                           std::to_string(kMaxTemplateLoopDepth));
          return false;
        }
        open.push_back(i);
      } else if (t == "{{/for}}") {
        if (open.empty()) {
          e = error(i, "{{/for}} without {{#for}}");
          return false;
        }
        close_of[open.back()] = i;
        open.pop_back();
      }
    }
    if (!open.empty()) {
      e = error(open.back(), "{{#for}} without {{/for}}");
      return false;
    }
    return true;
  }

  bool substitute(std::size_t li, const std::map<std::string, double>& vars, std::string& result,
                  TemplateErr& e) const {
    const std::string& s = lines[li];
    std::size_t pos = 0;
    result.clear();
    while (true) {
      const std::size_t open = s.find("{{", pos);
      if (open == std::string::npos) {
        result += s.substr(pos);
        return true;
      }
      const std::size_t close = s.find("}}", open + 2);
      if (close == std::string::npos) {
        e = error(li, "'{{' without '}}'");
        return false;
      }
      result += s.substr(pos, open - pos);
      const std::string ex = s.substr(open + 2, close - open - 2);
      double v = 0.0;
      Parser p(ex, vars);
      if (!p.parse(v)) {
        e = error(li, p.error());
        return false;
      }
      if (!std::isfinite(v)) {
        e = error(li, "'" + trim(ex) + "' is not finite");
        return false;
      }
      result += format_number(v);
      pos = close + 2;
    }
  }

  /// A {{#for NAME in FROM..TO}} line, checked: the variable, the rounded bounds, the line of
  /// its {{/for}} and its repetitions.
  struct ForLoop {
    std::string name;
    long first = 0, last = 0;
    std::size_t close = 0, count = 0;
  };

  /// Parses the {{#for}} on line i (trimmed text t) and bounds its work before its first pass.
  Result<ForLoop, TemplateErr> for_head(std::size_t i, const std::string& t,
                                        const std::map<std::string, double>& vars) const {
    if (t.size() < 8 || t.substr(t.size() - 2) != "}}")
      return error(i, "expected {{#for NAME in FROM..TO}}");
    std::istringstream head(t.substr(6, t.size() - 8));
    ForLoop loop;
    std::string in, range;
    head >> loop.name >> in;
    std::getline(head, range);
    const std::size_t dots = range.find("..");
    if (loop.name.empty() || in != "in" || dots == std::string::npos)
      return error(i, "expected {{#for NAME in FROM..TO}}");
    double from = 0.0, to = 0.0;
    Parser pf(range.substr(0, dots), vars), pt(range.substr(dots + 2), vars);
    if (!pf.parse(from)) return error(i, pf.error());
    if (!pt.parse(to)) return error(i, pt.error());
    loop.close = close_of[i];
    if (loop.close == lines.size()) return error(i, "{{#for}} without {{/for}}");
    // Bounds within the repetition limit before they are rounded (lround of 1e300 is
    // undefined).
    if (std::fabs(from) > kMaxTemplateLoopBound || std::fabs(to) > kMaxTemplateLoopBound) {
      return error(i, "loop bounds beyond +-kMaxTemplateLoopBound = " +
                          format_number(kMaxTemplateLoopBound));
    }
    // Both bounds of the loop's work before its first pass: its repetitions, and the lines
    // its body makes the renderer process (nested loops add theirs when they start).
    loop.first = std::lround(from);
    loop.last = std::lround(to);
    loop.count = loop.last > loop.first ? static_cast<std::size_t>(loop.last - loop.first) : 0;
    if (loop.count > kMaxTemplateRepetitions - repetitions) {
      return error(i, "{{#for}} of " + std::to_string(loop.count) + " repetitions, " +
                          std::to_string(repetitions) +
                          " before it: above kMaxTemplateRepetitions = " +
                          std::to_string(kMaxTemplateRepetitions));
    }
    const std::size_t body = prefix[loop.close] - prefix[i + 1];
    if (loop.count > 0 && body > (kMaxTemplateWorkBytes.bytes - work) / loop.count)
      return work_error(i);
    return loop;
  }

  /// The body of the loop that starts on line i, once per value; the variable keeps (or
  /// loses) its outer value afterwards.
  bool render_loop(const ForLoop& loop, std::size_t i, std::map<std::string, double>& vars,
                   TemplateErr& e) {
    repetitions += loop.count;
    const bool had = vars.count(loop.name) != 0;
    const double saved = had ? vars[loop.name] : 0.0;
    for (long k = loop.first; k < loop.last; ++k) {
      vars[loop.name] = static_cast<double>(k);
      if (!render(i + 1, loop.close, vars, e)) return false;
    }
    if (had)
      vars[loop.name] = saved;
    else
      vars.erase(loop.name);
    return true;
  }

  bool render(std::size_t begin, std::size_t end, std::map<std::string, double>& vars,
              TemplateErr& e) {
    std::string line;
    for (std::size_t i = begin; i < end; ++i) {
      work += lines[i].size() + 1;
      if (work > kMaxTemplateWorkBytes.bytes) {
        e = work_error(i);
        return false;
      }
      const std::string t = trim(lines[i]);
      if (t == "{{/for}}") {
        e = error(i, "{{/for}} without {{#for}}");
        return false;
      }
      if (t.rfind("{{#for", 0) == 0) {
        auto loop = for_head(i, t, vars);
        if (!loop) {
          e = loop.error();
          return false;
        }
        if (!render_loop(loop.value(), i, vars, e)) return false;
        i = loop->close;
        continue;
      }
      if (!substitute(i, vars, line, e)) return false;
      if (out.size() + line.size() + 1 > kMaxTemplateRenderedBytes.bytes) {
        e = error(i, "rendered text above " + std::string(kMaxTemplateRenderedBytes.name) + " = " +
                         std::to_string(kMaxTemplateRenderedBytes.bytes) +
                         " bytes (the limit of the program or script file it stands for)");
        return false;
      }
      out += line;
      out += '\n';
    }
    return true;
  }
};

}  // namespace

const char* to_string(TemplateError e) noexcept {
  switch (e) {
    case TemplateError::Invalid:
      return "invalid template";
  }
  return "unknown template error";
}

Result<double, TemplateErr> evaluate(const std::string& expr,
                                     const std::map<std::string, double>& vars) {
  Parser p(expr, vars);
  double v = 0.0;
  if (!p.parse(v)) return TemplateErr{TemplateError::Invalid, p.error()};
  if (!std::isfinite(v)) return TemplateErr{TemplateError::Invalid, "'" + expr + "' is not finite"};
  return v;
}

Result<std::string, TemplateErr> render_template(const std::string& text,
                                                 const std::map<std::string, double>& vars,
                                                 const std::string& origin) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  Renderer r{lines, origin, {}, {}, 0, 0, {}, {}};
  std::map<std::string, double> scope = vars;
  TemplateErr e;
  if (!r.match_blocks(e)) return e;
  if (!r.render(0, lines.size(), scope, e)) return e;
  return std::move(r.out);
}

std::string format_number(double v) {
  if (std::fabs(v) < 5e-7) return "0";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  std::string s(buf);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

}  // namespace vigil::program
