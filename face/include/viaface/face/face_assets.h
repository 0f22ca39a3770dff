// Where a user's third-party face data lives (ICT-FaceKit, MakeHuman and its realism kit, TalkingHead targets,
// MOCHA-TIMIT sample), and how it gets there: checked, imported or fetched against the
// project's manifest (data/assets/manifest.json: relative path, sha256, pinned upstream).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace viaface::face {

/// The assets folder: `option` (--assets DIR) if not empty, else env VIAFACE_ASSETS, else
/// $XDG_DATA_HOME/viaface/assets (default ~/.local/share/viaface/assets). Need not exist.
std::filesystem::path FindAssetsDir(const std::string& option = "");

/// Where upstream has one file: https://raw.githubusercontent.com/REPO/COMMIT/PATH, or, with
/// zip_member set, member `zip_member` of the zip at that URL.
struct AssetSource {
  std::string repo;        // "owner/name"
  std::string commit;      // 40 hex digits
  std::string path;        // in the repository
  std::string zip_member;  // empty unless the file comes out of a zip
  std::string Url() const;
};

struct AssetFile {
  std::string set;            // "ict-facekit", "makehuman", "talkinghead-targets", "makehuman-kit", "mocha-timit-sample"
  std::string relative_path;  // e.g. "ict-facekit/jawOpen.obj"
  std::string sha256;         // lower-case hex
  AssetSource source;
};

struct AssetManifest {
  std::vector<AssetFile> files;
  std::vector<std::string> sets() const;  // distinct set names, in manifest order
};

/// The project's manifest (data/assets/manifest.json under the project data folder; see
/// ProjectDataDir in face_catalog.h). Throws InputError if missing or malformed.
AssetManifest LoadAssetManifest();
AssetManifest LoadAssetManifest(const std::filesystem::path& path);

struct AssetSetStatus {
  std::string name;
  int files = 0;       // in the manifest
  int present = 0;     // exist in the folder
  int verified = 0;    // exist and match their sha256
  std::vector<std::string> problems;  // "ict-facekit/jawOpen.obj: missing" / "...: sha256 mismatch"
  bool complete() const { return verified == files && files > 0; }
};

struct AssetsStatus {
  std::filesystem::path dir;
  std::vector<AssetSetStatus> sets;
  /// The status of set `name`, or nullptr when the manifest has no such set.
  const AssetSetStatus* Find(const std::string& name) const;
  bool Complete(const std::string& name) const;
};

/// Which sets in `dir` are complete and verified by sha256 (every file hashed; ~0.3 s for all).
/// `only`: check just these sets (empty: all).
AssetsStatus CheckAssets(const std::filesystem::path& dir, const std::vector<std::string>& only = {});

/// Copies the manifest's files (of `sets`, empty: all) from a local copy such as
/// ../shared/data into `to`, verifying every sha256 before it is moved into place (atomic per
/// file). Throws InputError naming the first missing or mismatching file; files already
/// imported stay (each is complete and verified).
void ImportAssets(const std::filesystem::path& from, const std::filesystem::path& to,
                  const std::vector<std::string>& sets = {});

struct FetchOptions {
  long connect_timeout_s = 10;  // fail fast without a network
  long timeout_s = 600;         // whole transfer of one file
};

/// Downloads the manifest's files of `sets` (empty: all) from their pinned upstream URLs with
/// libcurl, verifying sha256, atomic per file. Without network it fails within about the connect
/// timeout with one InputError saying so and suggesting `viaface assets import DIR`.
void FetchAssets(const std::filesystem::path& to, const std::vector<std::string>& sets = {},
                 const FetchOptions& options = {});

/// The largest member ExtractZipMember unpacks: 256 MiB (the largest asset is 8 MiB).
inline constexpr std::uint64_t kMaxMemberBytes = std::uint64_t{256} << 20;

/// One member of a zip archive held in memory (stored or deflated by zlib; for the TalkingHead
/// zip). The directory's sizes are checked before anything is allocated: a member stated larger
/// than kMaxMemberBytes, or than its compressed size can inflate to, is refused, and the output
/// never grows past the stated size. Throws InputError(archive_name, "byte N", "member 'M': cause").
std::string ExtractZipMember(const std::string& zip_bytes, const std::string& member, const std::string& archive_name);

}  // namespace viaface::face
