#include "core/claim.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/error.hpp"
#include "core/log.hpp"

namespace boms::core {

FileClaim::FileClaim(std::string path, bool wait) : path_(std::move(path)) {
  fd_ = ::open(path_.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (fd_ < 0) throw IoError(path_, "a claim file (a writable folder)", std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) {
    held_ = true;
  } else if (wait) {
    spdlog::info("waiting for another process that holds {}", path_);
    while (::flock(fd_, LOCK_EX) != 0)
      if (errno != EINTR) throw IoError(path_, "a lock on the claim file", std::strerror(errno));
    held_ = true;
  }
}

FileClaim::~FileClaim() {
  if (held_) {
    std::error_code ec;
    std::filesystem::remove(path_, ec);  // the work is done or failed; either way the claim is over
  }
  ::close(fd_);
}

}  // namespace boms::core
