#include "viaface/base/cached_artefact.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>
#include <system_error>

#include "viaface/base/atomic_output_file.h"
#include "viaface/base/atomic_output_folder.h"
#include "viaface/base/checksum.h"
#include "viaface/base/error.h"

namespace viaface::base {
namespace {

std::string Env(const char* name) {
  const char* value = std::getenv(name);
  return value != nullptr ? std::string(value) : std::string();
}

/// An exclusive flock on a lock file, released (by closing it) when the object dies.
class FileLock {
 public:
  FileLock(const std::filesystem::path& lock_path, const std::filesystem::path& artefact,
           const std::function<void()>& on_wait, bool* waited) {
    fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd_ < 0) {
      throw InputError(artefact.string(), "", "cannot create the lock file '" + lock_path.string() +
                                                  "': " + std::strerror(errno));
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) return;
    if (errno != EWOULDBLOCK) Fail(lock_path, artefact);
    *waited = true;
    if (on_wait) on_wait();
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno != EINTR) Fail(lock_path, artefact);
    }
  }
  ~FileLock() { ::close(fd_); }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  [[noreturn]] void Fail(const std::filesystem::path& lock_path, const std::filesystem::path& artefact) {
    const int error = errno;
    ::close(fd_);
    throw InputError(artefact.string(), "", "cannot lock '" + lock_path.string() + "': " + std::strerror(error));
  }
  int fd_ = -1;
};

}  // namespace

std::string KeyDigest(std::string_view key) { return Sha256Hex(key).substr(0, 16); }

std::filesystem::path CacheDir(std::string_view kind) {
  if (const auto env = Env("VIAFACE_CACHE"); !env.empty()) return std::filesystem::path(env) / kind;
  if (const auto xdg = Env("XDG_CACHE_HOME"); !xdg.empty()) return std::filesystem::path(xdg) / "viaface" / kind;
  if (const auto home = Env("HOME"); !home.empty()) return std::filesystem::path(home) / ".cache" / "viaface" / kind;
  throw InputError("", "", "cannot find a cache folder: set VIAFACE_CACHE, XDG_CACHE_HOME or HOME");
}

CachedArtefact EnsureCachedArtefact(const std::filesystem::path& path,
                                    const std::function<void(const std::filesystem::path& temp)>& build,
                                    const CachedArtefactOptions& options) {
  CachedArtefact result;
  result.path = path;
  std::error_code error;
  if (std::filesystem::exists(path, error)) return result;

  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::filesystem::create_directories(folder, error);
  if (error) throw InputError(folder.string(), "", "cannot create the cache folder: " + error.message());
  std::string lock_name = ".";  // appended: GCC 12 warns falsely on "." + string (-Wrestrict)
  lock_name += path.filename().string();
  lock_name += ".lock";
  const FileLock lock(folder / lock_name, path, options.on_wait, &result.waited);
  if (std::filesystem::exists(path, error)) return result;  // built by the process we waited for

  if (options.shape == ArtefactShape::kFolder) {
    AtomicOutputFolder out(path);
    build(out.temp_path());
    out.Commit();
  } else {
    AtomicOutputFile out(path);
    build(out.temp_path());
    out.Commit();
  }
  result.built = true;
  return result;
}

}  // namespace viaface::base
