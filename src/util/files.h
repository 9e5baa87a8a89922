#pragma once

#include <string>
#include <string_view>

namespace evalrun {

// Writes `content` to a temporary file beside `path` and renames it over `path`, so a reader
// (or a killed run) only ever sees the old file or the complete new one. Creates parent
// folders. Throws InputError naming the path on failure.
void WriteFileAtomic(const std::string& path, std::string_view content);

// Whole file as bytes; throws InputError naming the path when it cannot be read.
std::string ReadFile(const std::string& path);

// Whether `path` names something (FileExists) or a folder (IsFolder); false, never an exception,
// when it cannot be asked (a name too long, a component that is not a folder, no permission).
bool FileExists(const std::string& path);
bool IsFolder(const std::string& path);

// The folder part of a path ("" for a bare name) and a path resolved against a base folder
// (absolute paths are kept as they are).
std::string ParentFolder(const std::string& path);
std::string ResolvePath(const std::string& base_folder, const std::string& path);

// `folder`/`relative` for a file a run writes whose name holds user-given names (labels,
// object ids). Names are checked at load (CheckFileName); this is the last line: a `relative`
// that is absolute or climbs out of `folder` throws InputError naming both.
std::string PathInside(const std::string& folder, const std::string& relative);

// An exclusive lock on a results folder while the object lives (flock on FOLDER/.evalrun.lock,
// released by the kernel when the process ends however it ends), so two runs never write one
// folder at once. Throws InputError "WHAT: FOLDER: ... pid P on HOST" when another holds it.
class FolderLock {
 public:
  FolderLock(const std::string& folder, const std::string& what);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace evalrun
