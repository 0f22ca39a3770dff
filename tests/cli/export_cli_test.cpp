// End-to-end: `viaface export` writes a .glb (read back through tinygltf: frames, targets,
// channels), the audio beside it, and the Khronos validator (when node and gltf-validator are
// installed) finds no error in it; bad input is refused with one line and nothing written.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "cli_fixture.h"
#include "run_viaface.h"
#include "test_assets.h"
#include "viaface/base/project_data.h"
#include "viaface/render/gltf_writer.h"

namespace fs = std::filesystem;

namespace {

using viaface::testing::Quote;
using viaface::testing::RunViaface;
using viaface::testing::RunViafaceOrThrow;

// 2.1 s of the built-in face's postures at 60 fps, and a silent 2 s WAV.
std::unique_ptr<viaface::testing::CliFixture> NewFixture() {
  return std::make_unique<viaface::testing::CliFixture>("export-cli", [](const fs::path& folder) {
    RunViafaceOrThrow("face pose --face builtin --sequence relaxed:0.5,open:0.6,relaxed:0.6,a:0.4 -o " +
                      Quote(folder / "posed.csv"));
  });
}

TEST(MakeFixtures, ExportCliMarkers) {
  const auto made = NewFixture();
  EXPECT_TRUE(fs::is_regular_file(made->FixtureDir() / "posed.csv"));
}

class ExportCliTest : public viaface::testing::CliSuite<NewFixture> {
 protected:
  static fs::path Markers() { return Fixture().FixtureDir() / "posed.csv"; }
  /// A 16 kHz mono 16-bit WAV of silence (its bytes are what must arrive beside the glb).
  static fs::path Wav(const fs::path& path) {
    std::ofstream out(path, std::ios::binary);
    auto u32 = [&](std::uint32_t v) { out.write(reinterpret_cast<const char*>(&v), 4); };
    auto u16 = [&](std::uint16_t v) { out.write(reinterpret_cast<const char*>(&v), 2); };
    const std::uint32_t samples = 32000;
    out << "RIFF";
    u32(36 + 2 * samples);
    out << "WAVEfmt ";
    u32(16), u16(1), u16(1), u32(16000), u32(32000), u16(2), u16(16);
    out << "data";
    u32(2 * samples);
    for (std::uint32_t i = 0; i < samples; ++i) u16(static_cast<std::uint16_t>(i % 7));
    return path;
  }
  static std::string Bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
};

TEST_F(ExportCliTest, AGlbOfTheMarkersHoldsTheirFramesTargetsAndHeadChannelsWithTheAudioBeside) {
  const fs::path glb = Dir() / "take.glb";
  const fs::path wav = Wav(Dir() / "input.wav");
  const auto run = RunViaface("export --face builtin --markers " + Quote(Markers()) + " --audio " + Quote(wav) +
                              " --fps 30 -o " + Quote(glb));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const viaface::render::GltfSummary summary = viaface::render::ReadGlbSummary(glb);
  EXPECT_EQ(summary.target_count, 8);  // 7 components + blink
  EXPECT_EQ(summary.target_names.front(), "pc1");
  EXPECT_NEAR(summary.animation_duration_s, 2.1, 1.0 / 30);  // 2.1 s of postures
  EXPECT_EQ(summary.animation_keys, 63 + 1);                 // 63 frames at 30 fps and the hold key
  EXPECT_EQ(summary.channels, (std::vector<std::string>{"head.weights", "head.rotation", "head.translation"}));
  EXPECT_EQ(summary.extras.at("audio"), "take.wav");
  ASSERT_TRUE(fs::is_regular_file(Dir() / "take.wav"));
  EXPECT_EQ(Bytes(Dir() / "take.wav"), Bytes(wav));

  // pca-split: each component as pcK+ and pcK-, every weight in [0, 1] (for Blender).
  const fs::path split = Dir() / "split.glb";
  const auto split_run = RunViaface("export --face builtin --markers " + Quote(Markers()) + " --morphs pca-split -o " +
                                    Quote(split));
  ASSERT_EQ(split_run.exit_code, 0) << split_run.output;
  const viaface::render::GltfSummary halves = viaface::render::ReadGlbSummary(split);
  EXPECT_EQ(halves.target_count, 15);
  EXPECT_EQ(halves.target_names[0], "pc1+");
  EXPECT_EQ(halves.target_names[1], "pc1-");
  EXPECT_GE(halves.weights.minCoeff(), 0.0f);
  EXPECT_LE(halves.weights.maxCoeff(), 1.0f + 1e-6f);
  EXPECT_EQ(halves.extras.at("morphs"), "pca-split");
}

TEST_F(ExportCliTest, TheKhronosValidatorFindsNoErrorInTheGlb) {
  // gltf-validator from npm: the build tree's web/node_modules (web/CMakeLists.txt), or the
  // node_modules folder VIAFACE_NODE_MODULES names. Skipped without them, but not in CI.
  fs::path modules = fs::path(VIAFACE_BINARY).parent_path().parent_path() / "web" / "node_modules";
  if (const char* dir = std::getenv("VIAFACE_NODE_MODULES"); dir != nullptr && *dir != '\0') modules = dir;
  const bool required = viaface::testing::AssetsRequired();
  if (std::system("command -v node >/dev/null 2>&1") != 0) {
    if (required) FAIL() << "node is not installed (VIAFACE_REQUIRE_ASSETS is set)";
    GTEST_SKIP() << "node not installed";
  }
  if (!fs::is_directory(modules / "gltf-validator")) {
    if (required) FAIL() << "no gltf-validator in " << modules << " (VIAFACE_REQUIRE_ASSETS is set)";
    GTEST_SKIP() << "no gltf-validator in " << modules;
  }
  const fs::path glb = Dir() / "valid.glb";
  const auto run = RunViaface("export --face builtin --markers " + Quote(Markers()) + " -o " + Quote(glb));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const fs::path script = Dir() / "validate.js";
  std::ofstream(script) << "const v = require(" << Quote(modules / "gltf-validator") << ");\n"
                        << "const bytes = new Uint8Array(require('fs').readFileSync(process.argv[2]));\n"
                        << "v.validateBytes(bytes).then(r => { console.log(JSON.stringify(r.issues));\n"
                        << "  process.exit(r.issues.numErrors === 0 ? 0 : 1); }, e => { console.log(e); process.exit(2); });\n";
  const fs::path report = Dir() / "report.json";
  const int status = std::system(("node " + Quote(script) + " " + Quote(glb) + " > " + Quote(report)).c_str());
  EXPECT_EQ(status, 0) << Bytes(report);
}

TEST_F(ExportCliTest, BadInputIsOneLineAndWritesNothing) {
  const fs::path glb = Dir() / "bad.glb";
  auto refused = [&](const std::string& args, int code, const std::string& says) {
    const auto run = RunViaface("export " + args);
    EXPECT_EQ(run.exit_code, code) << args << "\n" << run.output;
    EXPECT_NE(run.output.find(says), std::string::npos) << run.output;
    EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
    EXPECT_FALSE(fs::exists(glb)) << args;
    EXPECT_FALSE(fs::exists(Dir() / "bad.wav")) << args;
  };
  refused("--face builtin --markers " + Quote(Markers()) + " -o " + Quote(Dir() / "bad.mp4"), 2, "must end in .glb");
  refused("--face nosuch --markers " + Quote(Markers()) + " -o " + Quote(glb), 1, "nosuch");
  std::ofstream(Dir() / "garbage.csv") << "garbage\n";
  refused("--face builtin --markers " + Quote(Dir() / "garbage.csv") + " -o " + Quote(glb), 1, "garbage.csv");
  refused("--face builtin --markers " + Quote(Markers()) + " --morphs arkit --arkit-rig blender -o " + Quote(glb), 2,
          "expected makehuman or ict");
  refused("--face builtin --markers " + Quote(Markers()) + " --morphs blend -o " + Quote(glb), 2,
          "pca, pca-split or arkit");
  // A missing audio file is refused before anything is written.
  refused("--face builtin --markers " + Quote(Markers()) + " --audio " + Quote(Dir() / "none.wav") + " -o " +
              Quote(glb),
          1, "none.wav");
}

}  // namespace
