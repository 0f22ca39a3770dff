// Faces imported as a set of posture meshes: K OBJ files of one topology (one per canonical
// posture) plus a marker file, turned into a FaceModelSource. Also the marker-file reader and
// the OBJ → render topology conversion that the blendshape importer shares.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "viaface/face/face_model.h"
#include "viaface/face/obj_io.h"
#include "viaface/render/mesh.h"

namespace viaface::face {

/// The paper's 8 key postures, in model order.
inline const std::vector<std::string> kCanonicalPostureNames = {"a", "i", "u", "e", "o", "open", "relaxed", "clenched"};

/// Reads a marker file: { "markers": [ {"name", "role": "face"|"head", "vertex": v} |
/// {"name", "role", "triangle": [a,b,c], "weights": [wa,wb,wc]} ] } (keys starting with '_'
/// are comments). Vertex indices must be < vertex_count; weights must sum to 1 (±1e-6).
/// Throws InputError naming the file and the marker.
std::vector<MarkerBinding> ReadMarkerFile(const std::filesystem::path& path, int vertex_count);

/// Renderer defaults for the material names it knows (skin, lips, teeth, gums, tongue, mouth,
/// eye_white, eye, iris, pupil, eyelash, hidden); any other name gets the skin look under that name.
render::Material StandardMaterial(const std::string& name);

/// Render topology of an OBJ mesh: one part per (group, material) pair in order of first use,
/// its material chosen by `material_of` looked up by usemtl name, then by group name, else
/// `fallback_material`. The OBJ's UVs are kept when present.
render::MeshTopology TopologyFromObj(const ObjMesh& mesh, const std::map<std::string, std::string>& material_of = {},
                                     const std::string& fallback_material = "skin");

/// A posture set: canonical posture name → OBJ file, a units factor and a marker file.
struct PostureSetSpec {
  std::string name = "postures";
  std::vector<std::string> posture_names = kCanonicalPostureNames;  // model order
  std::map<std::string, std::filesystem::path> files;              // posture name → OBJ
  double units_to_mm = 1.0;
  std::filesystem::path markers;                                   // marker file (vertex indices of the OBJs)
  std::map<std::string, std::string> materials;                    // usemtl/group name → material name
};

/// Reads `postures.json` in `folder`: { "name": "...", "units_to_mm": 10, "markers": "markers.json",
/// "postures": { "a": "a.obj", ..., "clenched": "clenched.obj" }, "materials": { "M_Teeth": "teeth" } }.
/// Relative paths are relative to the folder.
PostureSetSpec ReadPostureSetSpec(const std::filesystem::path& folder);

/// Reads all OBJs, checks they share one topology (vertex count and polygon list; the error
/// names the first differing file and where), reads the markers. Throws InputError.
FaceModelSource ImportPostureSet(const PostureSetSpec& spec);
/// The same for a folder holding postures.json (ReadPostureSetSpec).
FaceModelSource ImportPostureSet(const std::filesystem::path& folder);

}  // namespace viaface::face
