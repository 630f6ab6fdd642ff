#pragma once
/// Files and directories that are never seen half-written: write to a temporary sibling, then
/// rename (atomic on one filesystem).
#include <filesystem>
#include <string>

namespace rover::tools {

/// Writes `contents` to `path` through "path.tmp-<pid>" + rename; creates parent directories.
/// @throws std::runtime_error "path: cannot be written".
void WriteFileAtomic(const std::string& path, const std::string& contents);

/// A directory built under a temporary name and moved into place by Commit(). If Commit() is
/// never called (an exception left the scope), the temporary directory is removed and nothing
/// is left at the final path. Commit() replaces an existing directory at the final path.
class StagedDirectory {
 public:
  explicit StagedDirectory(const std::filesystem::path& final_path);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  /// Where to write the files while staging.
  const std::filesystem::path& path() const { return staging_; }
  void Commit();

 private:
  std::filesystem::path final_;
  std::filesystem::path staging_;
  bool committed_{false};
};

}  // namespace rover::tools
