// Fuzzes the journal reader and the session replay on arbitrary bytes: the
// only acceptable outcomes are records, a reported bad tail, or a boms::Error.
// When the first byte is odd, every line's checksum is recomputed before
// parsing, so mutations get past the CRC and exercise the replay's checks.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "session/session.hpp"

namespace {

std::string fix_checksums(const std::string& in) {
  static const std::string key = ",\"crc32\":\"";
  std::string out;
  std::size_t pos = 0;
  while (pos < in.size()) {
    std::size_t nl = in.find('\n', pos);
    std::string line = in.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos);
    const std::size_t suffix = key.size() + 10;
    if (line.size() > suffix && line.compare(line.size() - suffix, key.size(), key) == 0) {
      std::string body = line.substr(0, line.size() - suffix) + "}";
      char hex[9];
      std::snprintf(hex, sizeof hex, "%08x", boms::session::crc32(body));
      line.replace(line.size() - 10, 8, hex);
    }
    out += line;
    if (nl == std::string::npos) break;
    out += '\n';
    pos = nl + 1;
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  spdlog::set_level(spdlog::level::off);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] & 1) bytes = fix_checksums(bytes);
  boms::session::JournalContents c;
  try {
    c = boms::session::parse_journal(bytes, "fuzz");
  } catch (const boms::Error&) {
    return 0;
  }
  if (c.records.empty()) return 0;
  static const std::string dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("boms-fuzz-journal-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d.string();
  }();
  std::ofstream(dir + "/journal.jsonl", std::ios::binary | std::ios::trunc) << bytes;
  try {
    auto s = boms::session::Session::open(dir, boms::session::Journal::Mode::read);
    (void)s.summary();
  } catch (const boms::Error&) {
  }
  return 0;
}
