#include "viaface/face/face_assets.h"

#include <algorithm>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "viaface/base/atomic_output_file.h"
#include "viaface/base/checksum.h"
#include "viaface/base/error.h"
#include "viaface/base/file_reading.h"
#include "viaface/base/json_reading.h"
#include "viaface/base/project_data.h"
#include "viaface/face/face_catalog.h"

namespace viaface::face {

namespace {

std::string Env(const char* name) {
  const char* value = std::getenv(name);
  return value != nullptr ? std::string(value) : std::string();
}

bool Wanted(const std::vector<std::string>& sets, const std::string& set) {
  return sets.empty() || std::find(sets.begin(), sets.end(), set) != sets.end();
}

void CheckSetNames(const AssetManifest& manifest, const std::vector<std::string>& sets) {
  const auto known = manifest.sets();
  for (const auto& set : sets)
    if (std::find(known.begin(), known.end(), set) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InputError("", "asset set '" + set + "'", "unknown (known: " + list + ")");
    }
}

}  // namespace

std::filesystem::path FindAssetsDir(const std::string& option) {
  if (!option.empty()) return option;
  if (const auto env = Env("VIAFACE_ASSETS"); !env.empty()) return env;
  if (const auto xdg = Env("XDG_DATA_HOME"); !xdg.empty()) return std::filesystem::path(xdg) / "viaface" / "assets";
  const auto home = Env("HOME");
  if (home.empty()) return std::filesystem::path(".local/share/viaface/assets");
  return std::filesystem::path(home) / ".local" / "share" / "viaface" / "assets";
}

std::string AssetSource::Url() const {
  return "https://raw.githubusercontent.com/" + repo + "/" + commit + "/" + path;
}

std::vector<std::string> AssetManifest::sets() const {
  std::vector<std::string> names;
  for (const auto& file : files)
    if (std::find(names.begin(), names.end(), file.set) == names.end()) names.push_back(file.set);
  return names;
}

AssetManifest LoadAssetManifest() { return LoadAssetManifest(base::ProjectDataDir() / "assets" / "manifest.json"); }

AssetManifest LoadAssetManifest(const std::filesystem::path& path) {
  const nlohmann::json root = base::ReadJsonFile(path);
  AssetManifest manifest;
  try {
    int index = 0;
    for (const auto& item : root.at("files")) {
      AssetFile file;
      try {
        file.set = item.at("set").get<std::string>();
        file.relative_path = item.at("path").get<std::string>();
        file.sha256 = item.at("sha256").get<std::string>();
        const auto& up = item.at("upstream");
        file.source.repo = up.at("repo").get<std::string>();
        file.source.commit = up.at("commit").get<std::string>();
        file.source.path = up.at("path").get<std::string>();
        file.source.zip_member = up.value("zip_member", std::string());
      } catch (const nlohmann::json::exception& e) {
        throw InputError(path.string(), "files[" + std::to_string(index) + "]", e.what());
      }
      if (file.sha256.size() != 64 || file.relative_path.find("..") != std::string::npos)
        throw InputError(path.string(), "files[" + std::to_string(index) + "]", "bad sha256 or path");
      manifest.files.push_back(std::move(file));
      ++index;
    }
  } catch (const nlohmann::json::exception& e) {  // "files" missing or not a list
    throw InputError(path.string(), "", e.what());
  }
  return manifest;
}

const AssetSetStatus* AssetsStatus::Find(const std::string& name) const {
  for (const auto& set : sets)
    if (set.name == name) return &set;
  return nullptr;
}

bool AssetsStatus::Complete(const std::string& name) const {
  const AssetSetStatus* set = Find(name);
  return set != nullptr && set->complete();
}

AssetsStatus CheckAssets(const std::filesystem::path& dir, const std::vector<std::string>& only) {
  const AssetManifest manifest = LoadAssetManifest();
  CheckSetNames(manifest, only);
  AssetsStatus status;
  status.dir = dir;
  for (const auto& name : manifest.sets())
    if (Wanted(only, name)) {
      AssetSetStatus set;
      set.name = name;
      status.sets.push_back(std::move(set));
    }
  for (const auto& file : manifest.files) {
    if (!Wanted(only, file.set)) continue;
    AssetSetStatus& set = *std::find_if(status.sets.begin(), status.sets.end(), [&](const auto& s) { return s.name == file.set; });
    ++set.files;
    const auto path = dir / file.relative_path;
    if (!std::filesystem::is_regular_file(path)) {
      set.problems.push_back(file.relative_path + ": missing");
      continue;
    }
    ++set.present;
    if (base::Sha256OfFile(path) == file.sha256) {
      ++set.verified;
    } else {
      set.problems.push_back(file.relative_path + ": sha256 mismatch");
    }
  }
  return status;
}

void ImportAssets(const std::filesystem::path& from, const std::filesystem::path& to, const std::vector<std::string>& sets) {
  const AssetManifest manifest = LoadAssetManifest();
  CheckSetNames(manifest, sets);
  if (!std::filesystem::is_directory(from)) throw InputError(from.string(), "", "not a folder");
  for (const auto& file : manifest.files) {
    if (!Wanted(sets, file.set)) continue;
    const auto source = from / file.relative_path;
    if (!std::filesystem::is_regular_file(source))
      throw InputError(source.string(), "", "missing (the manifest lists " + file.relative_path + ")");
    const std::string bytes = base::ReadWholeFile(source);
    const std::string actual = base::Sha256Hex(bytes);
    if (actual != file.sha256)
      throw InputError(source.string(), "", "sha256 mismatch: expected " + file.sha256 + ", got " + actual);
    const auto target = to / file.relative_path;
    std::error_code error;
    std::filesystem::create_directories(target.parent_path(), error);
    if (error) throw InputError(target.parent_path().string(), "", "cannot create folder: " + error.message());
    base::WriteFileAtomically(target, bytes);
  }
}

}  // namespace viaface::face
