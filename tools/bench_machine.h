// The machine a benchmark ran on, for the line every `viaface bench` prints first.
#pragma once

#include <string>

namespace viaface::tools {

/// "CPU model, N cores, M GiB" from /proc/cpuinfo and sysconf.
std::string MachineDescription();

}  // namespace viaface::tools
