#include "viaface/face/obj_io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <fstream>

#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/face/posture_set_import.h"

namespace viaface::face {
namespace {

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

std::string ErrorOf(const std::filesystem::path& path) {
  try {
    face::ReadObj(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ObjIo, QuadsAndNgonsAreFanTriangulatedWithGroupsAndMaterialsKept) {
  const auto dir = testing::ScratchDir("obj-quads");
  WriteText(dir / "m.obj",
            "# a quad and a pentagon\n"
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nv 1.5 2 0\n"
            "g front\nusemtl M_Skin\nf 1 2 3 4\n"
            "g side\nusemtl M_Teeth\nf 2 5 6 7 3\n");
  const face::ObjMesh mesh = face::ReadObj(dir / "m.obj", {.scale_to_mm = 10.0});
  EXPECT_EQ(mesh.vertex_count(), 7);
  EXPECT_EQ(mesh.polygon_count(), 2);
  ASSERT_EQ(mesh.triangle_count(), 2 + 3);
  EXPECT_EQ(mesh.triangles, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3, 1, 4, 5, 1, 5, 6, 1, 6, 2}));
  EXPECT_EQ(mesh.triangle_polygon, (std::vector<int>{0, 0, 1, 1, 1}));
  EXPECT_EQ(mesh.groups, (std::vector<std::string>{"front", "side"}));
  EXPECT_EQ(mesh.materials, (std::vector<std::string>{"M_Skin", "M_Teeth"}));
  EXPECT_EQ(mesh.polygon_group, (std::vector<int>{0, 1}));
  EXPECT_EQ(mesh.polygon_material, (std::vector<int>{0, 1}));
  EXPECT_DOUBLE_EQ(mesh.positions(0, 6), 15.0);  // cm → mm
  EXPECT_DOUBLE_EQ(mesh.positions(1, 6), 20.0);
  EXPECT_EQ(mesh.uvs.size(), 0);

  const render::MeshTopology topology = face::TopologyFromObj(mesh, {{"M_Teeth", "teeth"}});
  ASSERT_EQ(topology.parts.size(), 2u);
  EXPECT_EQ(topology.materials[topology.parts[0].material].name, "skin");
  EXPECT_EQ(topology.materials[topology.parts[1].material].name, "teeth");
  EXPECT_EQ(topology.parts[1].triangles.size(), 9u);
}

TEST(ObjIo, WriteThenReadGivesAnIdenticalMesh) {
  const auto dir = testing::ScratchDir("obj-roundtrip");
  face::ObjMesh mesh;
  mesh.positions = Eigen::Matrix3Xd::Random(3, 9) * 123.456;
  mesh.positions(0, 0) = 1.0 / 3.0;  // needs all 17 digits
  mesh.uvs = Eigen::Matrix2Xf::Random(2, 9);
  const int g0 = mesh.GroupIndex("body"), g1 = mesh.GroupIndex("helper-tongue");
  const int m0 = mesh.MaterialIndex("skin");
  mesh.AddPolygon({0, 1, 2, 3}, g0, m0);
  mesh.AddPolygon({3, 4, 5}, g0, m0);
  mesh.AddPolygon({5, 6, 7, 8, 0}, g1, -1);
  face::WriteObj(dir / "out.obj", mesh);
  const face::ObjMesh back = face::ReadObj(dir / "out.obj");
  EXPECT_EQ(back.positions, mesh.positions);
  EXPECT_EQ(back.uvs, mesh.uvs);
  EXPECT_EQ(back.polygon_offsets, mesh.polygon_offsets);
  EXPECT_EQ(back.polygon_vertices, mesh.polygon_vertices);
  EXPECT_EQ(back.triangles, mesh.triangles);
  EXPECT_EQ(back.groups, mesh.groups);
  EXPECT_EQ(back.polygon_group, mesh.polygon_group);
  EXPECT_EQ(back.materials, mesh.materials);
  EXPECT_EQ(back.polygon_material[0], 0);
  EXPECT_EQ(back.polygon_material[2], 0);  // "no material" after one is set reads as the last one
  std::string why;
  EXPECT_TRUE(face::SameTopology(mesh, back, &why)) << why;
  // No temporary is left beside the output.
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
}

TEST(ObjIo, SlashedFaceTokensNegativeIndicesAndSeamUvsAreRead) {
  const auto dir = testing::ScratchDir("obj-tokens");
  WriteText(dir / "m.obj",
            "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nv 1 1 0\r\n"
            "vt 0 0\nvt 1 0\nvt 0 1\nvt 0.5 0.5\nvn 0 0 1\n"
            "f 1/1/1 2/2/1 3/3/1\n"
            "f -3//1 -1//1 -2//1\n"     // 2 4 3, no UVs
            "f 2/4 4/2 3/3\n");          // vertex 2 gets a second, different UV
  const face::ObjMesh mesh = face::ReadObj(dir / "m.obj");
  EXPECT_EQ(mesh.triangles, (std::vector<std::uint32_t>{0, 1, 2, 1, 3, 2, 1, 3, 2}));
  ASSERT_EQ(mesh.uvs.cols(), 4);
  EXPECT_FLOAT_EQ(mesh.uvs(0, 1), 1.0f);  // the first UV seen is kept
  EXPECT_EQ(mesh.uv_conflicts, 1);
  // Per corner, every UV is kept as the file gives it (-1: the corner names none).
  ASSERT_EQ(mesh.texcoords.cols(), 4);
  EXPECT_EQ(mesh.texcoords.col(3), Eigen::Vector2f(0.5f, 0.5f));
  EXPECT_EQ(mesh.polygon_texcoords, (std::vector<int>{0, 1, 2, -1, -1, -1, 3, 1, 2}));
}

TEST(ObjIoDataTest, MakeHumanBaseKeepsItsPerCornerUvs) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const face::ObjMesh mesh = face::ReadObj(assets / "makehuman" / "base.obj");
  EXPECT_EQ(mesh.vertex_count(), 19158);
  EXPECT_EQ(mesh.texcoords.cols(), 21334);
  ASSERT_EQ(mesh.polygon_texcoords.size(), mesh.polygon_vertices.size());
  EXPECT_EQ(mesh.polygon_vertices.size(), 73944u);
  // 2,262 vertices carry more than one UV (REPORT.md: UV seams); 30 corners have vt == v.
  std::vector<std::vector<int>> uvs_of(mesh.vertex_count());
  int same = 0;
  for (std::size_t c = 0; c < mesh.polygon_vertices.size(); ++c) {
    auto& list = uvs_of[mesh.polygon_vertices[c]];
    if (std::find(list.begin(), list.end(), mesh.polygon_texcoords[c]) == list.end()) list.push_back(mesh.polygon_texcoords[c]);
    same += mesh.polygon_vertices[c] == mesh.polygon_texcoords[c];
  }
  int seams = 0;
  for (const auto& list : uvs_of) seams += list.size() > 1;
  EXPECT_EQ(seams, 2262);
  EXPECT_EQ(same, 30);
}

TEST(ObjIo, ErrorsNameTheFileAndLine) {
  const auto dir = testing::ScratchDir("obj-errors");
  WriteText(dir / "bad_number.obj", "v 0 0 0\nv 1 x 0\n");
  EXPECT_NE(ErrorOf(dir / "bad_number.obj").find("bad_number.obj: line 2: expected a coordinate"), std::string::npos)
      << ErrorOf(dir / "bad_number.obj");
  WriteText(dir / "bad_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\nv 5 5 5\nf 1 2 9\n");
  EXPECT_NE(ErrorOf(dir / "bad_index.obj").find("line 7: vertex index 9 out of range (4 vertices)"), std::string::npos)
      << ErrorOf(dir / "bad_index.obj");
  WriteText(dir / "short_face.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n");
  EXPECT_NE(ErrorOf(dir / "short_face.obj").find("line 3: a face needs at least 3 vertices"), std::string::npos);
  EXPECT_NE(ErrorOf(dir / "missing.obj").find("missing.obj: no such file"), std::string::npos);
}

TEST(ObjIo, SameTopologyNamesTheFirstDifference) {
  face::ObjMesh a;
  a.positions.setZero(3, 5);
  a.AddPolygon({0, 1, 2}, -1, -1);
  a.AddPolygon({2, 3, 4}, -1, -1);
  face::ObjMesh b = a;
  b.polygon_vertices[4] = 1;
  std::string why;
  EXPECT_FALSE(face::SameTopology(a, b, &why));
  EXPECT_EQ(why, "polygon 1 corner 1: vertex 3 vs 1");
  b = a;
  b.positions.setZero(3, 6);
  EXPECT_FALSE(face::SameTopology(a, b, &why));
  EXPECT_EQ(why, "5 vs 6 vertices");
}

TEST(ObjIoDataTest, IctNeutralMeshReadsWithTheDocumentedCounts) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const auto start = std::chrono::steady_clock::now();
  const face::ObjMesh mesh = face::ReadObj(assets / "ict-facekit/generic_neutral_mesh.obj", {.scale_to_mm = 10.0});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("read_seconds", std::to_string(seconds));
  EXPECT_EQ(mesh.vertex_count(), 26719);
  EXPECT_EQ(mesh.polygon_count(), 26384);
  EXPECT_EQ(mesh.uvs.cols(), 26719);
  EXPECT_EQ(mesh.materials.size(), 12u);
}

}  // namespace
}  // namespace viaface::face
