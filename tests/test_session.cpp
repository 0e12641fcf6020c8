// The crash-safe selection session: journal format, torn/corrupted records,
// replay, duplicate tells, crash injection (hundreds of killed writers) and
// concurrent writers.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <thread>

#include "core/error.hpp"
#include "select/presets.hpp"
#include "session/session.hpp"

using namespace boms;
using namespace boms::session;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string temp_dir(const std::string& name) {
  auto d = fs::temp_directory_path() / ("boms-session-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d.string();
}

std::string read(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
void write(const std::string& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f << s;
}

// Points on a line: d(i, j) = |i - j| / n; returns peak at candidate 2n/3.
std::string line_matrix(int n) {
  std::string s = "# test matrix\n";
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) s += (j ? ", " : "") + std::to_string(std::abs(i - j) / double(n));
    s += "\n";
  }
  return s;
}
double true_return(int c, int n) { return 1000.0 - 3000.0 * std::pow((c - 2.0 * n / 3) / n, 2); }

SessionSpec matrix_spec(int n, std::uint64_t seed = 7) {
  SessionSpec s;
  s.n = n;
  s.seed = seed;
  s.distances_text = line_matrix(n);
  s.distances = parse_distances(s.distances_text, "test", n);
  return s;
}

TellInput tell_of(int c, std::vector<double> returns, std::optional<std::string> id = std::nullopt) {
  TellInput t;
  t.candidate = c;
  t.evaluation = select::Evaluation::from_returns(std::move(returns));
  t.id = std::move(id);
  t.transitions = 1000;
  return t;
}

}  // namespace

TEST(Journal, RecordsRoundTripWithChecksums) {
  std::string bytes;
  for (int i = 0; i < 5; ++i)
    bytes += encode_record({{"seq", i}, {"type", "tell"}, {"x", 0.1 * i}, {"s", "a\"b\n"}});
  auto c = parse_journal(bytes, "mem");
  ASSERT_EQ(c.records.size(), 5u);
  EXPECT_FALSE(c.tail.bad);
  EXPECT_EQ(c.good_bytes, static_cast<std::int64_t>(bytes.size()));
  EXPECT_DOUBLE_EQ(c.records[3].body["x"].get<double>(), 0.3);
  EXPECT_EQ(c.records[4].body["s"], "a\"b\n");
  EXPECT_FALSE(c.records[0].body.contains("crc32"));
  EXPECT_EQ(crc32("123456789"), 0xCBF43926u);  // the standard CRC-32 check value
}

TEST(Journal, EveryTruncationOfTheLastRecordIsATornTailNeverUsed) {
  std::string head;
  for (int i = 0; i < 3; ++i) head += encode_record({{"seq", i}, {"v", i}});
  std::string last = encode_record({{"seq", 3}, {"v", 3}});
  for (std::size_t cut = 1; cut + 1 < last.size(); ++cut) {
    auto c = parse_journal(head + last.substr(0, cut), "mem");
    ASSERT_EQ(c.records.size(), 3u) << "cut " << cut;
    EXPECT_TRUE(c.tail.bad);
    EXPECT_EQ(c.good_bytes, static_cast<std::int64_t>(head.size()));
  }
  // Only the newline missing: the checksum proves the record whole, so it is kept.
  auto c = parse_journal(head + last.substr(0, last.size() - 1), "mem");
  ASSERT_EQ(c.records.size(), 4u);
  EXPECT_FALSE(c.tail.bad);
  EXPECT_TRUE(c.missing_newline);
  EXPECT_EQ(c.records[3].body["v"], 3);
}

// A whole last record without its newline is kept by a reader and by repair,
// and the next append completes its line first: every line is a record.
TEST(Journal, AWholeLastRecordWithoutItsNewlineIsKeptAndCompleted) {
  const std::string dir = temp_dir("no-newline");
  fs::create_directories(dir);
  const std::string jp = dir + "/journal.jsonl";
  std::string text;
  for (int i = 0; i < 3; ++i) text += encode_record({{"seq", i}, {"v", i}});
  write(jp, text.substr(0, text.size() - 1));
  EXPECT_TRUE(repair_journal(jp).bad.empty());
  {
    auto j = Journal::open(jp, Journal::Mode::write);
    EXPECT_EQ(j.contents().records.size(), 3u);
    j.append({{"v", 3}});
  }
  EXPECT_EQ(read(jp), text + encode_record({{"seq", 3}, {"v", 3}}));
  auto j = Journal::open(jp, Journal::Mode::read);
  EXPECT_EQ(j.contents().records.size(), 4u);
  EXPECT_FALSE(j.contents().missing_newline);
  fs::remove_all(dir);
}

