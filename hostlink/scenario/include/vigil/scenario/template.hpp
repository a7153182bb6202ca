// Program and pendant templates: the scenario's user parameters are substituted into them.
#pragma once

#include <map>
#include <string>

#include "vigil/scenario/scenario.hpp"

namespace vigil::scenario {

/// Evaluates an arithmetic expression: numbers, variables, + - * / %, unary minus,
/// parentheses, and sin cos tan (degrees), sqrt abs floor ceil round min max.
Result<double, ScenarioErr> evaluate(const std::string& expr,
                                     const std::map<std::string, double>& vars);

/// Renders a template: `{{ expr }}` is replaced by the value; a line holding only
/// `{{#for NAME in FROM..TO}}` repeats the lines up to its `{{/for}}` for NAME = FROM..TO-1
/// (nestable, at most 10000 repetitions in all). Errors name origin:line.
Result<std::string, ScenarioErr> render_template(const std::string& text,
                                                 const std::map<std::string, double>& vars,
                                                 const std::string& origin);

/// Shortest decimal text for v (at most 6 decimals, no trailing zeros, never "-0").
std::string format_number(double v);

}  // namespace vigil::scenario
