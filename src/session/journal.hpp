// An append-only journal: one JSON object per line, each carrying its sequence
// number and a CRC-32 of its own text, written with write(2) + fsync(2) before
// the caller acknowledges anything. Readers hold a shared flock, writers an
// exclusive one, so processes sharing a session are serialized.
//
// Line format (the checksum covers the object without its "crc32" field):
//   {"seq":3,"type":"tell",...,"crc32":"1c291ca3"}\n
//
// A torn last line (a crash mid-write: no newline at its end) is reported and
// never used; the next writer moves it aside to <journal>.bad-<offset> and
// truncates. A complete line that fails its checks, last or not, is damage to
// a record that may have been acknowledged: an error (IoError) until
// `repair_journal` (`boms select repair`) moves it aside.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace boms::session {

std::uint32_t crc32(std::string_view bytes);

struct JournalRecord {
  std::int64_t seq = 0;
  nlohmann::json body;                  // without the crc32 field
  std::int64_t offset = 0, length = 0;  // bytes in the file, newline included
};

struct JournalTail {
  bool bad = false;         // the last line is torn or corrupted (not used)
  std::int64_t offset = 0;  // where it starts
  std::int64_t length = 0;
  std::string reason;
};

struct JournalContents {
  std::vector<JournalRecord> records;
  JournalTail tail;
  std::int64_t good_bytes = 0;  // length of the valid prefix
  // The last record is whole (its checksum holds) but lacks its newline: it
  // is kept, and the next append writes the newline first.
  bool missing_newline = false;
};

// The line for a record body (must be a JSON object holding "seq").
std::string encode_record(const nlohmann::json& body);
// Parses journal bytes; `source` names the file in errors.
JournalContents parse_journal(std::string_view bytes, const std::string& source);

// Moves every bad line (torn, failing its checksum, unparsable, or with a seq
// that fits neither its position nor the records kept before it) to
// <journal>.bad-<offset>, keeps every other record in order (renumbering seq
// where a removed line left a gap), and replaces the journal atomically. Takes
// the exclusive lock without waiting. The first record (the session's init)
// must be intact. Nothing is written when nothing is bad (except the count of
// acknowledged records, set to what is kept when the journal lost its end).
struct JournalRepair {
  struct Bad {
    std::int64_t line = 0, offset = 0;
    std::string reason, aside;
  };
  std::vector<Bad> bad;
  std::int64_t kept = 0, renumbered = 0;
  // Acknowledged records no longer in the file at all (its end was cut off):
  // the count beside the journal is set to what is kept, and the session goes on.
  std::int64_t missing = 0;
};
JournalRepair repair_journal(const std::string& path);

// Points where tests inject crashes into the writer.
enum class FaultPoint { before_write, mid_write, after_write, after_fsync };
using FaultHook = std::function<void(FaultPoint, const std::string& line)>;
void set_fault_hook(FaultHook hook);  // empty function: none

// How long open() waits for another process's lock before an IoError (seconds;
// default 600, environment BOMS_LOCK_TIMEOUT).
void set_lock_timeout(double seconds);

class Journal {
 public:
  enum class Mode { read, write };
  // Opens an existing journal and takes its lock: shared for read, exclusive
  // for write, waiting up to the lock timeout. Throws IoError when missing,
  // unreadable or still locked. (Two opens in one process conflict too.)
  static Journal open(const std::string& path, Mode mode);
  // Creates a new journal (fails if it exists) holding its first record.
  static Journal create(const std::string& path, nlohmann::json first);
  Journal(Journal&&) noexcept;
  Journal& operator=(Journal&&) = delete;
  ~Journal();

  const JournalContents& contents() const { return contents_; }
  const std::string& path() const { return path_; }
  // Appends body as record seq = size(); returns after fsync. Write mode only.
  // A bad tail is moved aside and truncated first.
  const JournalRecord& append(nlohmann::json body);

 private:
  Journal(std::string path, int fd, Mode mode);
  void read_all();
  void drop_bad_tail();
  std::string path_;
  int fd_ = -1;
  Mode mode_;
  JournalContents contents_;
};

}  // namespace boms::session
