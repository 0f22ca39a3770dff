// Faces imported as a blendshape rig (a base mesh plus named sparse shape deltas) and a
// posture recipe that mixes the shapes into the paper's key postures:
// posture_k = base + Σ_s w_ks · delta_s, then cut down to the parts the recipe keeps.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "viaface/face/face_model.h"
#include "viaface/face/obj_io.h"

namespace viaface::face {

/// One shape of a rig as a sparse delta from the base mesh.
struct BlendShape {
  std::string name;
  std::vector<int> vertices;   // S moved vertices, increasing
  Eigen::Matrix3Xd deltas_mm;  // 3 × S
};

/// Reads a MakeHuman / TalkingHead `.target` file: one `index dx dy dz` line per moved vertex,
/// `#` comments, deltas in the base mesh's units (scaled by units_to_mm). An empty file is a
/// valid zero shape. Throws InputError naming the file and line (bad number, index ≥ vertex_count).
BlendShape ReadTargetFile(const std::filesystem::path& path, int vertex_count, double units_to_mm);

/// The delta shape − neutral of two meshes of one topology (ICT-FaceKit expression OBJs),
/// keeping vertices that move more than tolerance_mm. Throws InputError when the topologies differ.
BlendShape BlendShapeFromMeshes(const std::string& name, const ObjMesh& neutral, const ObjMesh& shape,
                                const std::filesystem::path& shape_file, double tolerance_mm = 0.0);

struct BlendshapeRig {
  ObjMesh base;                    // positions in mm
  std::vector<BlendShape> shapes;

