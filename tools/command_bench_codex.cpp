// viaface bench codex (placeholder: filled in by issue 5).
#include "commands.h"
namespace viaface::tools {
void AddBenchCodexCommand(CLI::App&, const GlobalOptions&) {}
}  // namespace viaface::tools
