// Outputs written all-or-nothing: a temporary file beside the final path, renamed into place only
// by Commit(), so a failed run leaves nothing half written and never clobbers an existing file.
#pragma once

#include <filesystem>
#include <string_view>

namespace viaface::base {

/// The temporary is TemporaryBeside(path), in the final file's own folder (a rename within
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

/// The temporary beside `final_path` for this process: `DIR/.NAME.tmp-<pid>-<host>-<n>`. First
/// removes the temporaries of `final_path` that a killed run of this host left (their process
/// is gone), so that a SIGKILL leaves no stale file beside an output once the next run makes it.
/// The host keeps a shared folder's temporaries of live processes on other machines alone.
std::filesystem::path TemporaryBeside(const std::filesystem::path& final_path);

/// Bytes made in memory written to an AtomicOutputFile and committed at once. Throws InputError
/// naming `path` (and the byte where writing stopped) on failure; `path` is then untouched.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view bytes);

/// Bytes written to a temporary beside `path` now, renamed into place by Commit(): for side
/// files made in full early that must appear only together with the rest of a run's outputs.
class PendingFile {
 public:
  PendingFile(const std::filesystem::path& path, std::string_view bytes);
  void Commit() { out_.Commit(); }

 private:
  AtomicOutputFile out_;
};

}  // namespace viaface::base
