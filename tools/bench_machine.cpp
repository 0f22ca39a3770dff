#include "bench_machine.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <thread>

namespace viaface::tools {

std::string MachineDescription() {
  std::string cpu = "unknown CPU";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  char text[512];
  std::snprintf(text, sizeof text, "%s, %u cores, %.0f GiB", cpu.c_str(), std::thread::hardware_concurrency(),
                static_cast<double>(pages) * page / (1024.0 * 1024 * 1024));
  return text;
}

}  // namespace viaface::tools
