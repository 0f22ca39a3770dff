#include "viaface/face/blendshape_rig.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <chrono>
#include <cstdio>
#include <fstream>

#include "error_of.h"
#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/base/project_data.h"
#include "viaface/face/face_catalog.h"
#include "viaface/face/face_model.h"
#include "viaface/face/posture_set_import.h"

namespace viaface::face {
namespace {

void WriteText(const std::filesystem::path& path, const std::string& text) { std::ofstream(path) << text; }

using testing::ErrorOf;

// Position of a marker in posture k of a source (barycentric over its triangle).
Eigen::Vector3d MarkerIn(const face::FaceModelSource& source, const std::string& name, int k) {
  for (const auto& m : source.markers)
    if (m.name == name) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (int c = 0; c < 3; ++c) p += m.weights[c] * source.postures.block<3, 1>(3 * m.vertices[c], k);
      return p;
    }
  ADD_FAILURE() << "no marker " << name;
  return Eigen::Vector3d::Zero();
}

int PostureIndex(const face::FaceModelSource& source, const std::string& name) {
  for (std::size_t k = 0; k < source.posture_names.size(); ++k)
    if (source.posture_names[k] == name) return static_cast<int>(k);
  return -1;
}

TEST(BlendshapeRig, TargetFileIsParsedSortedAndScaled) {
  const auto dir = testing::ScratchDir("target");
  WriteText(dir / "smile.target",
            "# This is a target file\n#\n# basemesh hm08\n"
            "12 .003 0 -.018\n\n   3 +1 2 3\r\n7 -0.5 0.25 0\n");
  const face::BlendShape shape = face::ReadTargetFile(dir / "smile.target", 20, 100.0);
  EXPECT_EQ(shape.name, "smile");
  EXPECT_EQ(shape.vertices, (std::vector<int>{3, 7, 12}));
  ASSERT_EQ(shape.deltas_mm.cols(), 3);
  EXPECT_DOUBLE_EQ(shape.deltas_mm(0, 0), 100.0);
  EXPECT_DOUBLE_EQ(shape.deltas_mm(2, 1), 0.0);
  EXPECT_DOUBLE_EQ(shape.deltas_mm(0, 2), 0.3);
  EXPECT_DOUBLE_EQ(shape.deltas_mm(2, 2), -1.8);

  WriteText(dir / "empty.target", "");
  EXPECT_TRUE(face::ReadTargetFile(dir / "empty.target", 20, 1.0).vertices.empty());

  WriteText(dir / "bad.target", "# c\n1 0 0 0\n25 0 0 0\n");
  EXPECT_NE(ErrorOf([&] { face::ReadTargetFile(dir / "bad.target", 20, 1.0); })
                .find("bad.target: line 3: vertex 25 out of range"),
            std::string::npos);
  WriteText(dir / "short.target", "1 0 0\n");
  EXPECT_NE(ErrorOf([&] { face::ReadTargetFile(dir / "short.target", 20, 1.0); }).find("line 1: expected 3 numbers"),
            std::string::npos);
}

// A planted rig: a strip of 3 quads, two shapes, a recipe keeping two parts. Each posture
// must be exactly base + Σ w·delta on the kept vertices, renumbered in order.
TEST(BlendshapeRig, RecipeMixesShapesCutsPartsAndRemapsMarkers) {
  const auto dir = testing::ScratchDir("recipe");
  std::filesystem::create_directories(dir / "assets/rig/targets");
  WriteText(dir / "assets/rig/base.obj",
            "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\nv 3 1 0\n"
            "g body\nf 1 2 6 5\nf 2 3 7 6\ng helper-junk\nf 3 4 8 7\n");
  WriteText(dir / "assets/rig/targets/up.target", "5 0 1 0\n1 0 0.5 0\n");
  WriteText(dir / "assets/rig/targets/out.target", "0 0 0 1\n");
  std::string postures;
  for (const auto& name : face::kCanonicalPostureNames) {
    const std::string weights = name == "a" ? R"({"up": 1.0})" : name == "open" ? R"({"up": 2.0, "out": 0.5})" : "{}";
    postures += (postures.empty() ? "" : ", ") + ("\"" + name + "\": " + weights);
  }
  WriteText(dir / "recipe.json", R"({ "name": "strip", "rig": {"base": "rig/base.obj", "shapes": ["rig/none", "rig/targets"],
    "format": "target"}, "units_to_mm": 10, "markers": "markers.json", "postures": {)" + postures + R"(},
    "parts": [ {"name": "left", "material": "lips", "groups": ["body"], "polygons": [0, 0]},
               {"name": "rest", "material": "skin", "groups": ["body"], "min_y_mm": 0} ] })");
  WriteText(dir / "markers.json", R"({"markers": [ {"name": "M", "role": "face", "vertex": 5},
    {"name": "B", "role": "head", "triangle": [0, 1, 4], "weights": [0.5, 0.25, 0.25]} ]})");

  const face::PostureRecipe recipe = face::ReadPostureRecipe(dir / "recipe.json");
  face::RigFaceSummary summary;
  const face::FaceModelSource source = face::BuildRigFace(recipe, dir / "assets", &summary);
  EXPECT_EQ(summary.rig_vertices, 8);
  EXPECT_EQ(summary.kept_vertices, 6);  // vertices 3 and 7 belong only to the dropped group
  EXPECT_EQ(summary.shapes_loaded, 2);
  ASSERT_EQ(source.postures.rows(), 18);
  ASSERT_EQ(source.postures.cols(), 8);
  // Kept vertices 0 1 2 4 5 6 → 0..5; original vertex 5 is new vertex 4.
  EXPECT_DOUBLE_EQ(source.postures(3 * 4 + 1, 0), 20.0);          // a: 10 mm + 1·10 mm up
  EXPECT_DOUBLE_EQ(source.postures(3 * 1 + 1, 0), 5.0);           // a: vertex 1 moved 0.5·10 mm
  EXPECT_DOUBLE_EQ(source.postures(3 * 4 + 1, 5), 30.0);          // open: 10 + 2·10
  EXPECT_DOUBLE_EQ(source.postures(3 * 0 + 2, 5), 5.0);           // open: out 0.5·10 mm on vertex 0
  EXPECT_DOUBLE_EQ(source.postures(3 * 4 + 1, 6), 10.0);          // relaxed = base
  ASSERT_EQ(source.topology.parts.size(), 2u);
  EXPECT_EQ(source.topology.parts[0].name, "left");
  EXPECT_EQ(source.topology.materials[source.topology.parts[0].material].name, "lips");
  EXPECT_EQ(source.topology.parts[0].triangles, (std::vector<std::uint32_t>{0, 1, 4, 0, 4, 3}));
  EXPECT_EQ(source.topology.parts[1].triangles, (std::vector<std::uint32_t>{1, 2, 5, 1, 5, 4}));
  EXPECT_EQ(source.topology.vertex_count, 6);
  ASSERT_EQ(source.markers.size(), 2u);
  EXPECT_EQ(source.markers[0].vertices, (std::array<int, 3>{4, 4, 4}));
  EXPECT_EQ(source.markers[1].vertices, (std::array<int, 3>{0, 1, 3}));
  EXPECT_EQ(source.markers[1].role, corpus::MarkerRole::kHead);

  // A marker on a dropped vertex is refused with its name.
  WriteText(dir / "markers.json", R"({"markers": [ {"name": "LOST", "role": "face", "vertex": 7} ]})");
  EXPECT_NE(ErrorOf([&] { face::BuildRigFace(recipe, dir / "assets"); }).find("marker 'LOST': vertex 7 is not in any part"),
            std::string::npos);
  // A recipe missing a posture is refused.
  WriteText(dir / "bad.json", R"({"rig": {"base": "b.obj", "shapes": "s"}, "units_to_mm": 1, "markers": "m.json",
    "postures": {"a": {}}})");
  EXPECT_NE(ErrorOf([&] { face::ReadPostureRecipe(dir / "bad.json"); }).find("postures.i: missing"), std::string::npos);
}

