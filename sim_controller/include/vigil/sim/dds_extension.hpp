// The DDS link as a vigil-controller option extension (options.hpp).
#pragma once

#include "vigil/sim/options.hpp"

namespace vigil::sim {

/// --domain, --dds-config, --link-*, --no-dds; builds a DdsHostLink in real time.
OptionExtension& dds_extension();

}  // namespace vigil::sim
