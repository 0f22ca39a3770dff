// viaface say and viaface bench say (placeholder: filled in by issue 5).
#include "commands.h"
namespace viaface::tools {
void AddSayCommand(CLI::App&, const GlobalOptions&) {}
void AddBenchSayCommand(CLI::App&, const GlobalOptions&) {}
}  // namespace viaface::tools
