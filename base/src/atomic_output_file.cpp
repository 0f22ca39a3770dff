#include "viaface/base/atomic_output_file.h"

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

}  // namespace

AtomicOutputFile::AtomicOutputFile(std::filesystem::path final_path) : final_path_(std::move(final_path)) {
  assert(!final_path_.empty() && final_path_.has_filename() && "AtomicOutputFile: empty path");
  std::filesystem::path folder = final_path_.parent_path();
  if (folder.empty()) folder = ".";
  std::error_code error;
  if (!std::filesystem::is_directory(folder, error)) {
    throw InputError(final_path_.string(), "", "cannot write: folder '" + folder.string() + "' does not exist");
  }
  std::string name = ".";  // appended, not "." + string: GCC 12 warns falsely (-Wrestrict, PR 105329)
  name += final_path_.filename().string();
  name += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(temp_counter.fetch_add(1));
  temp_path_ = final_path_.parent_path() / name;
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