// The recipe's extras on the planted strip: a part by outline and one by distance to a vertex,
// a blink, painted lips.
TEST(BlendshapeRig, OutlineAndNearVertexPartsBlinkAndLipTexture) {
  const auto dir = testing::ScratchDir("recipe-extras");
  std::filesystem::create_directories(dir / "assets/rig/targets");
  WriteText(dir / "assets/rig/base.obj",
            "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\nv 3 1 0\n"
            "f 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\n");
  WriteText(dir / "assets/rig/targets/up.target", "5 0 1 0\n");
  WriteText(dir / "assets/rig/targets/shut.target", "6 0 -0.5 0\n");
  std::string postures;
  for (const auto& name : face::kCanonicalPostureNames)
    postures += (postures.empty() ? "" : ", ") + ("\"" + name + "\": " + (name == "open" ? R"({"up": 1.0})" : "{}"));
  WriteText(dir / "recipe.json", R"({ "rig": {"base": "rig/base.obj", "shapes": "rig/targets", "format": "target"},
    "units_to_mm": 10, "markers": "markers.json", "postures": {)" + postures + R"(},
    "blink": {"shut": 1.0},
    "parts": [ {"name": "middle", "material": "lips", "inside_outline": [1, 2, 6, 5]},
               {"name": "near", "material": "teeth", "near_vertex": [3, 12]},
               {"name": "rest", "material": "face_skin"} ],
    "lip_texture": {"material": "face_skin", "outline": [0, 1, 5, 4], "softness_mm": 0.5} })");
  WriteText(dir / "markers.json", R"({"markers": [ {"name": "M", "role": "face", "vertex": 5} ]})");
  const face::FaceModelSource source = face::BuildRigFace(face::ReadPostureRecipe(dir / "recipe.json"), dir / "assets");
  // Parts in order of first use: polygon 0 is the rest; polygon 1 (centroid (15, 5) mm) lies
  // inside the outline through vertices 1 2 6 5 (10 … 20 mm); polygon 2 (centroid (25, 5)) within
  // 12 mm of vertex 3 at (30, 0).
  ASSERT_EQ(source.topology.parts.size(), 3u);
  EXPECT_EQ(source.topology.parts[0].name, "rest");
  EXPECT_EQ(source.topology.parts[1].name, "middle");
  EXPECT_EQ(source.topology.parts[1].triangles, (std::vector<std::uint32_t>{1, 2, 6, 1, 6, 5}));
  EXPECT_EQ(source.topology.parts[2].name, "near");
  EXPECT_EQ(source.topology.parts[2].triangles, (std::vector<std::uint32_t>{2, 3, 7, 2, 7, 6}));
  // The blink: vertex 6 down 5 mm, nothing else.
  ASSERT_EQ(source.blink_shape.size(), 24);
  EXPECT_DOUBLE_EQ(source.blink_shape(3 * 6 + 1), -5.0);
  EXPECT_DOUBLE_EQ(source.blink_shape.cwiseAbs().sum(), 5.0);
  // The lips texture on face_skin: lip colour inside the outline, white (1) at its border.
  const render::Material& skin = source.topology.materials[source.topology.parts[0].material];
  ASSERT_GE(skin.texture, 0);
  const render::Image& lips = source.topology.textures[skin.texture];
  const std::uint8_t* centre = lips.Pixel(lips.width / 2, lips.height / 2);
  const std::uint8_t* corner = lips.Pixel(0, 0);
  EXPECT_LT(int(centre[1]), 230);  // green is what the lips lack most
  EXPECT_EQ(int(corner[0]) + corner[1] + corner[2], 3 * 255);
  ASSERT_EQ(source.topology.uvs.cols(), 8);
  EXPECT_GT(source.topology.uvs(0, 1), source.topology.uvs(0, 0));  // x projected into u
}

