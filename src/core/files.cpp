#include "core/files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "core/error.hpp"

namespace boms::core {

void fsync_parent(const std::string& path) {
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) dir = ".";
  if (const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY); fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

namespace {
// fsync of one file by name; false (errno set) when it cannot be opened or synced.
bool fsync_path(const std::string& p) {
  const int fd = ::open(p.c_str(), O_RDONLY);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}
}  // namespace

void commit_file(const std::string& tmp, const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fsync_path(tmp)) {
    const int err = errno;
    fs::remove(tmp, ec);
    throw IoError(path, "a writable file", std::string("fsync failed: ") + std::strerror(err));
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw IoError(path, "a file that can be replaced", ec.message());
  }
  fsync_parent(path);
}

void commit_folder(const std::string& tmp, const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(tmp, ec))
    if (e.is_regular_file() && !fsync_path(e.path().string())) {
      const int err = errno;
      throw IoError(dir, "a folder whose files reach the disk",
                    e.path().string() + ": fsync failed: " + std::strerror(err));
    }
  fsync_parent((fs::path(tmp) / ".").string());  // the folder's own entries
  fs::remove_all(dir, ec);
  fs::rename(tmp, dir, ec);
  if (ec) throw IoError(dir, "a folder that can be replaced", ec.message());
  fsync_parent(dir);
}

void write_file_atomic(const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw IoError(path, "a file to write (or none)", "a folder");
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw IoError(path, "a writable file", std::strerror(errno));
  const bool wrote = std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0;
  const int err = errno;
  if (std::fclose(f) != 0 || !wrote) {
    fs::remove(tmp, ec);
    throw IoError(path, "a writable file", std::string("write failed: ") + std::strerror(err));
  }
  commit_file(tmp, path);
}

std::string readable_path(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p = fs::path(path).lexically_normal();
  if (path.empty() || !p.is_absolute()) return path;
  const auto under = [&](const fs::path& base) -> std::string {
    if (base.empty() || !base.is_absolute()) return {};
    const fs::path r = p.lexically_relative(base.lexically_normal());
    if (r.empty() || *r.begin() == "..") return {};
    return r == "." ? std::string(".") : r.string();
  };
  std::error_code ec;
  if (auto r = under(fs::current_path(ec)); !ec && !r.empty()) return r;
  if (const char* h = std::getenv("HOME"); h && *h && std::string(h) != "/")
    if (auto r = under(fs::path(h)); !r.empty()) return r == "." ? "~" : "~/" + r;
  return p.string();
}

}  // namespace boms::core
