// boms: the entry point. `boms select ...` on sessions that need no models
// (distance files, rows told with --row) runs here, without LibTorch or
// MuJoCo (a few ms per call instead of ~0.4 s); every other command, and a
// select command that needs models, is handed unchanged (same argv) to
// boms-full next to this binary.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>
#include <string>

#include "cli_common.hpp"
#include "cmd_select_models.hpp"

namespace {

[[noreturn]] void exec_full(char** argv) {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::string full = (ec ? std::filesystem::path(argv[0]) : self).parent_path() / "boms-full";
  ::execv(full.c_str(), argv);
  std::fprintf(stderr, "error: %s: expected the full boms binary next to boms, found: %s\n", full.c_str(),
               std::strerror(errno));
  std::_Exit(2);
}

// The subcommand: the first argument that is neither an option nor the value
// of a global option that takes one (--seed 3, --threads 2, --log-level warn);
// "" when there is none (--help, --version). Only the first counts, so
// `boms bench ... --out select` is a bench command.
std::string subcommand(int argc, char** argv) {
  static const std::set<std::string> with_value = {"--seed", "--threads", "--log-level", "--device"};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (with_value.count(a)) {
      ++i;
      continue;
    }
    if (!a.empty() && a[0] == '-') continue;
    return a;
  }
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  if (subcommand(argc, argv) != "select") exec_full(argv);
  CLI::App app{"boms select: the selection service (model-backed sessions run in boms-full)"};
  boms::cli::GlobalOptions g;
  boms::cli::init_app(app, g);
  boms::cli::register_select(app, g);
  try {
    return boms::cli::run_app(app, g, argc, argv);
  } catch (const boms::cli::NeedsFullBinary&) {
    exec_full(argv);
  }
}
