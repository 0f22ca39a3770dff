// viaface assets status | import | fetch: the third-party faces and recordings, checked by sha256.
#include <cstdio>
#include <memory>

#include "commands.h"
#include "viaface/base/error.h"
#include "viaface/face/face_assets.h"
#include "viaface/face/face_catalog.h"

namespace viaface::tools {
// Named, not anonymous: the CLI is a unity build (tools/CMakeLists.txt), and there the helpers of
// several command files share one translation unit.
namespace assets_command {

void PrintStatus(const std::filesystem::path& dir) {
  const auto status = face::CheckAssets(dir);
  std::printf("assets folder: %s\n", status.dir.c_str());
  for (const auto& set : status.sets) {
    std::printf("  %-20s %3d/%3d files verified%s\n", set.name.c_str(), set.verified, set.files,
                set.complete() ? "" : "  (incomplete)");
    for (std::size_t i = 0; i < set.problems.size() && i < 5; ++i) std::printf("      %s\n", set.problems[i].c_str());
    if (set.problems.size() > 5) std::printf("      … and %zu more\n", set.problems.size() - 5);
  }
  std::printf("default face (--face auto): %s\n", face::AutoFaceName(dir).c_str());
}

}  // namespace assets_command

void AddAssetsCommands(CLI::App& app, const GlobalOptions& global) {
  using namespace assets_command;
  auto* assets = app.add_subcommand("assets", "Third-party faces and recordings (ICT-FaceKit, MakeHuman, ...)")
                     ->require_subcommand(1);
  auto dir = std::make_shared<std::string>();
  auto sets = std::make_shared<std::vector<std::string>>();
  auto from = std::make_shared<std::string>();

  auto* status = assets->add_subcommand("status",
                                        "Which asset sets are present and verified, and the face `auto` picks.\n"
                                        "Example: viaface assets status");
  status->add_option("--assets", *dir, "Assets folder (default: $VIAFACE_ASSETS, else ~/.local/share/viaface/assets)");
  status->callback([dir] { PrintStatus(face::FindAssetsDir(*dir)); });

  auto* import = assets->add_subcommand("import",
                                        "Copy the asset files from a local copy, verifying every sha256.\n"
                                        "Example: viaface assets import ../shared/data");
  import->add_option("DIR", *from, "A folder laid out like the assets folder (ict-facekit/, makehuman/, ...)")
      ->required();
  import->add_option("--assets", *dir, "Destination (default: $VIAFACE_ASSETS, else ~/.local/share/viaface/assets)");
  import->add_option("--sets", *sets, "Only these sets (comma-separated)")->delimiter(',');
  import->callback([dir, sets, from, &global] {
    const auto to = face::FindAssetsDir(*dir);
    face::ImportAssets(*from, to, *sets);
    if (!global.quiet) PrintStatus(to);
  });

  auto* fetch = assets->add_subcommand("fetch",
                                       "Download the asset files from their pinned upstream commits, checked by sha256.\n"
                                       "Example: viaface assets fetch --sets ict-facekit");
  fetch->add_option("--assets", *dir, "Destination (default: $VIAFACE_ASSETS, else ~/.local/share/viaface/assets)");
  fetch->add_option("--sets", *sets, "Only these sets (comma-separated)")->delimiter(',');
  fetch->callback([dir, sets, &global] {
    const auto to = face::FindAssetsDir(*dir);
    face::FetchAssets(to, *sets);
    if (!global.quiet) PrintStatus(to);
  });
}

}  // namespace viaface::tools
