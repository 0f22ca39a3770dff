#include "viaface/face/mhclo.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/face/mhmat.h"

namespace viaface::face {
namespace {

namespace fs = std::filesystem;

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

/// A 6-vertex base mesh in a row along x (vertex i at (i, 2i, −i)) for the fitting sums.
Eigen::Matrix3Xd LineBase() {
  Eigen::Matrix3Xd base(3, 6);
  for (int i = 0; i < 6; ++i) base.col(i) << i, 2.0 * i, -1.0 * i;
  return base;
}

constexpr const char* kTriangleObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";

class MhcloTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = viaface::testing::ScratchDir("mhclo"); }
  void TearDown() override { fs::remove_all(dir_); }

  /// InputError whose message names the file and holds `fragment`.
  void ExpectFails(const std::string& mhclo, const std::string& fragment, int base_count = 6) {
    WriteText(dir_ / "bad.mhclo", mhclo);
    try {
      ReadMhclo(dir_ / "bad.mhclo", base_count);
      ADD_FAILURE() << "expected InputError containing '" << fragment << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find((dir_ / "bad.mhclo").string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }

  fs::path dir_;
};

TEST_F(MhcloTest, HeaderVertsAndScalesAreReadAndFittedAsMakeHumanDoes) {
  WriteText(dir_ / "tri.obj", kTriangleObj);
  WriteText(dir_ / "tri.mhclo",
            "# This is a clothes file for MakeHuman\n"
            "#\n"
            "uuid 1234-abcd\n"
            "basemesh hm08\n"
            "name Two Words\n"
            "tag MakeHuman™\n"
            "tag Short\n"
            "obj_file ../elsewhere/tri.obj\n"
            "material ../materials/tri.mhmat\n"
            "x_scale 1 3 1.0\n"
            "y_scale 0 5 5.0\n"
            "z_depth 5\n"
            "verts 0\n"
            "4\n"
            "0 1 2 0.5 0.25 0.25 0.1 0.2 0.3\n"
            "\n"
            "3 4 5 0.2 0.3 0.5\n");
  const MhcloProxy p = ReadMhclo(dir_ / "tri.mhclo", 6);
  EXPECT_EQ(p.uuid, "1234-abcd");
  EXPECT_EQ(p.basemesh, "hm08");
  EXPECT_EQ(p.name, "Two Words");
  EXPECT_EQ(p.tags, (std::vector<std::string>{"MakeHuman™", "Short"}));
  EXPECT_EQ(p.obj_file, dir_ / "tri.obj");  // by file name, in the .mhclo's folder
  EXPECT_EQ(p.material, dir_ / "tri.mhmat");
  EXPECT_EQ(p.z_depth, 5);
  EXPECT_EQ(p.verts_line, 13);
  ASSERT_EQ(p.vertex_count(), 3);
  EXPECT_EQ(p.refs[0], (std::array<int, 3>{4, 4, 4}));
  EXPECT_EQ(p.weights[0], (std::array<double, 3>{1.0, 0.0, 0.0}));
  EXPECT_EQ(p.offsets.col(2), Eigen::Vector3d::Zero());  // 6 fields: no offset

  // S: x = |x1 − x3| / 1 = 2, y = |y0 − y5| / 5 = 2, z: no line → 1; in mm with 10 mm per unit.
  const Eigen::Matrix3Xd base = LineBase();
  const Eigen::Vector3d s = MhcloScaleOn(p, base);
  EXPECT_EQ(s, Eigen::Vector3d(2.0, 2.0, 1.0));
  EXPECT_EQ(MhcloScaleOn(p, 10.0 * base, 10.0), s);
  const Eigen::Matrix3Xd fitted = FitMhclo(p, base, s);
  EXPECT_LT((fitted.col(0) - base.col(4)).norm(), 1e-12);
  const Eigen::Vector3d expected1 = 0.5 * base.col(0) + 0.25 * base.col(1) + 0.25 * base.col(2) + Eigen::Vector3d(0.2, 0.4, 0.3);
  EXPECT_LT((fitted.col(1) - expected1).norm(), 1e-12);
  // Base in mm, offsets in file units: the offset scales with units_to_mm.
  const Eigen::Matrix3Xd fitted_mm = FitMhclo(p, 10.0 * base, s, 10.0);
  EXPECT_LT((fitted_mm - 10.0 * fitted).norm(), 1e-9);

  const ObjMesh mesh = ReadMhcloMesh(p);
  EXPECT_EQ(mesh.vertex_count(), 3);
  EXPECT_EQ(mesh.polygon_texcoords, (std::vector<int>{0, 1, 2}));
}

TEST_F(MhcloTest, DeleteVertsReadsRangesAcrossLines) {
  WriteText(dir_ / "tri.obj", kTriangleObj);
  WriteText(dir_ / "d.mhclo", "obj_file tri.obj\ndelete_verts\n1 - 3 5\n0\nverts 0\n1\n2\n3\n");
  const MhcloProxy p = ReadMhclo(dir_ / "d.mhclo", 6);
  EXPECT_EQ(p.delete_verts, (std::vector<int>{0, 1, 2, 3, 5}));
  EXPECT_EQ(p.vertex_count(), 3);
}

TEST_F(MhcloTest, ErrorsNameTheFileAndTheLine) {
  ExpectFails("obj_file tri.obj\nverts 0\n1\n20000\n", "line 4: vertex 20000 out of range (6 vertices)");
  ExpectFails("obj_file tri.obj\nverts 0\n1 2 3 0.5 0.5\n", "line 3: expected 1, 6 or 9 fields, got 5");
  ExpectFails("obj_file tri.obj\nverts 0\n1 2 3 0.5 0.5 x 0 0 0\n", "line 3: expected a weight, got 'x'");
  ExpectFails("name no mesh\nverts 0\n1\n", "has no obj_file line");
  ExpectFails("obj_file tri.obj\nx_scale 1 2\nverts 0\n1\n", "line 2: x_scale needs 3 fields");
  ExpectFails("obj_file tri.obj\nshear_x 1 2 3 4\nverts 0\n1\n", "line 2: 'shear_x' is not supported");
  ExpectFails("obj_file tri.obj\n", "has no verts section");
  ExpectFails("obj_file tri.obj\ndelete_verts\n4 - 2\nverts 0\n1\n", "line 3: range 4 - 2 runs backwards");
}

TEST_F(MhcloTest, VertLinesMustMatchTheObjVertexCount) {
  WriteText(dir_ / "tri.obj", kTriangleObj);
  WriteText(dir_ / "short.mhclo", "obj_file tri.obj\nverts 0\n1\n2\n");
  const MhcloProxy p = ReadMhclo(dir_ / "short.mhclo", 6);
  try {
    ReadMhcloMesh(p);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("short.mhclo: line 2: the verts section has 2 lines, but tri.obj has 3 vertices"),
              std::string::npos)
        << e.what();
  }
  WriteText(dir_ / "gone.mhclo", "obj_file missing.obj\nverts 0\n1\n");
  EXPECT_THROW(ReadMhcloMesh(ReadMhclo(dir_ / "gone.mhclo", 6)), InputError);
}

TEST_F(MhcloTest, MhmatKeysAreReadAndTheTextureIsFoundByFileName) {
  WriteText(dir_ / "m.mhmat",
            "# comment\n"
            "name eyebrow001\n"
            "// Color shading attributes\n"
            "diffuseColor  0.5 0.25 1\n"
            "specularColor 0.1 0.2 0.3\n"
            "shininess 0.8\n"
            "transparent True\n"
            "alphaToCoverage true\n"
            "backfaceCull False\n"
            "diffuseTexture ../textures/brow.png\n"
            "shader data/shaders/glsl/phong\n"
            "shaderConfig diffuse true\n");
  const MhMaterial m = ReadMhmat(dir_ / "m.mhmat");
  EXPECT_EQ(m.name, "eyebrow001");
  EXPECT_EQ(m.diffuse_color, Eigen::Vector3f(0.5f, 0.25f, 1.0f));
  EXPECT_EQ(m.specular_color, Eigen::Vector3f(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(m.shininess, 0.8f);
  EXPECT_TRUE(m.transparent);
  EXPECT_TRUE(m.alpha_to_coverage);
  EXPECT_FALSE(m.backface_cull);
  EXPECT_EQ(m.diffuse_texture, dir_ / "brow.png");

  WriteText(dir_ / "bad.mhmat", "name x\ntransparent maybe\n");
  try {
    ReadMhmat(dir_ / "bad.mhmat");
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.mhmat: line 2: expected True or False, got 'maybe'"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ReadMhmat(dir_ / "none.mhmat"), InputError);
}

TEST(MhcloDataTest, KitProxiesFitOntoTheirHelpersWithTheReportedScales) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const ObjMesh base = ReadObj(assets / "makehuman" / "base.obj");
  const fs::path kit = assets / "makehuman-kit";
  // S on the unmodified base (REPORT.md §3).
  const MhcloProxy eyes = ReadMhclo(kit / "eyes" / "high-poly.mhclo", base.vertex_count());
  EXPECT_LT((MhcloScaleOn(eyes, base.positions) - Eigen::Vector3d(0.8979, 0.8561, 0.8432)).norm(), 2e-4);
  const MhcloProxy teeth = ReadMhclo(kit / "teeth" / "teeth_base" / "teeth_base.mhclo", base.vertex_count());
  EXPECT_LT((MhcloScaleOn(teeth, base.positions) - Eigen::Vector3d(1.1879, 1.1884, 1.1881)).norm(), 2e-4);
  EXPECT_EQ(teeth.material, kit / "teeth" / "teeth_base" / "teeth.mhmat");
  // The fitted eyes land on the helper eyes (bbox within 0.1 dm), not at the raw y ≈ 15.6.
  const Eigen::Matrix3Xd fitted = FitMhclo(eyes, base.positions, MhcloScaleOn(eyes, base.positions));
  EXPECT_NEAR(fitted.row(1).minCoeff(), 7.136, 0.01);
  EXPECT_NEAR(fitted.row(1).maxCoeff(), 7.432, 0.01);
  EXPECT_EQ(ReadMhcloMesh(eyes).vertex_count(), 1064);
  const MhcloProxy lashes = ReadMhclo(kit / "eyelashes" / "eyelashes01" / "eyelashes01.mhclo", base.vertex_count());
  EXPECT_EQ(lashes.z_depth, 5);
  EXPECT_EQ(lashes.refs.front(), (std::array<int, 3>{14742, 14742, 14742}));
}

}  // namespace
}  // namespace viaface::face
