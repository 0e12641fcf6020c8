#include "session/journal.hpp"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "core/claim.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "core/hash.hpp"

namespace boms::session {

using core::hex8;

namespace {

constexpr std::string_view kCrcKey = ",\"crc32\":\"";
constexpr std::size_t kCrcSuffix = kCrcKey.size() + 8 + 2;  // ,"crc32":"XXXXXXXX"}

std::array<std::uint32_t, 256> make_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}

FaultHook& hook() {
  static FaultHook h;
  return h;
}

double& lock_timeout() {
  static double t = [] {
    const char* e = std::getenv("BOMS_LOCK_TIMEOUT");
    char* end = nullptr;
    double v = e ? std::strtod(e, &end) : 600.0;
    return (e && (end == e || !(v >= 0))) ? 600.0 : v;
  }();
  return t;
}

std::string errno_text() { return std::strerror(errno); }

// Checks one line (without its newline); returns the body or a reason.
bool decode_line(std::string_view line, nlohmann::json& body, std::string& reason) {
  if (line.size() < kCrcSuffix + 2 || line.front() != '{') {
    reason = "not a journal record (too short or not a JSON object)";
    return false;
  }
  std::string_view tail = line.substr(line.size() - kCrcSuffix);
  if (tail.substr(0, kCrcKey.size()) != kCrcKey || tail.substr(kCrcSuffix - 2) != "\"}") {
    reason = "no \"crc32\" field at the end of the record";
    return false;
  }
  std::string text(line.substr(0, line.size() - kCrcSuffix));
  text += '}';
  std::string want(tail.substr(kCrcKey.size(), 8));
  std::string got = hex8(crc32(text));
  if (want != got) {
    reason = "checksum mismatch (record says " + want + ", its text gives " + got + ")";
    return false;
  }
  try {
    body = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    reason = std::string("checksum matches but the JSON does not parse: ") + e.what();
    return false;
  }
  if (!body.is_object() || !body.contains("seq") || !body["seq"].is_number_integer()) {
    reason = "a record without an integer \"seq\"";
    return false;
  }
  return true;
}

void fsync_dir(const std::string& file) { core::fsync_parent(file); }

// The count of acknowledged records, kept beside the journal (<journal>.acked,
// one fixed-width line rewritten in place after each append's fsync): a
// journal that holds fewer records than were acknowledged lost its end (a
// truncation, an older copy put back), which its bytes alone cannot show.
std::string acked_path(const std::string& journal) { return journal + ".acked"; }

// -1: no count (a session made before 0.3, or an unreadable file: no check).
std::int64_t read_acked(const std::string& journal) {
  const int fd = ::open(acked_path(journal).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  char buf[32] = {};
  const ssize_t r = ::pread(fd, buf, sizeof buf - 1, 0);
  ::close(fd);
  if (r <= 0) return -1;
  char* end = nullptr;
  const long long n = std::strtoll(buf, &end, 10);
  return end != buf && (*end == '\n' || *end == '\0') && n >= 0 ? n : -1;
}

void write_all(int fd, const std::string& s, const std::string& path) {
  std::size_t done = 0;
  while (done < s.size()) {
    ssize_t w = ::write(fd, s.data() + done, s.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw IoError(path, "a writable journal", "write failed: " + errno_text());
    }
    done += static_cast<std::size_t>(w);
  }
}

// Best effort: the records are durable in the journal already; without the
// count only the truncation check is lost, so a failure is a warning.
void write_acked(const std::string& journal, std::int64_t n) {
  const std::string p = acked_path(journal);
  const bool existed = ::access(p.c_str(), F_OK) == 0;
  const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  char line[24];
  std::snprintf(line, sizeof line, "%020lld\n", static_cast<long long>(n));
  const bool ok = fd >= 0 && ::pwrite(fd, line, 21, 0) == 21 && ::fsync(fd) == 0;
  if (fd >= 0) ::close(fd);
  if (!ok)
    spdlog::warn("{}: could not record the count of acknowledged records ({})", p, errno_text());
  else if (!existed)
    fsync_dir(p);
}

}  // namespace

std::uint32_t crc32(std::string_view bytes) {
  static const auto table = make_table();
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) c = table[(c ^ b) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::string encode_record(const nlohmann::json& body) {
  if (!body.is_object() || !body.contains("seq"))
    throw InputError("journal record", "an object with seq", body.dump());
  std::string text = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::strict);
  std::string line = text.substr(0, text.size() - 1);
  line += kCrcKey;
  line += hex8(crc32(text));
  line += "\"}\n";
  return line;
}

JournalContents parse_journal(std::string_view bytes, const std::string& source) {
  JournalContents c;
  std::size_t pos = 0;
  std::int64_t line_no = 0;
  while (pos < bytes.size()) {
    ++line_no;
    std::size_t nl = bytes.find('\n', pos);
    const bool last = nl == std::string_view::npos || nl + 1 == bytes.size();
    if (nl == std::string_view::npos) {
      // Without its newline a record is kept only when its checksum proves it whole.
      nlohmann::json body;
      std::string reason;
      if (decode_line(bytes.substr(pos), body, reason) &&
          body["seq"].get<std::int64_t>() == static_cast<std::int64_t>(c.records.size())) {
        JournalRecord r;
        r.seq = static_cast<std::int64_t>(c.records.size());
        r.body = std::move(body);
        r.offset = static_cast<std::int64_t>(pos);
        r.length = static_cast<std::int64_t>(bytes.size() - pos);
        c.records.push_back(std::move(r));
        c.good_bytes = static_cast<std::int64_t>(bytes.size());
        c.missing_newline = true;
        return c;
      }
      c.tail = {true, static_cast<std::int64_t>(pos), static_cast<std::int64_t>(bytes.size() - pos),
                "line " + std::to_string(line_no) + " is torn (no newline: a write was cut off)"};
      return c;
    }
    std::string_view line = bytes.substr(pos, nl - pos);
    nlohmann::json body;
    std::string reason;
    bool ok = decode_line(line, body, reason);
    if (ok && body["seq"].get<std::int64_t>() != static_cast<std::int64_t>(c.records.size())) {
      ok = false;
      reason =
          "seq " + body["seq"].dump() + " out of order (expected " + std::to_string(c.records.size()) + ")";
    }
    if (!ok) {
      // A torn write never ends in a newline (the writer writes a record and
      // its newline in one write), so a complete line that fails its check is
      // damage to a record that may have been acknowledged: never skipped.
      throw IoError(
          source + ":" + std::to_string(line_no),
          "an intact journal record (only a last line without its newline may be torn)",
          reason +
              (last ? "; a complete last record that fails its check is corruption, not a torn write"
                    : "; the journal is corrupted before its end, so later records cannot be trusted") +
              ". `boms select repair SESSION` moves bad records aside and keeps the rest");
    }
    JournalRecord r;
    r.seq = static_cast<std::int64_t>(c.records.size());
    r.body = std::move(body);
    r.offset = static_cast<std::int64_t>(pos);
    r.length = static_cast<std::int64_t>(nl + 1 - pos);
    c.records.push_back(std::move(r));
    pos = nl + 1;
    c.good_bytes = static_cast<std::int64_t>(pos);
  }
  return c;
}

namespace {

// The journal rewritten atomically with `good`, renumbered from 0.
void replace_records(const std::string& path, std::vector<nlohmann::json>& good) {
  std::string text;
  for (std::size_t i = 0; i < good.size(); ++i) {
    good[i]["seq"] = static_cast<std::int64_t>(i);
    text += encode_record(good[i]);
  }
  const std::string tmp = path + ".repair-tmp";
  int t = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (t < 0) throw IoError(tmp, "a writable file next to the journal", errno_text());
  write_all(t, text, tmp);
  ::close(t);
  core::commit_file(tmp, path);
}

}  // namespace

JournalRepair repair_journal(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) throw IoError(path, "an existing session journal", "cannot open: " + errno_text());
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  if (!core::lock_fd(fd, core::LockMode::exclusive, 0.0, path))
    throw IoError(path, "a journal no other boms process has open",
                  "locked (finish or stop that process first)");
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw IoError(path, "a readable journal", "fstat failed: " + errno_text());
  std::string bytes(static_cast<std::size_t>(st.st_size), '\0');
  if (::pread(fd, bytes.data(), bytes.size(), 0) != static_cast<ssize_t>(bytes.size()))
    throw IoError(path, "a readable journal", "read failed: " + errno_text());

