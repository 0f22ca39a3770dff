#include "viaface/face/face_catalog.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <utility>
#include <sstream>

#include "viaface/base/cached_artefact.h"
#include "viaface/base/checksum.h"
#include "viaface/base/error.h"
#include "viaface/base/json_reading.h"
#include "viaface/base/project_data.h"
#include "viaface/face/blendshape_rig.h"
#include "viaface/face/builtin_head.h"
#include "viaface/face/person_face.h"

namespace viaface::face {

namespace {

// The asset sets each named face needs.
std::vector<std::string> SetsOfFace(const std::string& name) {
  if (name == "ict") return {"ict-facekit"};
  if (name == "makehuman") return {"makehuman", "talkinghead-targets"};
  if (name == "person") return {"makehuman", "talkinghead-targets", "makehuman-kit"};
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

bool IsNamedRig(const std::string& name) { return name == "ict" || name == "makehuman" || name == "person"; }

/// The person's skin and hair with defaults resolved; InputError listing the valid names.
std::pair<std::string, std::string> PersonChoice(const FaceCatalogOptions& options) {
  const auto recipe = RecipePathOf("person");
  const PersonFaceChoices choices = ReadPersonFaceChoices(recipe);
  auto pick = [&](const std::string& what, const std::string& asked, const std::vector<std::string>& valid,
                  const std::string& fallback) {
    const std::string name = asked.empty() ? fallback : asked;
    if (std::find(valid.begin(), valid.end(), name) != valid.end()) return name;
    std::string list;
    for (const auto& v : valid) list += (list.empty() ? "" : ", ") + v;
    throw InputError(recipe.string(), what + " '" + name + "'", "unknown (valid: " + list + ")");
  };
  return {pick("skin", options.skin, choices.skins, choices.default_skin),
          pick("hair", options.hair, choices.hairs, choices.default_hair)};
}

// Everything a built model depends on, hashed: a change in any of them selects a new cache file.
std::string CacheKey(const std::string& name, const FaceCatalogOptions& options) {
  std::ostringstream key;
  key << "viaface-face-build " << kFaceBuildVersion << "\n" << name << "\n";
  if (name == "person") {
    const auto [skin, hair] = PersonChoice(options);
    key << "skin " << skin << " hair " << hair << "\n";
  }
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
  if (FaceAssetsComplete("person", assets_dir)) return "person";
  if (FaceAssetsComplete("ict", assets_dir)) return "ict";
  if (FaceAssetsComplete("makehuman", assets_dir)) return "makehuman";
  return "builtin";
}

FaceModelSource LoadRigFace(const std::string& name_or_recipe_path, const std::filesystem::path& assets_dir,
                            const std::string& skin, const std::string& hair) {
  const std::filesystem::path recipe_path =
      IsNamedRig(name_or_recipe_path) ? RecipePathOf(name_or_recipe_path) : std::filesystem::path(name_or_recipe_path);
  if (base::ReadJsonFile(recipe_path).contains("person"))
    return BuildPersonFace(recipe_path, assets_dir, {.skin = skin, .hair = hair});
  return BuildRigFace(ReadPostureRecipe(recipe_path), assets_dir);
}

std::filesystem::path ResolveFaceModel(const std::string& spec, const FaceCatalogOptions& options) {
  const std::filesystem::path assets_dir = FindAssetsDir(options.assets_dir);
  std::string name = spec.empty() ? "auto" : spec;
  if (name == "auto") name = AutoFaceName(assets_dir);
  if (name != "builtin" && !IsNamedRig(name)) {
    if (std::filesystem::is_regular_file(name)) return name;
    throw InputError(name, "", "not a face name (auto, builtin, ict, makehuman, person) nor an existing face-model file");
  }
  std::string file_stem = name;
  if (name == "person") {
    const auto [skin, hair] = PersonChoice(options);  // refuses an unknown skin or hair first
    file_stem += "-" + skin + "-" + hair;
  }
  if (name != "builtin" && !FaceAssetsComplete(name, assets_dir)) {
    std::string sets;
    for (const auto& set : SetsOfFace(name)) sets += (sets.empty() ? "" : ", ") + set;
    throw InputError(assets_dir.string(), "face '" + name + "'",
                     "its assets (" + sets + ") are missing or do not match their checksums; run "
                     "`viaface assets import DIR` (or `viaface assets fetch`), or pass --assets DIR");
  }
  const std::filesystem::path cache = FaceCacheDir(options);
  const std::filesystem::path model_path = cache / (file_stem + "-" + CacheKey(name, options) + ".vfm");
  return base::EnsureCachedArtefact(model_path, [&](const std::filesystem::path& temp) {
           FaceModelSource source = name == "builtin" ? MakeBuiltinHeadSource()
                                                      : LoadRigFace(name, assets_dir, options.skin, options.hair);
           FaceModel::Build(std::move(source), options.build).Save(temp);
         }).path;
}

}  // namespace viaface::face
