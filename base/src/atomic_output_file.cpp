#include "viaface/base/atomic_output_file.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cassert>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <system_error>
#include <utility>

#include "viaface/base/error.h"

namespace viaface::base {
namespace {

// Distinguishes several outputs of one process aimed at the same folder (even the same name).
std::atomic<unsigned> temp_counter{0};

void WriteBytes(const std::filesystem::path& final_path, const std::filesystem::path& temp_path,
                std::string_view bytes) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(temp_path.c_str(), "wb"), &std::fclose);
  if (!file) {
    throw InputError(final_path.string(), "", "cannot create temporary file '" + temp_path.string() +
                                                  "': " + std::strerror(errno));
  }
  if (std::fwrite(bytes.data(), 1, bytes.size(), file.get()) != bytes.size() || std::fflush(file.get()) != 0) {
    throw InputError(final_path.string(), "byte " + std::to_string(bytes.size()),
                     std::string("write failed: ") + std::strerror(errno));
  }
  if (std::fclose(file.release()) != 0) {
    throw InputError(final_path.string(), "", std::string("write failed: ") + std::strerror(errno));
  }
}

std::string HostName() {
  char host[256] = {0};
  if (::gethostname(host, sizeof host - 1) != 0 || host[0] == '\0') return "localhost";
  std::string name = host;
  for (char& c : name)
    if (c == '/' || c == '\0') c = '_';
  return name;
}

// `entry` is "<pid>-<host>-<n>" of a process of this host that no longer exists.
bool IsStale(const std::string& suffix, const std::string& host) {
  const auto dash = suffix.find('-');
  const auto last = suffix.rfind('-');
  if (dash == std::string::npos || last == dash || suffix.compare(dash + 1, last - dash - 1, host) != 0) return false;
  char* end = nullptr;
  const long pid = std::strtol(suffix.c_str(), &end, 10);
  if (end != suffix.c_str() + dash || pid <= 0 || pid == ::getpid()) return false;
  return ::kill(pid_t(pid), 0) != 0 && errno == ESRCH;
}

}  // namespace

std::filesystem::path TemporaryBeside(const std::filesystem::path& final_path) {
  static const std::string host = HostName();
  std::filesystem::path folder = final_path.parent_path();
  if (folder.empty()) folder = ".";
  std::string prefix = ".";  // appended, not "." + string: GCC 12 warns falsely (-Wrestrict, PR 105329)
  prefix += final_path.filename().string();
  prefix += ".tmp-";
  std::error_code error;
  for (std::filesystem::directory_iterator it(folder, error), end; !error && it != end; it.increment(error)) {
    const std::string name = it->path().filename().string();
    if (name.size() > prefix.size() && name.compare(0, prefix.size(), prefix) == 0 && IsStale(name.substr(prefix.size()), host)) {
      std::error_code ignored;  // another run may be removing it too
      std::filesystem::remove_all(it->path(), ignored);
    }
  }
  prefix += std::to_string(::getpid());
  prefix += "-";
  prefix += host;
  prefix += "-";
  prefix += std::to_string(temp_counter.fetch_add(1));
  return final_path.parent_path() / prefix;
}

AtomicOutputFile::AtomicOutputFile(std::filesystem::path final_path) : final_path_(std::move(final_path)) {
  assert(!final_path_.empty() && final_path_.has_filename() && "AtomicOutputFile: empty path");
  std::filesystem::path folder = final_path_.parent_path();
  if (folder.empty()) folder = ".";
  std::error_code error;
  if (!std::filesystem::is_directory(folder, error)) {
    throw InputError(final_path_.string(), "", "cannot write: folder '" + folder.string() + "' does not exist");
  }
  temp_path_ = TemporaryBeside(final_path_);
}

AtomicOutputFile::~AtomicOutputFile() {
  if (committed_) return;
  std::error_code ignored;  // nothing useful to do from a destructor if removal fails
  std::filesystem::remove(temp_path_, ignored);
}

void AtomicOutputFile::Commit() {
  assert(!committed_ && "AtomicOutputFile::Commit called twice");
  std::error_code error;
  if (!std::filesystem::exists(temp_path_, error)) {
    throw InputError(final_path_.string(), "", "cannot commit: temporary file '" + temp_path_.string() + "' was not written");
  }
  std::filesystem::rename(temp_path_, final_path_, error);
  if (error) {
    throw InputError(final_path_.string(), "", "cannot rename temporary file into place: " + error.message());
  }
  committed_ = true;
}

void WriteFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
  AtomicOutputFile out(path);
  WriteBytes(path, out.temp_path(), bytes);
  out.Commit();
}

PendingFile::PendingFile(const std::filesystem::path& path, std::string_view bytes) : out_(path) {
  WriteBytes(path, out_.temp_path(), bytes);
}

}  // namespace viaface::base
