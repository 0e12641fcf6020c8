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

void write_file_atomic(const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw IoError(path, "a file to write (or none)", "a folder");
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw IoError(path, "a writable file", std::strerror(errno));
  const bool wrote = std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0 &&
                     ::fsync(::fileno(f)) == 0;
  const int err = errno;
  if (std::fclose(f) != 0 || !wrote) {
    fs::remove(tmp, ec);
    throw IoError(path, "a writable file", std::string("write failed: ") + std::strerror(err));
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp);
    throw IoError(path, "a file that can be replaced", ec.message());
  }
  // The rename itself reaches the disk with the folder's entry: fsync the folder
  // (best effort: some file systems refuse it on folders, and the file is whole either way).
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  if (const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY); fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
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