  JournalRepair rep;
  std::vector<nlohmann::json> good;
  std::int64_t last_seq = -1;  // the original seq of the last record kept
  std::size_t pos = 0;
  std::int64_t line_no = 0;
  while (pos < bytes.size()) {
    ++line_no;
    std::size_t nl = bytes.find('\n', pos);
    const std::size_t end = nl == std::string::npos ? bytes.size() : nl + 1;
    std::string_view line(bytes.data() + pos, (nl == std::string::npos ? bytes.size() : nl) - pos);
    nlohmann::json body;
    std::string reason;
    if (nl == std::string::npos && !decode_line(line, body, reason)) {
      reason = "torn (no newline: a write was cut off)";
    } else if ((nl != std::string::npos && !decode_line(line, body, reason)) || !reason.empty()) {
      // decode_line said why
    } else if (body["seq"].get<std::int64_t>() <= last_seq) {
      // Records are written with increasing seq: one at or below the last kept
      // record's is a duplicate or out of order. A gap (a record lost before
      // it) is fine: the record is intact, and it is renumbered.
      reason = "seq " + body["seq"].dump() + " is not after the last kept record's (" +
               std::to_string(last_seq) + ")";
    }
    if (reason.empty()) {
      last_seq = body["seq"].get<std::int64_t>();
      if (last_seq != static_cast<std::int64_t>(good.size())) ++rep.renumbered;
      good.push_back(std::move(body));
    } else {
      JournalRepair::Bad b;
      b.line = line_no;
      b.offset = static_cast<std::int64_t>(pos);
      b.reason = reason;
      b.aside = path + ".bad-" + std::to_string(pos);
      if (good.empty()) {
        throw IoError(path + ":" + std::to_string(line_no), "an intact first record (the session's init)",
                      reason + ": the session's settings are lost, nothing to keep");
      }
      int a = ::open(b.aside.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (a < 0) throw IoError(b.aside, "a writable file for a bad journal record", errno_text());
      write_all(a, bytes.substr(pos, end - pos), b.aside);
      ::fsync(a);
      ::close(a);
      rep.bad.push_back(b);
    }
    pos = end;
  }
  rep.kept = static_cast<std::int64_t>(good.size());
  const std::int64_t acked = read_acked(path);
  rep.missing = std::max<std::int64_t>(0, acked - rep.kept - static_cast<std::int64_t>(rep.bad.size()));
  if (rep.bad.empty() && rep.renumbered == 0) {
    if (acked > rep.kept) write_acked(path, rep.kept);  // a lost end: the session goes on from what is left
    return rep;
  }
  replace_records(path, good);
  if (acked >= 0) write_acked(path, rep.kept);
  return rep;
}

void set_lock_timeout(double s) { lock_timeout() = s; }

void set_fault_hook(FaultHook h) { hook() = std::move(h); }

Journal::Journal(std::string path, int fd, Mode mode) : path_(std::move(path)), fd_(fd), mode_(mode) {}

Journal::Journal(Journal&& o) noexcept
    : path_(std::move(o.path_)), fd_(o.fd_), mode_(o.mode_), contents_(std::move(o.contents_)) {
  o.fd_ = -1;
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

Journal Journal::open(const std::string& path, Mode mode) {
  int fd = ::open(path.c_str(), (mode == Mode::write ? O_RDWR : O_RDONLY) | O_CLOEXEC);
  if (fd < 0) throw IoError(path, "an existing session journal", "cannot open: " + errno_text());
  Journal j(path, fd, mode);
  const auto lock = mode == Mode::write ? core::LockMode::exclusive : core::LockMode::shared;
  if (!core::lock_fd(fd, lock, lock_timeout(), path, [&] {
        spdlog::info("{}: waiting for another boms process to finish with this session", path);
      }))
    throw IoError(path, "the session's lock within " + std::to_string(lock_timeout()) + " s",
                  "still locked by another boms process (or another open in this one)");
  j.read_all();
  return j;
}

Journal Journal::create(const std::string& path, nlohmann::json first) {
  int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError(path, "a new journal file", "cannot create: " + errno_text());
  Journal j(path, fd, Mode::write);
  core::lock_fd(fd, core::LockMode::exclusive, -1.0, path);
  j.append(std::move(first));
  fsync_dir(path);
  return j;
}

void Journal::read_all() {
  struct stat st {};
  if (::fstat(fd_, &st) != 0) throw IoError(path_, "a readable journal", "fstat failed: " + errno_text());
  std::string bytes(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t done = 0;
  while (done < bytes.size()) {
    ssize_t r = ::pread(fd_, bytes.data() + done, bytes.size() - done, static_cast<off_t>(done));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) throw IoError(path_, "a readable journal", "read failed: " + errno_text());
    done += static_cast<std::size_t>(r);
  }
  contents_ = parse_journal(bytes, path_);
  const std::int64_t acked = read_acked(path_);
  const auto have = static_cast<std::int64_t>(contents_.records.size());
  if (acked > have)
    throw IoError(
        path_, std::to_string(acked) + " records (the count acknowledged so far, " + acked_path(path_) + ")",
        std::to_string(have) + ": record(s) " + std::to_string(have) + ".." + std::to_string(acked - 1) +
            " are lost (the file was truncated, or an older copy put back). `boms select repair SESSION` "
            "goes on without them; re-tell the evaluations they held");
  if (contents_.tail.bad)
    spdlog::warn("{}: the last record is ignored: {}{}", path_, contents_.tail.reason,
                 mode_ == Mode::write ? " (it is moved aside before the next write)" : "");
}

void Journal::drop_bad_tail() {
  const auto& t = contents_.tail;
  std::string bytes(static_cast<std::size_t>(t.length), '\0');
  ssize_t r = ::pread(fd_, bytes.data(), bytes.size(), static_cast<off_t>(t.offset));
  if (r != static_cast<ssize_t>(bytes.size())) throw IoError(path_, "a readable journal tail", "read failed");
  const std::string aside = path_ + ".bad-" + std::to_string(t.offset);
  int a = ::open(aside.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (a < 0) throw IoError(aside, "a writable file for the bad journal tail", errno_text());
  write_all(a, bytes, aside);
  ::fsync(a);
  ::close(a);
  if (::ftruncate(fd_, static_cast<off_t>(contents_.good_bytes)) != 0)
    throw IoError(path_, "a journal that can be truncated", errno_text());
  ::fsync(fd_);
  spdlog::warn("{}", path_ + ": moved the bad last record to " + aside);
  contents_.tail = {};
}

const JournalRecord& Journal::append(nlohmann::json body) {
  if (mode_ != Mode::write) throw IoError(path_, "a journal opened for writing", "read-only");
  if (contents_.tail.bad) drop_bad_tail();
  if (contents_.missing_newline) {  // the whole last record without its newline: complete it first
    if (::pwrite(fd_, "\n", 1, static_cast<off_t>(contents_.good_bytes)) != 1 || ::fsync(fd_) != 0)
      throw IoError(path_, "a writable journal", "cannot complete the last record's line: " + errno_text());
    contents_.good_bytes += 1;
    contents_.missing_newline = false;
  }
  body["seq"] = static_cast<std::int64_t>(contents_.records.size());
  std::string line = encode_record(body);
  auto& h = hook();
  if (h) h(FaultPoint::before_write, line);
  const off_t at = static_cast<off_t>(contents_.good_bytes);
  if (::lseek(fd_, at, SEEK_SET) < 0) throw IoError(path_, "a seekable journal", errno_text());
  if (h) {
    std::string half = line.substr(0, line.size() / 2);
    write_all(fd_, half, path_);
    h(FaultPoint::mid_write, line);
    write_all(fd_, line.substr(half.size()), path_);
  } else {
    write_all(fd_, line, path_);
  }
  if (h) h(FaultPoint::after_write, line);
  if (::fsync(fd_) != 0)
    throw IoError(path_, "a journal that can be synced to disk", "fsync failed: " + errno_text());
  if (h) h(FaultPoint::after_fsync, line);
  write_acked(path_, static_cast<std::int64_t>(contents_.records.size()) + 1);
  JournalRecord r;
  r.seq = static_cast<std::int64_t>(contents_.records.size());
  body.erase("crc32");
  r.body = std::move(body);
  r.offset = at;
  r.length = static_cast<std::int64_t>(line.size());
  contents_.records.push_back(std::move(r));
  contents_.good_bytes += static_cast<std::int64_t>(line.size());
  return contents_.records.back();
}

}  // namespace boms::session
