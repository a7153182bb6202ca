// Program and pendant templates ({{ expr }}, {{#for}}): a scenario's parameters or
// vigil-check program's --var values are substituted into them (docs/scenarios.md).
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "vigil/core/result.hpp"

namespace vigil::program {

/// What is wrong with a template; the message names origin:line and the cause.
enum class TemplateError : std::uint8_t {
  Invalid,  ///< bad expression, unknown variable, unmatched {{#for}}/{{/for}}, a limit exceeded
};
[[nodiscard]] const char* to_string(TemplateError e) noexcept;
using TemplateErr = Error<TemplateError>;

/// Evaluates an arithmetic expression: numbers, variables, + - * / %, unary minus,
/// parentheses, and sin cos tan (degrees), sqrt abs floor ceil round min max.
Result<double, TemplateErr> evaluate(const std::string& expr,
                                     const std::map<std::string, double>& vars);

/// Renders a template: `{{ expr }}` is replaced by the value; a line holding only
/// `{{#for NAME in FROM..TO}}` repeats the lines up to its `{{/for}}` for NAME = FROM..TO-1
/// (nestable, at most 10000 repetitions in all). Errors name origin:line.
Result<std::string, TemplateErr> render_template(const std::string& text,
                                                 const std::map<std::string, double>& vars,
                                                 const std::string& origin);

/// Shortest decimal text for v (at most 6 decimals, no trailing zeros, never "-0").
std::string format_number(double v);

}  // namespace vigil::program
