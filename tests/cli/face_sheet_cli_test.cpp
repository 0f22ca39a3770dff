// End-to-end: viaface face sheet, checked on the PNG a user gets: its size, its cells, the order
// printed, and what a bad face name does.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "run_viaface.h"
#include "test_assets.h"
#include "viaface/face/builtin_head.h"
#include "viaface/render/camera.h"
#include "viaface/render/png_io.h"
#include "viaface/synth/framing.h"

namespace fs = std::filesystem;

namespace {

using viaface::testing::Quote;
using viaface::testing::RunViaface;

constexpr int kCellWidth = 160, kCellHeight = 120;

// Mean absolute difference (0..1) of two cells of the sheet inside a box of cell coordinates.
double CellDifference(const viaface::render::Image& sheet, int a, int b, const Eigen::AlignedBox2f& box) {
  double sum = 0;
  int n = 0;
  for (int y = std::max(0, int(box.min().y())); y < std::min(kCellHeight, int(box.max().y())); ++y)
    for (int x = std::max(0, int(box.min().x())); x < std::min(kCellWidth, int(box.max().x())); ++x, ++n) {
      const auto* pa = sheet.Pixel((a % 3) * kCellWidth + x, (a / 3) * kCellHeight + y);
      const auto* pb = sheet.Pixel((b % 3) * kCellWidth + x, (b / 3) * kCellHeight + y);
      for (int c = 0; c < 3; ++c) sum += std::abs(int(pa[c]) - int(pb[c])) / 255.0;
    }
  return n ? sum / (3 * n) : 0.0;
}

/// The largest difference of one pixel (mean over its channels, 0..1) between cells a and b within box.
double LargestPixelDifference(const viaface::render::Image& sheet, int a, int b, const Eigen::AlignedBox2f& box) {
  double most = 0;
  for (int y = std::max(0, int(box.min().y())); y < std::min(kCellHeight, int(box.max().y())); ++y)
    for (int x = std::max(0, int(box.min().x())); x < std::min(kCellWidth, int(box.max().x())); ++x) {
      const auto* pa = sheet.Pixel((a % 3) * kCellWidth + x, (a / 3) * kCellHeight + y);
      const auto* pb = sheet.Pixel((b % 3) * kCellWidth + x, (b / 3) * kCellHeight + y);
      double d = 0;
      for (int c = 0; c < 3; ++c) d += std::abs(int(pa[c]) - int(pb[c])) / (3 * 255.0);
      most = std::max(most, d);
    }
  return most;
}

TEST(FaceSheetCliTest, BuiltinGivesAThreeByThreeGridOfItsPosturesAndABlink) {
  const fs::path dir = viaface::testing::ScratchDir("face-sheet");
  const fs::path png = dir / "sheet.png";
  const auto run = RunViaface("face sheet builtin --size " + std::to_string(kCellWidth) + "x" +
                              std::to_string(kCellHeight) + " -o " + Quote(png));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto sheet = viaface::render::ReadPng(png);
  EXPECT_EQ(sheet.width, 3 * kCellWidth);
  EXPECT_EQ(sheet.height, 3 * kCellHeight);
  // The order on stdout: the postures in the model's order, then the blink.
  const char* order[] = {"a", "i", "u", "e", "o", "open", "relaxed", "clenched", "blink"};
  std::size_t at = 0;
  for (int k = 0; k < 9; ++k) {
    const std::string line = "cell " + std::to_string(k + 1) + " (row " + std::to_string(k / 3 + 1) + ", column " +
                             std::to_string(k % 3 + 1) + "): " + order[k];
    const std::size_t found = run.output.find(line, at);
    ASSERT_NE(found, std::string::npos) << line << "\n" << run.output;
    at = found + line.size();
  }
  // The built-in face closes its lids in the blink cell.
  EXPECT_NE(run.output.find("blink (relaxed, lids closed)"), std::string::npos) << run.output;

  // Every posture cell differs from every other one in the mouth region.
  const auto model = viaface::face::FaceModel::Build(viaface::face::MakeBuiltinHeadSource());
  viaface::render::RenderOptions cell;
  cell.width = kCellWidth;
  cell.height = kCellHeight;
  const auto framed = viaface::synth::FrameFace(model, viaface::synth::Framing::kHead, cell);
  const auto l = viaface::synth::FindFaceLandmarks(model);
  const Eigen::Vector3f mouth = viaface::render::ProjectToPixel(
      framed.camera, (0.5 * (l.lip_left + l.lip_right)).cast<float>(), kCellWidth, kCellHeight);
  const Eigen::AlignedBox2f mouth_box(mouth.head<2>() - Eigen::Vector2f(14, 10), mouth.head<2>() + Eigen::Vector2f(14, 10));
  for (int a = 0; a < 8; ++a)
    for (int b = a + 1; b < 8; ++b)
      EXPECT_GT(CellDifference(sheet, a, b, mouth_box), 0.005) << order[a] << " and " << order[b] << " look alike";
  EXPECT_GT(CellDifference(sheet, 5, 6, mouth_box), 0.05) << "the open mouth looks like the relaxed one";
  // The blink cell is the relaxed face with the lids closed: pixels change above the nose (the
  // eyes), none in the mouth region.
  const Eigen::AlignedBox2f upper_half(Eigen::Vector2f(0, 0), Eigen::Vector2f(kCellWidth, mouth.y() - 25));
  EXPECT_GT(LargestPixelDifference(sheet, 6, 8, upper_half), 0.25) << "the blink cell's eyes look open";
  EXPECT_LT(CellDifference(sheet, 6, 8, mouth_box), 0.002) << "the blink moved the mouth";
  fs::remove_all(dir);
}

TEST(FaceSheetCliTest, ABadFaceNameIsRefusedWithOneLineAndNoFile) {
  const fs::path dir = viaface::testing::ScratchDir("face-sheet-bad");
  const auto run = RunViaface("face sheet no-such-face -o " + Quote(dir / "sheet.png"));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("viaface: error:"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("no-such-face"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir / "sheet.png"));
  EXPECT_EQ(RunViaface("face sheet builtin --framing torso -o " + Quote(dir / "sheet.png")).exit_code, 2);
  EXPECT_EQ(RunViaface("face sheet builtin").exit_code, 2) << "no -o";
  const auto help = RunViaface("face sheet --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("Example: viaface face sheet"), std::string::npos) << help.output;
  fs::remove_all(dir);
}

}  // namespace
