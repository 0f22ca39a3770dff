// viaface: text-to-audiovisual speech synthesis after Kuratate, Yehia & Vatikiotis-Bateson (1998).
// Every failure is caught here once and becomes one line on stderr and an exit code:
// 0 ok, 1 failure (bad input, I/O, library errors), 2 usage.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "commands.h"
#include "viaface/base/error.h"

namespace {

void PrintNested(const std::exception& e) {
  std::fprintf(stderr, "viaface: error: %s\n", e.what());
}

}  // namespace

int main(int argc, char** argv) {
  using namespace viaface::tools;
  CLI::App app{
      "viaface: talking-face movies from measured face markers, via points or text.\n"
      "Example: viaface animate --markers take1.csv --audio take1.wav -o take1.mp4",
      "viaface"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "viaface 0.1.0");
  GlobalOptions global;
  app.add_flag("-q,--quiet", global.quiet, "No progress output on stderr");
  AddAnimateCommand(app, global);
  AddFaceCommands(app, global);
  AddAssetsCommands(app, global);
  AddBenchCommands(app, global);
  AddDemoCommand(app, global);
  AddCorpusCommands(app, global);
  AddViaPointCommands(app, global);
  AddCodexCommands(app, global);
  AddAcousticsCommands(app, global);
  AddSayCommand(app, global);
  AddExportCommand(app, global);
  AddBatchCommand(app, global);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const viaface::UsageError& e) {
    std::fprintf(stderr, "viaface: usage: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    PrintNested(e);
    return 1;
  }
  return global.exit_code;
}
