#include "core/claim.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>

#include "core/error.hpp"
#include "core/log.hpp"

namespace boms::core {

bool lock_fd(int fd, LockMode mode, double wait_seconds, const std::string& where,
             const std::function<void()>& waiting) {
  const int op = mode == LockMode::exclusive ? LOCK_EX : LOCK_SH;
  if (wait_seconds < 0) {  // block in the kernel
    if (::flock(fd, op | LOCK_NB) == 0) return true;
    if (waiting) waiting();
    while (::flock(fd, op) != 0)
      if (errno != EINTR)
        throw IoError(where, "a lockable file", std::string("flock failed: ") + std::strerror(errno));
    return true;
  }
  const auto start = std::chrono::steady_clock::now();
  bool told = false;
  while (::flock(fd, op | LOCK_NB) != 0) {
    if (errno != EWOULDBLOCK && errno != EINTR)
      throw IoError(where, "a lockable file", std::string("flock failed: ") + std::strerror(errno));
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (waited >= wait_seconds) return false;
    if (!told && waited > 1.0 && waiting) {
      waiting();
      told = true;
    }
    ::usleep(2000);
  }
  return true;
}

FileClaim::FileClaim(std::string path, bool wait) : path_(std::move(path)) {
  fd_ = ::open(path_.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (fd_ < 0) throw IoError(path_, "a claim file (a writable folder)", std::strerror(errno));
  held_ = lock_fd(fd_, LockMode::exclusive, wait ? -1.0 : 0.0, path_,
                  [this] { spdlog::info("waiting for another process that holds {}", path_); });
}

FileClaim::~FileClaim() {
  if (held_) {
    std::error_code ec;
    std::filesystem::remove(path_, ec);  // the work is done or failed; either way the claim is over
  }
  ::close(fd_);
}

}  // namespace boms::core
