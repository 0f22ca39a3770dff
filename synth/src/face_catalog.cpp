#include "viaface/synth/face_catalog.h"

#include <unistd.h>

#include <cstdlib>
#include <sstream>

#include "face_assets_files.h"
#include "viaface/corpus/error.h"
#include "viaface/synth/blendshape_rig.h"
#include "viaface/synth/builtin_head.h"

namespace viaface::synth {

namespace {

std::string Env(const char* name) {
  const char* value = std::getenv(name);
  return value != nullptr ? std::string(value) : std::string();
}

std::filesystem::path ExecutableDir() {
  std::error_code error;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::filesystem::path() : self.parent_path();
}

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

std::filesystem::path RecipePathOf(const std::string& name) { return ProjectDataDir() / "faces" / name / "recipe.json"; }

// Everything a built model depends on, hashed: a change in any of them selects a new cache file.
std::string CacheKey(const std::string& name, const FaceCatalogOptions& options) {
  std::ostringstream key;
  key << "viaface-face-build " << kFaceBuildVersion << "\n" << name << "\n";
  key << "components " << options.build.components << " estimator " << static_cast<int>(options.build.estimator)
      << " ridge " << options.build.ridge_relative << " pinv " << options.build.pinv_tolerance << "\n";
  if (name != "builtin") {
    const auto recipe_path = RecipePathOf(name);
    const PostureRecipe recipe = ReadPostureRecipe(recipe_path);
    key << "recipe " << detail::Sha256OfFile(recipe_path) << "\n";
    key << "markers " << detail::Sha256OfFile(recipe.markers) << "\n";
    const AssetManifest manifest = LoadAssetManifest();
    for (const auto& set : SetsOfFace(name))
      for (const auto& file : manifest.files)
        if (file.set == set) key << file.relative_path << " " << file.sha256 << "\n";
  }
  return detail::Sha256Hex(key.str()).substr(0, 16);
}

}  // namespace

std::filesystem::path ProjectDataDir() {
  const auto installed = ExecutableDir() / ".." / "share" / "viaface";
  if (std::filesystem::is_directory(installed / "faces")) return installed.lexically_normal();
  return std::filesystem::path(VIAFACE_SOURCE_DATA_DIR);
}

std::filesystem::path FaceCacheDir(const FaceCatalogOptions& options) {
  if (!options.cache_dir.empty()) return options.cache_dir;
  if (const auto env = Env("VIAFACE_CACHE"); !env.empty()) return env;
  if (const auto xdg = Env("XDG_CACHE_HOME"); !xdg.empty()) return std::filesystem::path(xdg) / "viaface" / "faces";
  const auto home = Env("HOME");
  if (home.empty()) throw InputError("", "", "cannot find a cache folder: set VIAFACE_CACHE, XDG_CACHE_HOME or HOME");
  return std::filesystem::path(home) / ".cache" / "viaface" / "faces";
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
  if (std::filesystem::is_regular_file(model_path)) return model_path;
  std::error_code error;
  std::filesystem::create_directories(cache, error);
  if (error) throw InputError(cache.string(), "", "cannot create the face cache folder: " + error.message());
  FaceModelSource source = name == "builtin" ? MakeBuiltinHeadSource() : LoadRigFace(name, assets_dir);
  // Save writes a temporary beside the final path and renames it: a concurrent process either
  // finds no file (and builds its own, identical one) or a complete one.
  FaceModel::Build(std::move(source), options.build).Save(model_path);
  return model_path;
}

}  // namespace viaface::synth