TEST(PostureSetImport, DifferingTopologyNamesTheFileAndPlace) {
  const auto dir = testing::ScratchDir("posture-set");
  std::string postures;
  for (const auto& name : face::kCanonicalPostureNames) {
    const double y = name == "open" ? -2.0 : -1.0;
    WriteText(dir / (name + ".obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 " + std::to_string(y) + " 0\nusemtl M_Teeth\nf 1 2 3\nf 2 4 3\n");
    postures += (postures.empty() ? "" : ", ") + ("\"" + name + "\": \"" + name + ".obj\"");
  }
  WriteText(dir / "postures.json", R"({"name": "tiny", "units_to_mm": 10, "markers": "markers.json",
    "materials": {"M_Teeth": "teeth"}, "postures": {)" + postures + "}}");
  WriteText(dir / "markers.json", R"({"markers": [{"name": "LIP_UPPER", "vertex": 3}]})");
  const face::FaceModelSource source = face::ImportPostureSet(dir);
  EXPECT_EQ(source.name, "tiny");
  EXPECT_EQ(source.posture_names, face::kCanonicalPostureNames);
  EXPECT_DOUBLE_EQ(source.postures(3 * 3 + 1, 5), -20.0);
  EXPECT_DOUBLE_EQ(source.postures(3 * 3 + 1, 6), -10.0);
  EXPECT_EQ(source.topology.materials[source.topology.parts[0].material].name, "teeth");

  WriteText(dir / "o.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 3 4\n");
  EXPECT_NE(ErrorOf([&] { face::ImportPostureSet(dir); }).find("o.obj: polygon 1 corner 1: vertex 3 vs 2: topology differs from a.obj"),
            std::string::npos)
      << ErrorOf([&] { face::ImportPostureSet(dir); });
}

