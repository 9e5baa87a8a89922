#include "util/files.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "util/error.h"

namespace evalrun {
namespace fs = std::filesystem;

void WriteFileAtomic(const std::string& path, std::string_view content) {
  static std::atomic<unsigned> counter{0};
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) {
    fs::create_directories(target.parent_path(), ec);
    if (ec) throw InputError(path + ": cannot create folder: " + ec.message());
  }
  const std::string temporary =
      path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter.fetch_add(1));
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot write: " + std::strerror(errno));
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      std::remove(temporary.c_str());
      throw InputError(path + ": write failed (disk full?)");
    }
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

std::string ParentFolder(const std::string& path) { return fs::path(path).parent_path().string(); }

std::string ResolvePath(const std::string& base_folder, const std::string& path) {
  const fs::path p(path);
  if (p.is_absolute() || base_folder.empty()) return p.lexically_normal().string();
  return (fs::path(base_folder) / p).lexically_normal().string();
}

}  // namespace evalrun
