// vigil-watchdog: the PC-side process (docs/tools/vigil-watchdog.md). The product build: no
// runtime extension, so no link impairment (the harness build: hostlink/watchdog/impaired/).
#include <span>
#include <string>
#include <vector>

#include "vigil/watchdog/command_line.hpp"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  return vigil::watchdog::watchdog_main(args, {}, "vigil-watchdog");
}