// Checks shared by both real faces: PCA rank, marker geometry, rigid head markers.
void CheckImportedFace(const face::FaceModelSource& source, const std::string& label) {
  ASSERT_EQ(source.postures.cols(), 8);
  ASSERT_EQ(source.markers.size(), 23u);
  ASSERT_EQ(source.topology.vertex_count * 3, source.postures.rows());

  // Singular values of the centred postures (eqs. 2–5): 7 non-zero, the 8th zero by centring.
  const Eigen::MatrixXd centred = source.postures.colwise() - source.postures.rowwise().mean();
  const Eigen::VectorXd sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(centred).singularValues();
  for (int c = 0; c < 7; ++c) EXPECT_GT(sigma(c), 1e-6 * sigma(0)) << label << " component " << c;
  EXPECT_LT(sigma(7), 1e-9 * sigma(0)) << label;
  const Eigen::VectorXd variance = sigma.array().square();
  const double share5 = variance.head(5).sum() / variance.sum();

  const face::FaceModel model = face::FaceModel::Build(source);
  EXPECT_EQ(model.component_count(), 7) << label;
  const Eigen::VectorXd explained = model.VarianceExplained();
  EXPECT_NEAR(explained.head(5).sum(), share5, 1e-9) << label;
  std::printf("[ %s ] variance share of the first 5 components: %.4f %% (per component:", label.c_str(), 100 * share5);
  for (int c = 0; c < explained.size(); ++c) std::printf(" %.3f", 100 * explained(c));
  std::printf(" %%)\n");
  ::testing::Test::RecordProperty(label + "_variance_first5_percent", std::to_string(100 * share5));

  const int relaxed = PostureIndex(source, "relaxed"), open = PostureIndex(source, "open");
  ASSERT_GE(relaxed, 0);
  ASSERT_GE(open, 0);
  for (const auto& m : source.markers) {
    const Eigen::Vector3d p = MarkerIn(source, m.name, relaxed);
    if (m.name.ends_with("_L")) { EXPECT_GT(p.x(), 5.0) << label << " " << m.name; }
    if (m.name.ends_with("_R")) { EXPECT_LT(p.x(), -5.0) << label << " " << m.name; }
    if (m.role != corpus::MarkerRole::kHead) continue;
    for (int k = 0; k < 8; ++k)
      EXPECT_LT((MarkerIn(source, m.name, k) - p).norm(), 1e-9) << label << " " << m.name << " posture " << k;
  }
  const auto y = [&](const char* name) { return MarkerIn(source, name, relaxed).y(); };
  EXPECT_GT(y("LIP_UPPER"), y("LIP_LOWER")) << label;
  EXPECT_GT(y("LIP_LOWER"), y("MENTOLABIAL")) << label;
  EXPECT_GT(y("MENTOLABIAL"), y("CHIN")) << label;
  EXPECT_GT(y("NASOLABIAL_L"), y("LIP_UPPER")) << label;
  EXPECT_GT(y("HEAD_FOREHEAD"), y("NASOLABIAL_L") + 50.0) << label;
  const double gap_relaxed = (MarkerIn(source, "LIP_UPPER", relaxed) - MarkerIn(source, "LIP_LOWER", relaxed)).norm();
  const double gap_open = (MarkerIn(source, "LIP_UPPER", open) - MarkerIn(source, "LIP_LOWER", open)).norm();
  std::printf("[ %s ] lip distance relaxed %.1f mm, open %.1f mm\n", label.c_str(), gap_relaxed, gap_open);
  EXPECT_GT(gap_open, gap_relaxed + 15.0) << label;
  EXPECT_GT(gap_open, 2.5 * gap_relaxed) << label;
  // The jaw markers ride on the mandible.
  EXPECT_GT((MarkerIn(source, "JAW_L", open) - MarkerIn(source, "JAW_L", relaxed)).norm(), 3.0) << label;
  EXPECT_GT((MarkerIn(source, "CHIN", open) - MarkerIn(source, "CHIN", relaxed)).norm(), 10.0) << label;
  // /u/ rounds: the mouth corners come closer together than at rest.
  const int u = PostureIndex(source, "u"), i = PostureIndex(source, "i");
  const auto width = [&](int k) {
    return (MarkerIn(source, "MOUTH_CORNER_L", k) - MarkerIn(source, "MOUTH_CORNER_R", k)).norm();
  };
  EXPECT_LT(width(u), width(relaxed) - 2.0) << label;
  EXPECT_GT(width(i), width(u) + 4.0) << label;
}

