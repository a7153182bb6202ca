// vigil-check: dispatches to the subcommand named by the first argument.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "commands.hpp"
#include "vigil/core/parse_number.hpp"

namespace vigil::check {

namespace {
std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

void usage(FILE* f) {
  std::fprintf(
      f, "usage: vigil-check COMMAND [OPTIONS]   (vigil-check COMMAND --help)\n\ncommands:\n");
  auto cmds = registry();
  std::sort(cmds.begin(), cmds.end(),
            [](const Command& a, const Command& b) { return std::strcmp(a.name, b.name) < 0; });
  for (const auto& c : cmds) std::fprintf(f, "  %-12s %s\n", c.name, c.summary);
}
}  // namespace

bool register_command(const Command& c) {
  registry().push_back(c);
  return true;
}

bool parse_double(const std::string& text, double& out) {
  // List items may carry blanks after the comma ("0, -90"); the number itself is strict.
  std::string_view s = text;
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  const auto r = vigil::parse_double(s);
  if (!r) return false;
  out = *r;
  return true;
}

bool parse_list(const std::string& text, std::size_t count, double* out, std::size_t& n) {
  n = 0;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (count > 0 && n >= count) return false;
    double v = 0;
    if (!parse_double(item, v)) return false;
    out[n++] = v;
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return count == 0 || n == count;
}

}  // namespace vigil::check

int main(int argc, char** argv) {
  using namespace vigil::check;
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
      std::strcmp(argv[1], "help") == 0) {
    usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  for (const auto& c : registry()) {
    if (std::strcmp(c.name, argv[1]) == 0) return c.run(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "vigil-check: unknown command '%s'\n", argv[1]);
  usage(stderr);
  return 2;
}
