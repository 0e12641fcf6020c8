// An flock on a claim file: held while one process works on an item that
// several processes may want (a candidate's policy, a bank entry). The kernel
// releases it when the holder dies, so a crash leaves no stale claim.
#pragma once

#include <string>

namespace boms::core {

class FileClaim {
 public:
  // wait: block until the current holder releases it; otherwise held() says whether we got it.
  FileClaim(std::string path, bool wait);
  ~FileClaim();  // releases the lock and removes the claim file if held
  FileClaim(const FileClaim&) = delete;
  FileClaim& operator=(const FileClaim&) = delete;
  bool held() const { return held_; }

 private:
  std::string path_;
  int fd_ = -1;
  bool held_ = false;
};

}  // namespace boms::core
