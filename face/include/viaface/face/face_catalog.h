// The faces a user can name (auto, builtin, ict, makehuman, or a model file) and the cache of
// built face-model files behind them, so a face is built once and then loaded.
#pragma once

#include <filesystem>
#include <string>

#include "viaface/face/face_assets.h"
#include "viaface/face/face_model.h"

namespace viaface::face {

/// Bump when the importers or FaceModel::Build change what they produce: cached models built
/// by another version are then rebuilt (the version is part of the cache key).
inline constexpr int kFaceBuildVersion = 1;

struct FaceCatalogOptions {
  std::string assets_dir;  // --assets; empty: FindAssetsDir("")
  std::string cache_dir;   // empty: base::CacheDir("faces")
  FaceModelBuildOptions build;
};

/// The cache folder the options select (see FaceCatalogOptions::cache_dir).
std::filesystem::path FaceCacheDir(const FaceCatalogOptions& options);

/// What "auto" picks with these assets: "ict" if its assets are complete and verified, else
/// "makehuman" (needs makehuman + talkinghead-targets), else "builtin". ICT comes first because
/// it is the most complete face (teeth, gums, tongue, eyes, lashes, the densest skin mesh).
std::string AutoFaceName(const std::filesystem::path& assets_dir);

/// A path to a built face-model file for `spec`: "auto" (see AutoFaceName), "builtin", "ict",
/// "makehuman", or the path of an existing model file (returned as is). Named faces are built on
/// first use into the cache, keyed by a hash of the recipe, marker file, asset checksums, build
/// options and kFaceBuildVersion, written atomically so concurrent processes never see half a file.
/// Throws InputError (unknown name, ict/makehuman assets missing or not verified).
std::filesystem::path ResolveFaceModel(const std::string& spec, const FaceCatalogOptions& options = {});

/// The FaceModelSource of a rig recipe: `name_or_recipe_path` is "ict", "makehuman" (the
/// project's recipes) or the path of a recipe JSON file; assets_dir holds the rig's files.
FaceModelSource LoadRigFace(const std::string& name_or_recipe_path, const std::filesystem::path& assets_dir);

}  // namespace viaface::face
