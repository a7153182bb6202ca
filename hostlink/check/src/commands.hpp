// Subcommands of vigil-check: each src/<name>.cpp defines one and registers it at start-up.
//
//   namespace { int run(int argc, char** argv) { ... } }
//   VIGIL_CHECK_COMMAND(program, "check a program against the cell", run);
//
// argv[0] is the subcommand name. Exit codes (docs/cli.md): 0 ok, 1 the check failed, 2 bad
// option or value, 3 bad input file. `COMMAND --help` prints to stdout and exits 0.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>

#include "vigil/core/result.hpp"

namespace vigil::check {

using CommandFn = int (*)(int argc, char** argv);

struct Command {
  const char* name;
  const char* summary;
  CommandFn run;
};

/// What a failed step of a subcommand means for its exit code.
enum class CheckError : std::uint8_t {
  BadOption,  ///< exit 2
  BadInput,   ///< exit 3: a cell, params, mesh or program file
};
using StepError = Error<CheckError>;

inline StepError bad_option(std::string msg) { return {CheckError::BadOption, std::move(msg)}; }
inline StepError bad_input(std::string msg) { return {CheckError::BadInput, std::move(msg)}; }

/// Adds a subcommand; returns true (used for static registration).
bool register_command(const Command& c);

/// Strict number parsing for options: the whole text must be a finite number.
bool parse_double(const std::string& text, double& out);
/// Comma-separated finite numbers; `count` of them when count > 0.
bool parse_list(const std::string& text, std::size_t count, double* out, std::size_t& n);

}  // namespace vigil::check

#define VIGIL_CHECK_COMMAND(ident, summary, fn)                \
  namespace {                                                  \
  [[maybe_unused]] const bool vigil_check_registered_##ident = \
      ::vigil::check::register_command({#ident, summary, fn}); \
  }
