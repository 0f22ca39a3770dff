#include "viaface/base/atomic_output_folder.h"

#include "viaface/base/atomic_output_file.h"

#include <unistd.h>

#include <cassert>
#include <string>
#include <system_error>
#include <utility>

#include "viaface/base/error.h"

namespace viaface::base {

AtomicOutputFolder::AtomicOutputFolder(std::filesystem::path final_path) : final_path_(std::move(final_path)) {
  while (!final_path_.empty() && !final_path_.has_filename()) final_path_ = final_path_.parent_path();  // "dir/"
  assert(!final_path_.empty() && "AtomicOutputFolder: empty path");
  std::error_code error;
  if (std::filesystem::exists(final_path_, error)) {
    throw InputError(final_path_.string(), "", "output folder already exists (not overwritten)");
  }
  std::filesystem::path parent = final_path_.parent_path();
  if (parent.empty()) parent = ".";
  if (!std::filesystem::is_directory(parent, error)) {
    throw InputError(final_path_.string(), "", "cannot write: folder '" + parent.string() + "' does not exist");
  }
  temp_path_ = TemporaryBeside(final_path_);
  std::filesystem::remove_all(temp_path_, error);
  if (!std::filesystem::create_directory(temp_path_, error)) {
    throw InputError(temp_path_.string(), "", "cannot create folder: " + error.message());
  }
}

AtomicOutputFolder::~AtomicOutputFolder() {
  if (committed_) return;
  std::error_code ignored;  // a destructor must not throw; a leftover temporary is harmless
  std::filesystem::remove_all(temp_path_, ignored);
}

void AtomicOutputFolder::Commit() {
  assert(!committed_ && "AtomicOutputFolder::Commit called twice");
  std::error_code error;
  if (std::filesystem::exists(final_path_, error)) {
    throw InputError(final_path_.string(), "", "output folder appeared while this one was written (not overwritten)");
  }
  std::filesystem::rename(temp_path_, final_path_, error);
  if (error) throw InputError(final_path_.string(), "", "cannot rename temporary folder into place: " + error.message());
  committed_ = true;
}

}  // namespace viaface::base
