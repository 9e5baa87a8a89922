#include "util/files.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <fmt/format.h>

#include "util/build_info.h"
#include "util/error.h"

namespace evalrun {
namespace fs = std::filesystem;

void WriteFileAtomic(const std::string& path, std::string_view content) {
  static std::atomic<unsigned> counter{0};
  // Unique across hosts and PID namespaces too: Slurm tasks on a shared filesystem may write the
  // same training-cache file at once, and two containers' processes are often both PID 1.
  static const uint64_t token = [] {
    std::random_device device;
    return (uint64_t{device()} << 32) ^ device();
  }();
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) {
    fs::create_directories(target.parent_path(), ec);
    if (ec) throw InputError(path + ": cannot create folder: " + ec.message());
  }
  const std::string temporary = fmt::format("{}.tmp.{}.{}.{:016x}.{}", path, HostName(), ::getpid(),
                                            token, counter.fetch_add(1));
  // O_EXCL: a name collision is an error, never a silent clobber of another writer's file.
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(path + ": cannot write: " + std::strerror(errno));
  size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string reason = std::strerror(errno);
      ::close(fd);
      std::remove(temporary.c_str());
      throw InputError(path + ": write failed (disk full?): " + reason);
    }
    written += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) {
    std::remove(temporary.c_str());
    throw InputError(path + ": write failed: " + std::strerror(errno));
  }
  fs::rename(temporary, target, ec);
  if (ec) {
    std::remove(temporary.c_str());
    throw InputError(path + ": cannot rename temporary file into place: " + ec.message());
  }
}

std::string ReadFile(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path + ": expected a file, found a folder");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file: " + std::strerror(errno));
  // Sized from the file: streaming through an ostringstream copies twice (2 s for 237 MB).
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path + ": cannot determine the file size");
  in.seekg(0, std::ios::beg);
  std::string content(size > 0 ? static_cast<size_t>(size) : 0, '\0');
  in.read(content.data(), static_cast<std::streamsize>(content.size()));
  if (in.gcount() != static_cast<std::streamsize>(content.size()))
    throw InputError(path + ": read failed (file changed while reading?)");
  return content;
}

bool FileExists(const std::string& path) {
  std::error_code error;
  return fs::exists(path, error);
}

bool IsFolder(const std::string& path) {
  std::error_code error;
  return fs::is_directory(path, error);
}

std::string ParentFolder(const std::string& path) { return fs::path(path).parent_path().string(); }

std::string PathInside(const std::string& folder, const std::string& relative) {
  const fs::path normal = fs::path(relative).lexically_normal();
  if (relative.empty() || normal.is_absolute() || normal.has_root_name() ||
      (!normal.empty() && *normal.begin() == ".."))
    throw InputError(folder + ": refusing to write \"" + relative +
                     "\": it is not inside the results folder");
  return (fs::path(folder) / normal).string();
}

std::string ResolvePath(const std::string& base_folder, const std::string& path) {
  const fs::path p(path);
  if (p.is_absolute() || base_folder.empty()) return p.lexically_normal().string();
  return (fs::path(base_folder) / p).lexically_normal().string();
}

FolderLock::FolderLock(const std::string& folder, const std::string& what) {
  const std::string path = folder + "/.evalrun.lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw InputError(what + ": " + folder +
                     ": cannot create its lock file: " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    char holder[256] = {};
    const ssize_t got = ::pread(fd_, holder, sizeof(holder) - 1, 0);
    ::close(fd_);
    fd_ = -1;
    if (error != EWOULDBLOCK)
      throw InputError(what + ": " + folder + ": cannot lock it: " + std::strerror(error));
    std::string who = got > 0 ? std::string(holder, static_cast<size_t>(got)) : "another process";
    while (!who.empty() && (who.back() == '\n' || who.back() == ' ')) who.pop_back();
    throw InputError(what + ": " + folder + ": another evalrun is writing this folder (" + who +
                     "): wait for it or choose another folder");
  }
  const std::string holder = "pid " + std::to_string(::getpid()) + " on " + HostName() + "\n";
  // Best effort: without the note the lock still holds; a refused run names "another process".
  if (::ftruncate(fd_, 0) == 0) {
    const ssize_t written = ::pwrite(fd_, holder.data(), holder.size(), 0);
    (void)written;
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

}  // namespace evalrun
