// A folder written all-or-nothing: filled under a temporary name beside its final path and
// renamed into place by Commit() (the folder analogue of AtomicOutputFile).
#pragma once

#include <filesystem>

namespace viaface::base {

/// The temporary is TemporaryBeside(path) (atomic_output_file.h), created empty by the constructor. If the object
/// dies uncommitted, the temporary and everything in it is removed. The final folder is never
/// overwritten: the constructor refuses one that exists, and Commit() one that appeared since.
class AtomicOutputFolder {
 public:
  /// Throws InputError naming the final path when it exists already ("output folder already
  /// exists (not overwritten)"), when its parent folder does not exist, or when the temporary
  /// cannot be made.
  explicit AtomicOutputFolder(std::filesystem::path final_path);
  ~AtomicOutputFolder();

  AtomicOutputFolder(const AtomicOutputFolder&) = delete;
  AtomicOutputFolder& operator=(const AtomicOutputFolder&) = delete;

  const std::filesystem::path& final_path() const { return final_path_; }
  const std::filesystem::path& temp_path() const { return temp_path_; }
  bool committed() const { return committed_; }

  /// Renames the temporary to the final path. Throws InputError if the rename fails (the final
  /// folder appeared meanwhile, or another file-system error). Call at most once.
  void Commit();

 private:
  std::filesystem::path final_path_;
  std::filesystem::path temp_path_;
  bool committed_ = false;
};

}  // namespace viaface::base