TEST(Journal, EveryFlippedByteIsDetected) {
  std::string head = encode_record({{"seq", 0}, {"v", "init"}});
  std::string last = encode_record({{"seq", 1}, {"returns", {1.5, 2.5}}, {"candidate", 4}});
  for (std::size_t k = 0; k + 1 < last.size(); ++k) {  // (the newline is the record boundary)
    std::string bad = last;
    bad[k] = static_cast<char>(bad[k] ^ 0x04);
    // A complete last record that fails its check is corruption (it may have
    // been acknowledged), not a torn write: an error naming the repair command.
    try {
      parse_journal(head + bad, "mem");
      ADD_FAILURE() << "byte " << k << ": accepted";
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find("boms select repair"), std::string::npos) << e.what();
    }
    // The same damage before the end is an error too.
    EXPECT_THROW(parse_journal(head + bad + encode_record({{"seq", 2}}), "mem"), IoError) << "byte " << k;
  }
}

TEST(Journal, RepairMovesBadRecordsAsideAndKeepsTheRest) {
  const std::string dir = temp_dir("repair");
  fs::create_directories(dir);
  const std::string jp = dir + "/journal.jsonl";
  std::string good[4];
  for (int i = 0; i < 4; ++i) good[i] = encode_record({{"seq", i}, {"v", i}});
  std::string flipped = good[2];
  flipped[10] = static_cast<char>(flipped[10] ^ 0x04);
  // Damage in the middle (record 2) and a complete last record with a bad checksum.
  std::string last = encode_record({{"seq", 4}, {"v", 4}});
  last[8] = static_cast<char>(last[8] ^ 0x01);
  write(jp, good[0] + good[1] + flipped + good[3] + last);
  EXPECT_THROW(Journal::open(jp, Journal::Mode::read), IoError);
  auto r = repair_journal(jp);
  ASSERT_EQ(r.bad.size(), 2u);
  EXPECT_EQ(r.bad[0].line, 3);
  EXPECT_EQ(r.bad[1].line, 5);
  EXPECT_EQ(r.kept, 3);
  EXPECT_EQ(r.renumbered, 1);  // record 3 becomes seq 2
  EXPECT_EQ(read(r.bad[0].aside), flipped);
  EXPECT_EQ(read(r.bad[1].aside), last);
  {
    auto j = Journal::open(jp, Journal::Mode::read);
    ASSERT_EQ(j.contents().records.size(), 3u);
    EXPECT_FALSE(j.contents().tail.bad);
    EXPECT_EQ(j.contents().records[2].body["v"], 3);
  }
  // Nothing to do on an intact journal; an unreadable first record cannot be repaired.
  EXPECT_TRUE(repair_journal(jp).bad.empty());
  EXPECT_EQ(repair_journal(jp).renumbered, 0);
  // A line deleted in the middle: every later record is intact and kept,
  // renumbered to close the gap (sed -i 7d on a 13-record journal).
  std::string journal;
  for (int i = 0; i < 13; ++i) journal += i == 6 ? "" : encode_record({{"seq", i}, {"v", i}});
  write(jp, journal);
  EXPECT_THROW(Journal::open(jp, Journal::Mode::read), IoError);
  r = repair_journal(jp);
  EXPECT_TRUE(r.bad.empty());
  EXPECT_EQ(r.kept, 12);
  EXPECT_EQ(r.renumbered, 6);
  {
    auto j = Journal::open(jp, Journal::Mode::read);
    ASSERT_EQ(j.contents().records.size(), 12u);
    EXPECT_EQ(j.contents().records[6].body["v"], 7);
  }
  // A duplicated line (seq not after the last kept) is moved aside.
  write(jp, good[0] + good[1] + good[1] + good[2]);
  r = repair_journal(jp);
  ASSERT_EQ(r.bad.size(), 1u);
  EXPECT_EQ(r.bad[0].line, 3);
  EXPECT_EQ(r.kept, 3);
  std::string bad_init = good[0];
  bad_init[5] = static_cast<char>(bad_init[5] ^ 0x02);
  write(jp, bad_init + good[1]);
  EXPECT_THROW(repair_journal(jp), IoError);
  fs::remove_all(dir);
}