TEST(BlendshapeRigDataTest, MakeHumanRecipeGivesSevenComponentsAndPlausibleMarkers) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const auto start = std::chrono::steady_clock::now();
  face::RigFaceSummary summary;
  const face::FaceModelSource source =
      face::BuildRigFace(face::ReadPostureRecipe(base::ProjectDataDir() / "faces/makehuman/recipe.json"), assets, &summary);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("[ makehuman ] import %.2f s (load %.2f s), %d of %d vertices kept\n", seconds, summary.load_s,
              summary.kept_vertices, summary.rig_vertices);
  RecordProperty("makehuman_import_seconds", std::to_string(seconds));
  EXPECT_EQ(source.name, "makehuman");
  EXPECT_LT(summary.kept_vertices, 6000);
  std::vector<std::string> materials;
  for (const auto& part : source.topology.parts) materials.push_back(source.topology.materials[part.material].name);
  for (const char* wanted : {"skin", "iris", "eye_white", "teeth", "tongue", "eyelash"})
    EXPECT_NE(std::find(materials.begin(), materials.end(), wanted), materials.end()) << wanted;
  // Head and neck only: nothing below the shoulders.
  Eigen::VectorXd ys = source.postures.col(6)(Eigen::seqN(1, source.topology.vertex_count, 3));
  EXPECT_GE(ys.minCoeff(), 600.0 - 1e-9);
  CheckImportedFace(source, "makehuman");
}

TEST(BlendshapeRigDataTest, IctRecipeGivesSevenComponentsAndPlausibleMarkers) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const auto start = std::chrono::steady_clock::now();
  face::RigFaceSummary summary;
  const face::FaceModelSource source =
      face::BuildRigFace(face::ReadPostureRecipe(base::ProjectDataDir() / "faces/ict/recipe.json"), assets, &summary);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("[ ict ] import %.2f s (load %.2f s for %d shapes), %d vertices\n", seconds, summary.load_s,
              summary.shapes_loaded, summary.kept_vertices);
  RecordProperty("ict_import_seconds", std::to_string(seconds));
  EXPECT_EQ(summary.kept_vertices, 26719);
  std::vector<std::string> materials;
  for (const auto& part : source.topology.parts) materials.push_back(source.topology.materials[part.material].name);
  for (const char* wanted : {"skin", "face_skin", "mouth", "gums", "tongue", "teeth", "eye_white", "eye", "hidden"})
    EXPECT_NE(std::find(materials.begin(), materials.end(), wanted), materials.end()) << wanted;
  // The painted lips and eyes: their materials carry procedural textures, their vertices UVs.
  for (const auto& m : source.topology.materials)
    if (m.name == "face_skin" || m.name == "eye") {
      EXPECT_GE(m.texture, 0) << m.name;
    }
  EXPECT_EQ(source.topology.uvs.cols(), source.topology.vertex_count);
  EXPECT_EQ(source.blink_shape.size(), 3 * summary.kept_vertices);
  CheckImportedFace(source, "ict");
}

}  // namespace
}  // namespace viaface::face
