#include "viaface/face/face_catalog.h"

#include <unistd.h>

#include <cstdlib>
#include <sstream>

#include "viaface/base/cached_artefact.h"
#include "viaface/base/checksum.h"
#include "viaface/base/error.h"
#include "viaface/base/project_data.h"
#include "viaface/face/blendshape_rig.h"
#include "viaface/face/builtin_head.h"

namespace viaface::face {

namespace {

// The asset sets each named face needs.
std::vector<std::string> SetsOfFace(const std::string& name) {
  if (name == "ict") return {"ict-facekit"};
  if (name == "makehuman") return {"makehuman", "talkinghead-targets"};
  return {};
}

bool FaceAssetsComplete(const std::string& name, const std::filesystem::path& assets_dir) {
  if (!std::filesystem::is_directory(assets_dir)) return false;
  const auto sets = SetsOfFace(name);
  const AssetsStatus status = CheckAssets(assets_dir, sets);
  for (const auto& set : sets)
    if (!status.Complete(set)) return false;
  return true;
}

std::filesystem::path RecipePathOf(const std::string& name) { return base::ProjectDataDir() / "faces" / name / "recipe.json"; }

// Everything a built model depends on, hashed: a change in any of them selects a new cache file.
std::string CacheKey(const std::string& name, const FaceCatalogOptions& options) {
  std::ostringstream key;
  key << "viaface-face-build " << kFaceBuildVersion << "\n" << name << "\n";
  key << "components " << options.build.components << " estimator " << static_cast<int>(options.build.estimator)
      << " ridge " << options.build.ridge_relative << " pinv " << options.build.pinv_tolerance << "\n";
  if (name != "builtin") {
    const auto recipe_path = RecipePathOf(name);
    const PostureRecipe recipe = ReadPostureRecipe(recipe_path);
    key << "recipe " << base::Sha256OfFile(recipe_path) << "\n";
    key << "markers " << base::Sha256OfFile(recipe.markers) << "\n";
    const AssetManifest manifest = LoadAssetManifest();
    for (const auto& set : SetsOfFace(name))
      for (const auto& file : manifest.files)
        if (file.set == set) key << file.relative_path << " " << file.sha256 << "\n";
  }
  return base::KeyDigest(key.str());
}

}  // namespace

std::filesystem::path FaceCacheDir(const FaceCatalogOptions& options) {
  return options.cache_dir.empty() ? base::CacheDir("faces") : std::filesystem::path(options.cache_dir);
}

std::string AutoFaceName(const std::filesystem::path& assets_dir) {
  if (FaceAssetsComplete("ict", assets_dir)) return "ict";
  if (FaceAssetsComplete("makehuman", assets_dir)) return "makehuman";
  return "builtin";
}

FaceModelSource LoadRigFace(const std::string& name_or_recipe_path, const std::filesystem::path& assets_dir) {
  const std::filesystem::path recipe_path =
      (name_or_recipe_path == "ict" || name_or_recipe_path == "makehuman") ? RecipePathOf(name_or_recipe_path)
                                                                           : std::filesystem::path(name_or_recipe_path);
  return BuildRigFace(ReadPostureRecipe(recipe_path), assets_dir);
}

std::filesystem::path ResolveFaceModel(const std::string& spec, const FaceCatalogOptions& options) {
  const std::filesystem::path assets_dir = FindAssetsDir(options.assets_dir);
  std::string name = spec.empty() ? "auto" : spec;
  if (name == "auto") name = AutoFaceName(assets_dir);
  if (name != "builtin" && name != "ict" && name != "makehuman") {
    if (std::filesystem::is_regular_file(name)) return name;
    throw InputError(name, "", "not a face name (auto, builtin, ict, makehuman) nor an existing face-model file");
  }
  if (name != "builtin" && !FaceAssetsComplete(name, assets_dir)) {
    std::string sets;
    for (const auto& set : SetsOfFace(name)) sets += (sets.empty() ? "" : ", ") + set;
    throw InputError(assets_dir.string(), "face '" + name + "'",
                     "its assets (" + sets + ") are missing or do not match their checksums; run "
                     "`viaface assets import DIR` (or `viaface assets fetch`), or pass --assets DIR");
  }
  const std::filesystem::path cache = FaceCacheDir(options);
  const std::filesystem::path model_path = cache / (name + "-" + CacheKey(name, options) + ".vfm");
  return base::EnsureCachedArtefact(model_path, [&](const std::filesystem::path& temp) {
           FaceModelSource source = name == "builtin" ? MakeBuiltinHeadSource() : LoadRigFace(name, assets_dir);
           FaceModel::Build(std::move(source), options.build).Save(temp);
         }).path;
}

}  // namespace viaface::face
