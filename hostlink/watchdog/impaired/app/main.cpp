// vigil-watchdog-impaired (harness): vigil-watchdog with link impairment, the --link-* flags
// (docs/link.md, "Link impairment"). For tests and scenarios only: never installed.
#include <span>
#include <string>
#include <vector>

#include "vigil/watchdog/impairment_extension.hpp"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  static vigil::watchdog::ImpairmentExtension impairment;
  vigil::watchdog::RuntimeExtension* const extensions[] = {&impairment};
  return vigil::watchdog::watchdog_main(args, extensions, "vigil-watchdog-impaired");
}
