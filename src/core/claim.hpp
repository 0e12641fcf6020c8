// An flock on a claim file: held while one process works on an item that
// several processes may want (a candidate's policy, a bank entry). The kernel
// releases it when the holder dies, so a crash leaves no stale claim.
#pragma once

#include <functional>
#include <string>

namespace boms::core {

// The one flock helper (claims, session journals). An exclusive or shared
// lock on the open file `fd`: wait_seconds < 0 waits as long as it takes, 0
// tries once, > 0 retries until then, calling `waiting` once when a wait
// passes a second. True when taken; an error other than "held by another"
// is an IoError naming `where`.
enum class LockMode { shared, exclusive };
bool lock_fd(int fd, LockMode mode, double wait_seconds, const std::string& where,
             const std::function<void()>& waiting = {});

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
