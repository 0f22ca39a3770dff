#include "viaface/corpus/atomic_output_file.h"

#include <unistd.h>

#include <atomic>
#include <cassert>
#include <string>
#include <system_error>
#include <utility>

#include "viaface/corpus/error.h"

namespace viaface::corpus {
namespace {

// Distinguishes several outputs of one process aimed at the same folder (even the same name).
std::atomic<unsigned> temp_counter{0};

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

}  // namespace viaface::corpus
