// Child processes without a shell: the program and its arguments go to
// posix_spawn as an argv array, so quotes, `;`, `$(...)` and spaces in an
// argument (a run name, a folder) are just characters, never commands.
#pragma once

#include <string>
#include <vector>

namespace boms::core {

// Runs argv[0] (an absolute path; no PATH search) with argv[1..], waits for it,
// and returns its exit status (128 + signal number if it was killed; -1 if it
// could not be started). quiet: its stdout and stderr go to /dev/null.
int run_process(const std::vector<std::string>& argv, bool quiet = true);
// The same without waiting: the child's pid (-1 when it could not start).
int spawn_process(const std::vector<std::string>& argv, bool quiet = true);
// Waits for a spawned child: its exit status (128 + signal when killed, -1 on error).
int wait_process(int pid);

}  // namespace boms::core
