// The link's fault seam (link_faults.hpp): names.
#include "vigil/wire/link_faults.hpp"

namespace vigil::wire {

const char* to_string(Direction d) noexcept { return d == Direction::Tx ? "tx" : "rx"; }

}  // namespace vigil::wire
