// The face `person`: the makehuman face (same model vertices, postures, markers, so the same PCA
// and estimator) dressed with the MakeHuman hm08 realism kit: a skin albedo mapped through
// base.obj's per-corner UVs, proxies fitted by .mhclo (eyes, brows, lashes, teeth, tongue, hair)
// as derived rows, the lower teeth and the eyes as rigid groups, a blink shape, and baked
// occlusion in the mouth. Recipe: data/faces/person/recipe.json (its "person" section).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "viaface/face/face_model.h"

namespace viaface::face {

struct PersonFaceOptions {
  std::string skin{};  // a key of the recipe's "skins" ("light-female", "light-male", "dark-male"); empty: its default
  std::string hair{};  // a key of "hair" ("short02", "none"); empty: its default
};

/// Counts and timings of one build, for reports and tests.
struct PersonFaceSummary {
  std::string skin, hair;      // the names used (defaults resolved)
  int model_vertices = 0;      // N
  int seam_vertices = 0;       // derived copies of skin vertices at UV seams
  int proxy_vertices = 0;      // derived rows of the proxies (each split at its UV seams)
  int triangles = 0;           // drawn
  int dropped_faces = 0;       // proxy faces left out as transparent all over (the eyes' cornea)
  double build_s = 0.0;
};

/// The recipe's names, for messages and the CLI: skins and hairs in recipe order, and defaults.
struct PersonFaceChoices {
  std::vector<std::string> skins, hairs;
  std::string default_skin, default_hair;
};
PersonFaceChoices ReadPersonFaceChoices(const std::filesystem::path& recipe_path);

/// Builds the source. Throws InputError: an unknown skin or hair (listing the valid names), a
/// missing or corrupt texture, mesh, .mhclo or .mhmat of the kit (naming the file), a proxy
/// hanging on a vertex the recipe drops.
FaceModelSource BuildPersonFace(const std::filesystem::path& recipe_path, const std::filesystem::path& assets_dir,
                                const PersonFaceOptions& options = {}, PersonFaceSummary* summary = nullptr);

}  // namespace viaface::face
