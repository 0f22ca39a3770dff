// The faces a user can name (auto, builtin, ict, makehuman, person, or a model file) and the cache of
// built face-model files behind them, so a face is built once and then loaded.
#pragma once

#include <filesystem>
#include <string>

#include "viaface/face/face_assets.h"
#include "viaface/face/face_model.h"

namespace viaface::face {

/// Bump when the importers or FaceModel::Build change what they produce: cached models built
/// by another version are then rebuilt (the version is part of the cache key).
inline constexpr int kFaceBuildVersion = 4;

struct FaceCatalogOptions {
  std::string assets_dir;  // --assets; empty: FindAssetsDir("")
  std::string cache_dir;   // empty: base::CacheDir("faces")
  FaceModelBuildOptions build;
  std::string skin;  // person: "light-female" (default when empty), "light-male", "dark-male"
  std::string hair;  // person: "short02" (default when empty) or "none"
};

/// The cache folder the options select (see FaceCatalogOptions::cache_dir).
std::filesystem::path FaceCacheDir(const FaceCatalogOptions& options);

/// What "auto" picks with these assets: "person" if the makehuman, talkinghead-targets and
/// makehuman-kit sets are complete and verified (the only face with a skin texture, hair and
/// textured eyes), else "ict" (the most complete untextured face: teeth, gums, tongue, eyes,
/// lashes, the densest skin mesh), else "makehuman" (makehuman + talkinghead-targets), else
/// "builtin".
std::string AutoFaceName(const std::filesystem::path& assets_dir);

/// A path to a built face-model file for `spec`: "auto" (see AutoFaceName), "builtin", "ict",
/// "makehuman", "person", or the path of an existing model file (returned as is). Named faces are
/// built on first use into the cache, keyed by a hash of the recipe, marker file, asset
/// checksums, build options (person: skin and hair too) and kFaceBuildVersion, written atomically
/// so concurrent processes never see half a file. Throws InputError (unknown name, unknown skin
/// or hair listing the valid ones, assets missing or not verified).
std::filesystem::path ResolveFaceModel(const std::string& spec, const FaceCatalogOptions& options = {});

/// The FaceModelSource of a rig recipe: `name_or_recipe_path` is "ict", "makehuman", "person"
/// (the project's recipes) or the path of a recipe JSON file (one with a "person" section is
/// built as the person face); assets_dir holds the rig's files; skin and hair are the person's.
FaceModelSource LoadRigFace(const std::string& name_or_recipe_path, const std::filesystem::path& assets_dir,
                            const std::string& skin = "", const std::string& hair = "");

}  // namespace viaface::face
