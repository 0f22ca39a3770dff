// Cached artefacts (the default corpora, codexes, acoustic models and built faces): found by a
// key in the cache folder, else built once — under a file lock, so that two processes on a cold
// cache do not build the same thing twice — into a temporary that is renamed into place.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace viaface::base {

/// The cache folder of one kind of artefact ("corpus", "codex", "acoustics", "faces"):
/// $VIAFACE_CACHE/KIND, else $XDG_CACHE_HOME/viaface/KIND, else ~/.cache/viaface/KIND. Not
/// created. Throws InputError when none of the three variables is set.
std::filesystem::path CacheDir(std::string_view kind);

/// The part of a cached artefact's name that its key gives: the first 16 hex digits of the key's
/// SHA-256 (e.g. "default-en-" + KeyDigest(key) + ".codex").
std::string KeyDigest(std::string_view key);

enum class ArtefactShape { kFile, kFolder };

struct CachedArtefact {
  std::filesystem::path path;
  bool built = false;   // this call built it (false: it was in the cache, or another process built it)
  bool waited = false;  // another process held the lock, and this call waited for it
};

struct CachedArtefactOptions {
  ArtefactShape shape = ArtefactShape::kFile;
  /// Called once, before blocking, when another process is building the same artefact.
  std::function<void()> on_wait;
};

/// The artefact at `path`. When it exists it is returned at once. Otherwise the parent folder is
/// created, an exclusive flock(2) taken on `PARENT/.NAME.lock` (held until the artefact is in
/// place or the build failed), the path checked again (another process may have built it while
/// this one waited), and `build(temp)` called to write a file or fill an (existing, empty) folder
/// at `temp`, a hidden name beside `path`; `temp` is then renamed to `path`. An exception from
/// `build` removes the temporary, releases the lock and propagates; nothing is left at `path`.
/// Throws InputError naming the path when the folder, the lock or the rename fail.
CachedArtefact EnsureCachedArtefact(const std::filesystem::path& path,
                                    const std::function<void(const std::filesystem::path& temp)>& build,
                                    const CachedArtefactOptions& options = {});

}  // namespace viaface::base
