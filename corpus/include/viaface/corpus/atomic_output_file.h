// Writes an output file all-or-nothing: the writer fills a temporary file beside the final
// path, and only Commit() renames it into place, so a failed run leaves nothing behind.
#pragma once

#include <filesystem>

namespace viaface::corpus {

/// The temporary is `DIR/.NAME.tmp-<pid>-<n>` in the final file's own folder (a rename within
/// one file system is atomic on POSIX). If the object dies uncommitted — an exception, an early
/// return — the temporary is removed and any existing file at the final path is untouched.
///
///   AtomicOutputFile out(path);
///   std::ofstream stream(out.temp_path());  … write, check the stream …
///   stream.close();
///   out.Commit();
class AtomicOutputFile {
 public:
  /// Does not create anything yet; throws InputError if the final path's folder does not exist.
  explicit AtomicOutputFile(std::filesystem::path final_path);
  ~AtomicOutputFile();

  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  const std::filesystem::path& final_path() const { return final_path_; }
  const std::filesystem::path& temp_path() const { return temp_path_; }
  bool committed() const { return committed_; }

  /// Renames the temporary over the final path (replacing an existing file). Throws InputError
  /// naming the final path if the temporary is missing or the rename fails. Call at most once.
  void Commit();

 private:
  std::filesystem::path final_path_;
  std::filesystem::path temp_path_;
  bool committed_ = false;
};

}  // namespace viaface::corpus
