#include "viaface/face/face_catalog.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/base/project_data.h"

namespace viaface::face {
namespace {

TEST(FaceCatalog, ProjectDataHoldsTheRecipesAndTheManifest) {
  const auto data = base::ProjectDataDir();
  EXPECT_TRUE(std::filesystem::is_regular_file(data / "faces/ict/recipe.json")) << data;
  EXPECT_TRUE(std::filesystem::is_regular_file(data / "faces/person/recipe.json")) << data;
  EXPECT_TRUE(std::filesystem::is_regular_file(data / "faces/makehuman/markers.json")) << data;
  EXPECT_TRUE(std::filesystem::is_regular_file(data / "assets/manifest.json")) << data;
}

TEST(FaceCatalog, CacheFolderIsOptionThenEnvironmentThenXdgCacheHome) {
  face::FaceCatalogOptions options;
  options.cache_dir = "/opt/cache";
  EXPECT_EQ(face::FaceCacheDir(options), "/opt/cache");
  const char* old = std::getenv("VIAFACE_CACHE");
  const std::string saved = old ? old : "";
  ::setenv("VIAFACE_CACHE", "/env/cache", 1);
  EXPECT_EQ(face::FaceCacheDir({}), "/env/cache/faces");
  ::unsetenv("VIAFACE_CACHE");
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg && *xdg) EXPECT_EQ(face::FaceCacheDir({}), std::filesystem::path(xdg) / "viaface/faces");
  else EXPECT_EQ(face::FaceCacheDir({}).filename(), "faces");
  if (old) ::setenv("VIAFACE_CACHE", saved.c_str(), 1);
}

TEST(FaceCatalog, AutoPicksBuiltinWhenTheAssetsFolderIsEmpty) {
  const auto empty = testing::ScratchDir("catalog-empty");
  EXPECT_EQ(face::AutoFaceName(empty), "builtin");
  EXPECT_EQ(face::AutoFaceName(empty / "does-not-exist"), "builtin");
  const auto cache = testing::ScratchDir("catalog-cache");
  face::FaceCatalogOptions options;
  options.assets_dir = empty.string();
  options.cache_dir = cache.string();
  const auto path = face::ResolveFaceModel("auto", options);
  EXPECT_EQ(path.parent_path(), cache);
  EXPECT_TRUE(path.filename().string().starts_with("builtin-")) << path;
  ASSERT_TRUE(std::filesystem::is_regular_file(path));
  const auto built_at = std::filesystem::last_write_time(path);
  // Second use loads the cached file instead of building again.
  EXPECT_EQ(face::ResolveFaceModel("builtin", options), path);
  EXPECT_EQ(std::filesystem::last_write_time(path), built_at);
  // Other build options select another cache entry.
  options.build.components = 5;
  const auto other = face::ResolveFaceModel("builtin", options);
  EXPECT_NE(other, path);
  EXPECT_EQ(face::FaceModel::Load(other).component_count(), 5);
  // No temporary is left in the cache: the two models and their lock files.
  std::set<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(cache)) files.insert(entry.path().filename().string());
  EXPECT_EQ(files, (std::set<std::string>{path.filename().string(), other.filename().string(),
                                          "." + path.filename().string() + ".lock",
                                          "." + other.filename().string() + ".lock"}));
  std::filesystem::remove_all(cache);
}

TEST(FaceCatalog, ExistingModelPathsPassThroughAndUnknownNamesAreRefused) {
  const auto dir = testing::ScratchDir("catalog-path");
  std::ofstream(dir / "mine.vfm") << "x";
  EXPECT_EQ(face::ResolveFaceModel((dir / "mine.vfm").string(), {}), dir / "mine.vfm");
  try {
    face::ResolveFaceModel("gandalf", {});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a face name"), std::string::npos) << e.what();
  }
  face::FaceCatalogOptions options;
  options.assets_dir = dir.string();
  try {
    face::ResolveFaceModel("ict", options);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("viaface assets import"), std::string::npos) << e.what();
  }
}

TEST(FaceCatalog, UnknownPersonSkinOrHairIsRefusedListingTheValidNames) {
  const auto dir = testing::ScratchDir("catalog-person-names");
  face::FaceCatalogOptions options;
  options.assets_dir = dir.string();  // refused before the assets are looked at
  options.skin = "green";
  try {
    face::ResolveFaceModel("person", options);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("skin 'green': unknown (valid: light-female, light-male, dark-male)"),
              std::string::npos)
        << e.what();
  }
  options.skin = "dark-male";
  options.hair = "mohawk";
  try {
    face::ResolveFaceModel("person", options);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hair 'mohawk': unknown (valid: short02, none)"), std::string::npos) << e.what();
  }
  options.hair = "none";
  try {
    face::ResolveFaceModel("person", options);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("makehuman-kit"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(FaceCatalogDataTest, AutoPrefersPersonThenIctThenMakeHuman) {
  VIAFACE_REQUIRE_ASSETS(assets);
  EXPECT_EQ(face::AutoFaceName(assets), "person");
  const auto without_kit = testing::ScratchDir("catalog-ict");
  for (const char* set : {"ict-facekit", "makehuman", "talkinghead-targets"})
    std::filesystem::create_directory_symlink(assets / set, without_kit / set);
  EXPECT_EQ(face::AutoFaceName(without_kit), "ict");
  std::filesystem::remove_all(without_kit);
  const auto partial = testing::ScratchDir("catalog-makehuman");
  face::ImportAssets(assets, partial, {"makehuman", "talkinghead-targets"});
  EXPECT_EQ(face::AutoFaceName(partial), "makehuman");
  // MakeHuman without its TalkingHead targets is not usable.
  std::filesystem::remove_all(partial / "talkinghead-targets");
  EXPECT_EQ(face::AutoFaceName(partial), "builtin");
  std::filesystem::remove_all(partial);
}

TEST(FaceCatalogDataTest, MakeHumanIsBuiltOnceIntoTheCacheAndLoads) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const auto cache = testing::ScratchDir("catalog-mh-cache");
  face::FaceCatalogOptions options;
  options.assets_dir = assets.string();
  options.cache_dir = cache.string();
  const auto path = face::ResolveFaceModel("makehuman", options);
  const face::FaceModel model = face::FaceModel::Load(path);
  EXPECT_EQ(model.name(), "makehuman");
  EXPECT_EQ(model.component_count(), 7);
  EXPECT_EQ(model.markers().size(), 23u);
  EXPECT_EQ(face::ResolveFaceModel("makehuman", options), path);
  std::filesystem::remove_all(cache);
}

}  // namespace
}  // namespace viaface::face