TEST(Journal, MissingOrReorderedRecordsAreErrors) {
  std::string a = encode_record({{"seq", 0}}), b = encode_record({{"seq", 1}}),
              c = encode_record({{"seq", 2}});
  EXPECT_THROW(parse_journal(a + c + b, "mem"), IoError);
  try {
    parse_journal(a + c + encode_record({{"seq", 3}}), "j.jsonl");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("j.jsonl:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("out of order"), std::string::npos) << e.what();
  }
}

TEST(DistanceFile, MatrixAndRowForms) {
  auto m = parse_distances("# c\n0, 1 2\n1 0 3 # tail\n\n2,3,0\n", "m");
  ASSERT_TRUE(m.full);
  EXPECT_EQ(m.n, 3);
  EXPECT_DOUBLE_EQ((*m.full)(1, 2), 3.0);
  auto r = parse_distances("2: 0.5 1 0\n0: 0 1 2\n", "r");
  EXPECT_FALSE(r.full);
  EXPECT_EQ(r.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(r.rows.at(2)[0], 0.5);
  EXPECT_THROW(parse_distances("0 1\n1 0\n", "m", 3), InputError);  // manifest says 3
  EXPECT_THROW(parse_distances("0 1\n1 nan\n", "m"), InputError);
  EXPECT_THROW(parse_distances("0 -1\n1 0\n", "m"), InputError);
  EXPECT_THROW(parse_distances("0 1\n1 0.5\n", "m"), InputError);      // d(i, i) != 0
  EXPECT_THROW(parse_distances("0 1\n1: 1 0\n", "m"), InputError);     // mixed forms
  EXPECT_THROW(parse_distances("0: 0 1\n0: 0 1\n", "m"), InputError);  // duplicate row
  EXPECT_THROW(parse_distances("\n# nothing\n", "m"), InputError);
}

TEST(Session, NextIsStableAcrossCallsAndProcessesUntilATell) {
  const std::string dir = temp_dir("stable");
  Session::create(dir, matrix_spec(20));
  int first;
  {
    auto s = Session::open(dir, Journal::Mode::write);
    first = s.next();
    EXPECT_EQ(s.next(), first);
  }
  int second;
  {
    auto s = Session::open(dir, Journal::Mode::write);
    EXPECT_EQ(s.next(), first);  // a new process gives the same answer
    s.tell(tell_of(first, {true_return(first, 20), true_return(first, 20) + 5}));
    second = s.next();
  }
  auto again = Session::open(dir, Journal::Mode::read);
  EXPECT_EQ(again.pending(), second);
  EXPECT_THROW(Session::create(dir, matrix_spec(20)), InputError);  // never overwrites
  fs::remove_all(dir);
}

// init is atomic: a refused init (a non-UTF-8 byte in its provenance) leaves
// no folder; a killed init's hidden temporary folder does not block the next
// one and is removed by it; of two inits racing on one folder exactly one
// succeeds, the other is refused as bad input, and the session opens with
// the winner's distances (checksum intact); an init into a folder holding
// other files adds its files and keeps those.
TEST(Session, InitIsAtomicAndOneOfTwoRacingInitsWins) {
  const std::string dir = temp_dir("atomic-init");
  auto bad = matrix_spec(5);
  bad.provenance["distances_file"] = std::string("d\xff.txt");
  EXPECT_THROW(Session::create(dir, bad), InputError);
  EXPECT_FALSE(fs::exists(dir)) << "a refused init left a folder";

  const fs::path parent = fs::path(dir).parent_path();
  const fs::path stale = parent / ("." + fs::path(dir).filename().string() + ".init-999999");
  fs::create_directories(stale);
  write((stale / "journal.jsonl").string(), "{\"type\": \"init\"");  // a killed init's torn journal
  Session::create(dir, matrix_spec(5));
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_EQ(Session::open(dir, Journal::Mode::read).n(), 5);
  fs::remove_all(dir);

  for (int round = 0; round < 20; ++round) {
    fs::remove_all(dir);
    int won = 0, refused = 0;
    auto one = [&](int n) {
      try {
        Session::create(dir, matrix_spec(n));
        ++won;
      } catch (const InputError&) {
        ++refused;
      }
    };
    std::thread a(one, 6), b(one, 7);
    a.join();
    b.join();
    ASSERT_EQ(won, 1) << "round " << round;
    ASSERT_EQ(refused, 1) << "round " << round;
    const auto s = Session::open(dir, Journal::Mode::read);  // distances match their checksum
    EXPECT_TRUE(s.n() == 6 || s.n() == 7);
    for (const auto& e : fs::directory_iterator(parent))
      EXPECT_EQ(e.path().filename().string().find(".init-" + std::to_string(::getpid())), std::string::npos)
          << e.path();
  }
  fs::remove_all(dir);
  fs::create_directories(dir);
  write(dir + "/notes.txt", "mine");
  Session::create(dir, matrix_spec(4));
  EXPECT_EQ(read(dir + "/notes.txt"), "mine");
  EXPECT_EQ(Session::open(dir, Journal::Mode::read).n(), 4);
  EXPECT_THROW(Session::create(dir, matrix_spec(4)), InputError);
  fs::remove_all(dir);
}

// A record whose checksum holds but whose content is impossible given the
// records before it (a tell of candidate 919 of 10, then a repeated id)
// makes the session unopenable; repair_session moves each aside, keeps the
// rest, and the session opens with the tells it had.
TEST(Session, RepairMovesAsideIntactRecordsTheSessionRefuses) {
  const std::string dir = temp_dir("impossible");
  Session::create(dir, matrix_spec(10));
  {
    auto s = Session::open(dir, Journal::Mode::write);
    s.tell(tell_of(1, {1, 2}));
    s.tell(tell_of(2, {3, 4}));
  }
  const std::string jp = (fs::path(dir) / Session::kJournal).string();
  auto j = Journal::open(jp, Journal::Mode::read).contents();
  json last = j.records.back().body;  // a tell
  ASSERT_EQ(last["type"], "tell");
  json bad = last;
  bad["seq"] = static_cast<std::int64_t>(j.records.size());
  bad["candidate"] = 919;
  bad["id"] = "impossible";
  json dup = last;
  dup["seq"] = static_cast<std::int64_t>(j.records.size() + 1);  // the same id as the last tell
  json fine = last;
  fine["seq"] = static_cast<std::int64_t>(j.records.size() + 2);
  fine["candidate"] = 3;
  fine["id"] = "after";
  write(jp, read(jp) + encode_record(bad) + encode_record(dup) + encode_record(fine));
  EXPECT_THROW(Session::open(dir, Journal::Mode::read), IoError);
  const auto r = repair_session(dir);
  ASSERT_EQ(r.bad.size(), 2u);
  EXPECT_NE(r.bad[0].reason.find("the session refuses it"), std::string::npos) << r.bad[0].reason;
  EXPECT_EQ(r.missing, 0) << "a record moved aside is reported once, as bad, not also as missing";
  EXPECT_EQ(Session::open(dir, Journal::Mode::read).selector().n_tells(),
            3);  // the two tells and the one after
  EXPECT_TRUE(repair_session(dir).bad.empty());
  fs::remove_all(dir);
}

// kill -9 during init and during repair, 100 rounds each: afterwards the
// folder holds either no session (and a new init succeeds) or a complete one
// that opens; a repair killed midway loses no record it had kept.
TEST(Session, KilledInitsAndRepairsLeaveNothingOrAWholeSession) {
  std::mt19937 rng(11);
  const std::string dir = temp_dir("killed-init");
  int complete = 0, empty = 0;
  for (int round = 0; round < 100; ++round) {
    fs::remove_all(dir);
    const pid_t pid = ::fork();
    if (pid == 0) {
      try {
        Session::create(dir, matrix_spec(40));
      } catch (...) {
        ::_exit(1);
      }
      ::_exit(0);
    }
    ::usleep(std::uniform_int_distribution<int>(0, 15000)(rng));
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    if (fs::exists(fs::path(dir) / Session::kJournal)) {
      EXPECT_EQ(Session::open(dir, Journal::Mode::read).n(), 40) << "round " << round;
      ++complete;
    } else {
      Session::create(dir, matrix_spec(40));  // nothing blocks a new init
      ++empty;
    }
  }
  std::printf("killed inits: %d left a complete session, %d none (then init succeeded)\n", complete, empty);
  // Repairs of a journal with a damaged middle record, killed at random: every
  // intact tell survives (in the journal, or moved aside with nothing lost).
  int survived = 0;
  for (int round = 0; round < 100; ++round) {
    fs::remove_all(dir);
    Session::create(dir, matrix_spec(10));
    {
      auto s = Session::open(dir, Journal::Mode::write);
      for (int c = 0; c < 6; ++c) s.tell(tell_of(c, {double(c), double(c) + 1}));
    }
    const std::string jp = (fs::path(dir) / Session::kJournal).string();
    std::string bytes = read(jp);
    const std::size_t third = bytes.find('\n', bytes.find('\n', bytes.find('\n') + 1) + 1) + 5;
    bytes[third] = static_cast<char>(bytes[third] ^ 0x04);  // damage one record in the middle
    write(jp, bytes);
    const pid_t pid = ::fork();
    if (pid == 0) {
      try {
        repair_session(dir);
      } catch (...) {
        ::_exit(1);
      }
      ::_exit(0);
    }
    ::usleep(std::uniform_int_distribution<int>(0, 3000)(rng));
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    repair_session(dir);  // finish what the killed one started
    const auto s = Session::open(dir, Journal::Mode::read);
    EXPECT_GE(s.selector().n_tells(), 5) << "round " << round;  // at most the damaged tell is gone
    survived += s.selector().n_tells() >= 5;
  }
  EXPECT_EQ(survived, 100);
  fs::remove_all(dir);
}

TEST(Session, ASecondWriterWaitsForTheLockThenTimesOutClearly) {
  const std::string dir = temp_dir("lock");
  Session::create(dir, matrix_spec(5));
  auto holder = Session::open(dir, Journal::Mode::write);
  set_lock_timeout(0.2);
  try {
    Session::open(dir, Journal::Mode::read);
    FAIL() << "opened a session another writer holds";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("locked"), std::string::npos) << e.what();
  }
  set_lock_timeout(600);
  fs::remove_all(dir);
}

TEST(Session, ReplayReproducesTheInMemorySelectorExactly) {
  const int n = 25;
  const std::string dir = temp_dir("replay");
  Session::create(dir, matrix_spec(n, 11));
  auto spec = matrix_spec(n, 11);
  select::BomsSelector ref(n, select::preset("paper"), core::Rng(11).derive("select"), spec.distances->full);
  for (int t = 0; t < 8; ++t) {
    auto s = Session::open(dir, Journal::Mode::write);
    int c = s.next();
    ASSERT_EQ(c, ref.ask()) << "iteration " << t;
    std::vector<double> r{true_return(c, n) + t, true_return(c, n) - t - 1};
    s.tell(tell_of(c, r));
    ref.tell(c, select::Evaluation::from_returns(r));
  }
  auto s = Session::open(dir, Journal::Mode::read);
  auto a = s.selector().posterior(), b = ref.posterior();
  EXPECT_EQ((a.mean - b.mean).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((a.sd - b.sd).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(s.episodes(), 16);
  EXPECT_EQ(s.transitions(), 8000);
  auto sum = s.summary();
  EXPECT_EQ(sum["tells"], 8);
  EXPECT_EQ(sum["best"]["candidate"], ref.recommend().candidate);
  fs::remove_all(dir);
}

// A preset's meaning is fixed for a session by the generation in its init
// record: a `tuned` journal written before the field existed (preset generation 1,
// no scores) reopens as generation 1, without the covariate, and asks what
// that selector asks; a new `tuned` session without scores is refused at
// init; a generation from a newer boms is refused with the field named.
// A session made from a resolved configuration (a profile's [select]) keeps
// every key of it in the init record and reopens with exactly it, even when
// the record names another preset.
TEST(Session, ReopensWithTheResolvedConfigurationItWasMadeWith) {
  const int n = 8;
  const std::string dir = temp_dir("resolved");
  SessionSpec spec = matrix_spec(n, 2);
  select::BomsConfig cfg = select::preset("paper");
  cfg.kernel = select::KernelType::matern12;
  cfg.lengthscale = 0.7;
  cfg.acquisition.beta_scale = 0.2;
  cfg.recommend = select::RecommendMode::posterior_mean;
  spec.config = cfg;
  spec.preset = "authors";  // a label only: the resolved config wins
  Session::create(dir, spec);
  {
    auto s = Session::open(dir, Journal::Mode::write);
    EXPECT_EQ(s.selector().config(), cfg);
    EXPECT_EQ(s.init().at("config_toml").get<std::string>(), select::config_to_toml(cfg));
    s.tell(tell_of(s.next(), {1.0, 2.0}));
  }
  auto again = Session::open(dir, Journal::Mode::read);
  EXPECT_EQ(again.selector().config(), cfg);
  EXPECT_EQ(again.tells().size(), 1u);
  fs::remove_all(dir);
}

TEST(Session, APresetKeepsTheMeaningItHadWhenTheSessionWasMade) {
  const int n = 12;
  const std::string dir = temp_dir("generation");
  SessionSpec spec = matrix_spec(n, 5);
  spec.preset = "tuned";
  EXPECT_THROW(Session::create(dir, spec), InputError);  // generation 2 needs the scores
  EXPECT_FALSE(fs::exists(dir + "/journal.jsonl"));
  spec.scores = std::vector<double>(n, 0.0);
  for (int j = 0; j < n; ++j) (*spec.scores)[j] = -0.01 * j;
  Session::create(dir, spec);
  const std::string jp = dir + "/journal.jsonl";
  const std::string first = read(jp).substr(0, read(jp).find('\n') + 1);
  json init = json::parse(first);
  EXPECT_EQ(init.at("preset_generation"), select::kPresetGeneration);
  auto rewrite = [&](const json& body) {
    json b = body;
    b.erase("crc32");
    write(jp, encode_record(b));
    fs::remove(jp + ".acked");  // a session made before 0.3 has no count of acknowledged records
  };
  init.erase("preset_generation");  // as written before the field existed
  init["config_toml"] = "";         // and with the user's table (none), not the resolved config
  init["scores"] = nullptr;
  rewrite(init);
  select::BomsSelector ref(n, select::preset("tuned", 1), core::Rng(5).derive("select"),
                           spec.distances->full);
  for (int t = 0; t < 4; ++t) {
    auto s = Session::open(dir, Journal::Mode::write);
    const int c = s.next();
    ASSERT_EQ(c, ref.ask()) << "iteration " << t;
    std::vector<double> r{true_return(c, n), true_return(c, n) - 1};
    s.tell(tell_of(c, r));
    ref.tell(c, select::Evaluation::from_returns(r));
  }
  EXPECT_DOUBLE_EQ(select::preset("tuned", 1).score_prior, 0.0);
  init["preset_generation"] = select::kPresetGeneration + 1;
  rewrite(init);
  try {
    Session::open(dir, Journal::Mode::read);
    ADD_FAILURE() << "a journal of a newer preset generation opened";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("preset_generation"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// A distance file whose RBF kernel is indefinite on the evaluated candidates
// (d(0,1) = d(1,2) ~ 0, d(0,2) = 50, lengthscale 1): the session goes on with
// the clipped kernel and says so in its summary.
TEST(Session, IndefiniteKernelIsClippedAndReported) {
  const std::string dir = temp_dir("clip");
  SessionSpec spec;
  spec.n = 3;
  spec.seed = 3;
  spec.distances_text = "0 0.001 50\n0.001 0 0.001\n50 0.001 0\n";
  spec.distances = parse_distances(spec.distances_text, "test", 3);
  spec.config =
      boms::select::config_from_text("[select]\nlengthscale_mode = \"fixed\"\nlengthscale = 1.0\n", "test");
  Session::create(dir, spec);
  auto s = Session::open(dir, Journal::Mode::write);
  for (int c = 0; c < 3; ++c) s.tell(tell_of(c, {10.0 * c, 10.0 * c + 2}));
  auto sum = s.summary();
  ASSERT_TRUE(sum.contains("kernel_clipped")) << sum.dump();
  EXPECT_NEAR(sum["kernel_clipped"]["smallest_eigenvalue_removed"].get<double>(), 1.0 - std::sqrt(2.0), 1e-3);
  EXPECT_EQ(sum["tells"], 3);
  fs::remove_all(dir);
}

TEST(Session, DuplicateTellsAreRefusedAndWriteNothing) {
  const std::string dir = temp_dir("dup");
  Session::create(dir, matrix_spec(10));
  auto s = Session::open(dir, Journal::Mode::write);
  s.tell(tell_of(3, {10, 12}));
  const auto size = fs::file_size(fs::path(dir) / Session::kJournal);
  EXPECT_THROW(s.tell(tell_of(3, {10, 12})), DuplicateTell);
  EXPECT_EQ(fs::file_size(fs::path(dir) / Session::kJournal), size);
  s.tell(tell_of(3, {10, 12}, "second-run"));  // distinct by id
  EXPECT_THROW(s.tell(tell_of(4, {1, 2}, "second-run")), DuplicateTell);
  EXPECT_EQ(s.selector().records()[3].tells, 2);
  fs::remove_all(dir);
}

TEST(Session, RowsComeFromTheFileOrTheTellAndAreJournaled) {
  const std::string dir = temp_dir("rows");
  SessionSpec spec;
  spec.n = 4;
  spec.distances_text = "1: 1 0 1 2\n";
  spec.distances = parse_distances(spec.distances_text, "t", 4);
  Session::create(dir, spec);
  {
    auto s = Session::open(dir, Journal::Mode::write);
    EXPECT_FALSE(s.needs_row(1));
    EXPECT_TRUE(s.needs_row(2));
    s.tell(tell_of(1, {5.0}));
    EXPECT_THROW(s.tell(tell_of(2, {7.0})), InputError);  // no row for 2
    auto t = tell_of(2, {7.0});
    t.row = Eigen::Vector4d(2, 1, 0, 1);
    s.tell(t);
  }
  auto s = Session::open(dir, Journal::Mode::read);
  EXPECT_EQ(s.selector().n_tells(), 2);
  EXPECT_NEAR(s.selector().posterior().mean[2], 7.0, 0.05);  // the row told with candidate 2 was replayed
  EXPECT_NEAR(s.selector().posterior().mean[1], 5.0, 0.05);
  // A changed distance file is detected.
  write((fs::path(dir) / Session::kDistances).string(), "1: 1 0 1 3\n");
  EXPECT_THROW(Session::open(dir, Journal::Mode::read), IoError);
  fs::remove_all(dir);
}

TEST(Session, TornLastRecordIsReportedIgnoredAndMovedAside) {
  const std::string dir = temp_dir("torn");
  Session::create(dir, matrix_spec(10));
  {
    auto s = Session::open(dir, Journal::Mode::write);
    s.tell(tell_of(1, {1, 2}));
    s.tell(tell_of(2, {3, 4}));
  }
  const std::string jp = (fs::path(dir) / Session::kJournal).string();
  // A third tell cut off by a crash before it was acknowledged: half its line.
  write(jp, read(jp) + "{\"seq\":3,\"type\":\"tell\",\"candidate\":4,\"ret");
  {
    auto s = Session::open(dir, Journal::Mode::read);
    EXPECT_TRUE(s.tail().bad);
    EXPECT_EQ(s.selector().n_tells(), 2);
  }
  {
    auto s = Session::open(dir, Journal::Mode::write);
    s.tell(tell_of(4, {5, 6}));  // the user re-tells it: accepted, the torn one was never used
  }
  auto s = Session::open(dir, Journal::Mode::read);
  EXPECT_FALSE(s.tail().bad);
  EXPECT_EQ(s.selector().n_tells(), 3);
  bool aside = false;
  for (auto& e : fs::directory_iterator(dir))
    aside |= e.path().filename().string().rfind("journal.jsonl.bad-", 0) == 0;
  EXPECT_TRUE(aside);
  fs::remove_all(dir);
}

// Acknowledged records cut off the end of the journal (a truncation, an older
// copy put back) are not taken for a torn write: the count of acknowledged
// records beside the journal says how many are missing, the session refuses
// to open naming them and `repair`, and repair goes on from what is left.
TEST(Session, AcknowledgedRecordsCutOffTheEndAreReportedNotIgnored) {
  for (const bool mid_record : {false, true}) {
    const std::string dir = temp_dir(mid_record ? "cut-mid" : "cut-whole");
    Session::create(dir, matrix_spec(10));
    {
      auto s = Session::open(dir, Journal::Mode::write);
      for (int c = 1; c <= 4; ++c) s.tell(tell_of(c, {1.0 * c, 2.0 * c}));
    }
    const std::string jp = (fs::path(dir) / Session::kJournal).string();
    const std::string bytes = read(jp);
    std::size_t cut = bytes.size() - 1;  // the last two tells: whole lines, or one and a half
    for (int k = 0; k < 2; ++k) cut = bytes.rfind('\n', cut - 1);
    write(jp, bytes.substr(0, cut + 1 + (mid_record ? 20 : 0)));
    try {
      Session::open(dir, Journal::Mode::read);
      ADD_FAILURE() << "a journal missing two acknowledged tells was opened";
    } catch (const IoError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("5 records"), std::string::npos) << m;
      EXPECT_NE(m.find("3..4 are lost"), std::string::npos) << m;
      EXPECT_NE(m.find("repair"), std::string::npos) << m;
    }
    const auto rep = repair_session(dir);
    EXPECT_EQ(rep.kept, 3);
    EXPECT_EQ(rep.missing + static_cast<std::int64_t>(rep.bad.size()), 2) << "each lost tell reported";
    EXPECT_EQ(rep.bad.size(), mid_record ? 1u : 0u);
    auto s = Session::open(dir, Journal::Mode::write);
    EXPECT_EQ(s.selector().n_tells(), 2);
    s.tell(tell_of(5, {1, 2}));  // and it goes on
    fs::remove_all(dir);
  }
}

// Kill the writer at random points, hundreds of times: inside the journal
// writer (before the write, with half a line written, after the write but
// before fsync, after fsync but before the acknowledgment) and by SIGKILL
// from outside at random moments. After each death: reopen, every
// acknowledged evaluation is there, and the session continues.
TEST(Session, CrashInjectionLosesNoAcknowledgedEvaluation) {
  const int n = 30, rounds = 300;
  const std::string dir = temp_dir("crash");
  Session::create(dir, matrix_spec(n, 3));
  std::mt19937_64 rng(2026);
  std::set<std::string> acked;
  int killed_inside = 0, killed_outside = 0, torn_seen = 0;
  for (int round = 0; round < rounds; ++round) {
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const bool outside = round % 3 == 2;
    const std::uint64_t child_seed = rng();
    pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(fds[0]);
      std::mt19937_64 r(child_seed);
      if (!outside)
        set_fault_hook([&r](FaultPoint, const std::string&) {
          if (r() % 7 == 0) ::_exit(9);  // die here, mid-operation
        });
      try {
        auto s = Session::open(dir, Journal::Mode::write);
        for (int k = 0; k < 20; ++k) {
          int c = s.next();
          std::string id = "r" + std::to_string(round) + "-" + std::to_string(k);
          s.tell(tell_of(c, {true_return(c, n) + k, true_return(c, n) - k}, id));
          std::string ack = id + "\n";  // acknowledged only after tell returned
          if (::write(fds[1], ack.data(), ack.size()) < 0) ::_exit(3);
        }
      } catch (...) {
        ::_exit(4);
      }
      ::_exit(0);
    }
    ::close(fds[1]);
    if (outside) {
      ::usleep(static_cast<useconds_t>(rng() % 20000));
      ::kill(pid, SIGKILL);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    // Only three endings are expected: finished (0), died at an injected point (9), SIGKILLed.
    const bool expected_end = (WIFEXITED(status) && (WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 9)) ||
                              (WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    ASSERT_TRUE(expected_end) << "child ended with status " << status << " in round " << round;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 9) ++killed_inside;
    if (WIFSIGNALED(status)) ++killed_outside;
    std::string buf;
    char tmp[4096];
    for (ssize_t got; (got = ::read(fds[0], tmp, sizeof tmp)) > 0;) buf.append(tmp, got);
    ::close(fds[0]);
    for (std::size_t p = 0, q; (q = buf.find('\n', p)) != std::string::npos; p = q + 1)
      acked.insert(buf.substr(p, q - p));
    // Reopen and check.
    auto s = Session::open(dir, Journal::Mode::write);
    torn_seen += s.tail().bad;
    std::set<std::string> present;
    auto contents = parse_journal(read((fs::path(dir) / Session::kJournal).string()), "journal");
    for (const auto& rec : contents.records)
      if (rec.body["type"] == "tell") present.insert(rec.body["id"].get<std::string>());
    for (const auto& id : acked)
      ASSERT_TRUE(present.count(id)) << "acknowledged evaluation " << id << " lost in round " << round;
    ASSERT_EQ(static_cast<std::size_t>(s.selector().n_tells()), present.size());
    // ...and the session continues.
    int c = s.next();
    s.tell(tell_of(c, {true_return(c, n)}, "parent-" + std::to_string(round)));
    acked.insert("parent-" + std::to_string(round));
  }
  RecordProperty("killed_inside", killed_inside);
  RecordProperty("killed_outside", killed_outside);
  std::printf(
      "crash injection: %d rounds, %d killed inside the writer, %d by SIGKILL, %d torn tails, %zu acked\n",
      rounds, killed_inside, killed_outside, torn_seen, acked.size());
  EXPECT_GT(killed_inside, 100);
  EXPECT_GT(killed_outside, 20);
  EXPECT_GT(torn_seen, 10);
  fs::remove_all(dir);
}

TEST(Session, ParallelTellsSerializeNoneLostOrDuplicated) {
  const int n = 40, writers = 6, each = 15;
  const std::string dir = temp_dir("concurrent");
  Session::create(dir, matrix_spec(n, 5));
  std::vector<pid_t> pids;
  for (int w = 0; w < writers; ++w) {
    pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      try {
        for (int k = 0; k < each; ++k) {
          auto s = Session::open(dir, Journal::Mode::write);  // one command per tell, like the CLI
          int c = (w * each + k) % n;
          s.tell(tell_of(c, {true_return(c, n) + w, true_return(c, n) + k},
                         "w" + std::to_string(w) + "-" + std::to_string(k)));
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "writer %d: %s\n", w, e.what());
        ::_exit(1);
      }
      ::_exit(0);
    }
    pids.push_back(pid);
  }
  for (pid_t p : pids) {
    int st = 0;
    ::waitpid(p, &st, 0);
    ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
  }
  auto s = Session::open(dir, Journal::Mode::read);
  EXPECT_FALSE(s.tail().bad);
  EXPECT_EQ(s.selector().n_tells(), writers * each);
  std::set<std::string> ids;
  for (const auto& r : parse_journal(read((fs::path(dir) / Session::kJournal).string()), "j").records)
    if (r.body["type"] == "tell") {
      EXPECT_TRUE(ids.insert(r.body["id"].get<std::string>()).second);
    }
  EXPECT_EQ(ids.size(), static_cast<std::size_t>(writers * each));
  fs::remove_all(dir);
}
