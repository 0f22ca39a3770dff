// viaface codex build | info | dump (placeholder: filled in by issue 5).
#include "commands.h"
namespace viaface::tools {
void AddCodexCommands(CLI::App&, const GlobalOptions&) {}
}  // namespace viaface::tools