  /// The shape named `name`, or nullptr.
  const BlendShape* Find(const std::string& name) const;
  /// base + Σ weight · delta over the named shapes: 3 × N, in mm. Aborts on an unknown name
  /// (recipes are validated against the rig before this is called).
  Eigen::Matrix3Xd Apply(const std::map<std::string, double>& weights) const;
};

/// Which polygons of the rig a face keeps, and with which material. A polygon belongs to the
/// first part all of whose given conditions it meets; polygons of no part are dropped.
struct RecipePart {
  std::string name;
  std::string material = "skin";           // a render material name (StandardMaterial)
  std::vector<std::string> groups;         // OBJ `g` names (empty: any)
  std::vector<std::string> obj_materials;  // OBJ `usemtl` names (empty: any)
  int first_polygon = 0;                   // inclusive polygon range of the base OBJ
  int last_polygon = std::numeric_limits<int>::max();
  double min_y_mm = -std::numeric_limits<double>::infinity();  // every corner at or above this height
  double min_z_mm = -std::numeric_limits<double>::infinity();  // polygon centroid at or in front of this depth
  /// Base-mesh vertices of a closed outline (e.g. the outer lip contour of the 68 Multi-PIE
  /// landmarks); when given, the polygon's centroid seen from the front (x, y of the base mesh)
  /// must lie inside it. Empty: no condition.
  std::vector<int> inside_outline;
  /// "near_vertex": [v, r]: the polygon's centroid lies within r mm of base-mesh vertex v (e.g.
  /// the iris around the front pole of an eyeball). v < 0: no condition.
  int near_vertex = -1;
  double near_mm = 0.0;
};

/// Untextured eyeballs made to show an iris: a procedural iris texture (pupil, iris, limbal
/// ring, sclera) mapped onto each ball by projecting its vertices along the ball's axis (its
/// centre, a least-squares sphere, to its front pole). Per-vertex UVs interpolate, so the iris
/// and the pupil stay round on a coarse mesh, where classifying polygons would leave them jagged.
struct EyeTextureSpec {
  std::string material = "eye";  // the parts' material that gets the texture
  double iris_mm = 6.0, pupil_mm = 1.8;  // radii in the plane of the pole
  Eigen::Vector3f iris_colour{0.36f, 0.22f, 0.12f};  // sRGB in [0, 1], the iris's mid-tone
  struct Eye {
    int pole = -1;                   // base-mesh vertex at the front pole
    int first_polygon = 0, last_polygon = -1;  // the ball's polygons (inclusive)
  };
  std::vector<Eye> eyes;
};

/// Lips painted on an untextured face: the face's own material gets a small texture, white but
/// for the lip colour inside a closed outline of base-mesh vertices (the outer lip contour),
/// with an edge softened over softness_mm, mapped by projecting the material's vertices onto
/// the front (x, y) plane. Colouring whole polygons instead leaves the vermilion border jagged.
struct LipTextureSpec {
  std::string material;                     // empty: none
  std::vector<int> outline;                 // base-mesh vertices, in order round the lips
  Eigen::Vector3f colour{0.62f, 0.30f, 0.28f};  // linear RGB of the lips (the "lips" material's)
  double softness_mm = 0.8;
};

/// A dark mouth cavity for a rig face: the vertices of the listed materials (mouth socket, gums,
/// tongue, teeth) get baked occlusion floor + (1 − floor) exp(−depth / depth_mm), depth being how
/// far behind the lip line (the mean z of `lip_line`, base-mesh vertices) they lie in the base
/// mesh; every other vertex stays at 1. A cheap stand-in for ray-traced ambient occlusion that
/// matches what light does in a mouth: the deeper, the less of the lights reaches in.
struct MouthOcclusionSpec {
  std::vector<std::string> materials;       // empty: none
  std::vector<int> lip_line;                // base-mesh vertices of the lips' front
  double floor = 0.15;                      // occlusion deep inside
  double depth_mm = 10.0;                   // e-folding depth behind the lip line
};

/// The baked occlusion of a point behind the lip line: floor + (1 − floor) exp(−depth / depth_mm)
/// for a point lying (z_lip − z) mm behind it (points in front count as on it). Shared by the rig
/// faces' MouthOcclusionSpec and the person face's mouth.
inline float OcclusionBehindLips(double z_lip, double z, double floor, double depth_mm) {
  const double depth = z_lip > z ? z_lip - z : 0.0;
  return static_cast<float>(floor + (1.0 - floor) * std::exp(-depth / depth_mm));
}

/// A recipe file (JSON; '_' keys are comments):
/// { "name": "ict",
///   "rig": { "base": "ict-facekit/generic_neutral_mesh.obj", "shapes": "ict-facekit", "format": "obj" },
///   "units_to_mm": 10, "shape_tolerance_mm": 0.01,
///   "markers": "markers.json",
///   "postures": { "a": {"jawOpen": 0.5}, ..., "relaxed": {} },
///   "parts": [ {"name": "teeth", "material": "teeth", "polygons": [17006, 21495]},
///              {"name": "lips", "material": "lips", "inside_outline": [5708, 5695, …]}, ... ],
///   "blink": { "eyeBlinkLeft": 1, "eyeBlinkRight": 1 } }   (optional)
/// "format" is "obj" (shape = <shapes>/<name>.obj, full mesh) or "target" (shape =
/// <dir>/<name>.target for the first dir of "shapes" (a string or a list) that has it).
/// Rig paths are relative to the assets folder, "markers" to the recipe's folder.
struct PostureRecipe {
  std::filesystem::path file;                 // the recipe's own path (for messages and hashing)
  std::string name;
  std::filesystem::path rig_base;             // relative to the assets folder
  std::vector<std::filesystem::path> shape_dirs;
  std::string shape_format = "obj";           // "obj" | "target"
  double shape_tolerance_mm = 0.0;            // "obj" shapes: per-vertex moves up to this are scan noise, dropped
  double units_to_mm = 1.0;
  std::filesystem::path markers;              // absolute (resolved against the recipe's folder)
  std::vector<std::string> posture_names;     // canonical order
  std::vector<std::map<std::string, double>> posture_weights;  // K: shape name → weight
  std::vector<RecipePart> parts;              // empty: keep every polygon, material "skin"
  std::string units_note;
  /// "blink": shape name → weight, the lids closed (FaceModelSource::blink_shape = the mix minus
  /// the base mesh); empty: the face has no blink.
  std::map<std::string, double> blink_weights;
  /// "eye_texture": { "material": "eye", "iris_mm": 6, "pupil_mm": 1.8, "iris_colour": [r, g, b],
  /// "eyes": [ {"pole": 22680, "polygons": [22296, 23093]}, … ] } (optional)
  EyeTextureSpec eye_texture;
  /// "lip_texture": { "material": "face_skin", "outline": [5708, …], "colour": [r, g, b],
  /// "softness_mm": 0.8 } (optional)
  LipTextureSpec lip_texture;
  /// "mouth_occlusion": { "materials": ["mouth", "gums", "tongue", "teeth"], "lip_line": [5708, …],
  /// "floor": 0.15, "depth_mm": 10 } (optional)
  MouthOcclusionSpec mouth_occlusion;
};

/// Reads and validates a recipe (all 8 canonical postures present, weights finite). Throws InputError.
PostureRecipe ReadPostureRecipe(const std::filesystem::path& path);

/// Loads the rig's base mesh and exactly the shapes the recipe uses from assets_dir.
BlendshapeRig LoadRecipeRig(const PostureRecipe& recipe, const std::filesystem::path& assets_dir);

/// Timings and counts of the last build, for reports and benchmarks.
struct RigFaceSummary {
  double load_s = 0.0;      // reading the base mesh and shapes
  double build_s = 0.0;     // mixing postures, cutting parts
  int shapes_loaded = 0;
  int rig_vertices = 0;     // before cutting
  int kept_vertices = 0;    // after cutting and compact renumbering
  int uv_conflicts = 0;     // base-mesh vertices with several UVs (first kept)
  std::vector<int> base_vertex_of;  // kept_vertices: model vertex → its base-mesh vertex
  std::vector<int> part_of_polygon;  // base polygon → index into recipe.parts, or -1 (dropped)
};

/// The face of a recipe: postures mixed from the rig, polygons cut to the recipe's parts,
/// vertices renumbered compactly (in their original order), markers (given in the base mesh's
/// numbering) remapped. Throws InputError when a marker sits on a dropped vertex.
FaceModelSource BuildRigFace(const PostureRecipe& recipe, const std::filesystem::path& assets_dir,
                             RigFaceSummary* summary = nullptr);
/// The same from a rig already loaded with LoadRecipeRig (load_s is then 0).
FaceModelSource BuildRigFace(const PostureRecipe& recipe, const BlendshapeRig& rig, RigFaceSummary* summary = nullptr);

}  // namespace viaface::face
