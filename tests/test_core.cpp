#include <fcntl.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "core/claim.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "core/log.hpp"
#include "core/process.hpp"
#include "core/progress.hpp"
#include "core/rng.hpp"
#include "core/streams.hpp"

using namespace boms;

TEST(Error, MessageSaysWhereExpectedFound) {
  InputError e("file.toml: key 'x'", "a number", "a string");
  EXPECT_STREQ(e.what(), "file.toml: key 'x': expected a number, found a string");
  EXPECT_EQ(e.where(), "file.toml: key 'x'");
  EXPECT_THROW(require(false, "w", "e", "f"), InputError);
  EXPECT_NO_THROW(require(true, "w", "e", "f"));
}

// Provenance paths: relative ones stay, ones under the working folder become
// relative to it, ones under $HOME become "~/...", the rest are kept.
TEST(Files, ReadablePathDropsTheMachinesPrefixes) {
  namespace fs = std::filesystem;
  const std::string cwd = fs::current_path().string();
  EXPECT_EQ(boms::core::readable_path("configs/profiles/small.toml"), "configs/profiles/small.toml");
  EXPECT_EQ(boms::core::readable_path(""), "");
  EXPECT_EQ(boms::core::readable_path(cwd + "/runs/x/manifest.json"), "runs/x/manifest.json");
  EXPECT_EQ(boms::core::readable_path(cwd + "/runs/../configs/a.toml"), "configs/a.toml");
  EXPECT_EQ(boms::core::readable_path(cwd), ".");
  const char* old = std::getenv("HOME");
  const std::string saved = old ? old : "";
  ::setenv("HOME", "/nonexistent-home-for-test", 1);
  EXPECT_EQ(boms::core::readable_path("/nonexistent-home-for-test/.cache/boms/d.hdf5"),
            "~/.cache/boms/d.hdf5");
  EXPECT_EQ(boms::core::readable_path("/nonexistent-home-for-testX/d.hdf5"),
            "/nonexistent-home-for-testX/d.hdf5");
  EXPECT_EQ(boms::core::readable_path("/opt/data/d.hdf5"), "/opt/data/d.hdf5");
  if (old)
    ::setenv("HOME", saved.c_str(), 1);
  else
    ::unsetenv("HOME");
}

// commit_file / commit_folder: the new content replaces the old whole; a
// target that cannot be replaced is an IoError naming it, and the
// temporary is gone either way.
TEST(Files, CommitReplacesWholeAndCleansUp) {
  namespace fs = std::filesystem;
  const fs::path d = fs::path(BOMS_BINARY_DIR) / "test_tmp" / "commit";
  fs::remove_all(d);
  fs::create_directories(d);
  const auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  core::write_file_atomic((d / "a.txt").string(), "old\n");
  std::ofstream(d / "a.tmp") << "new\n";
  core::commit_file((d / "a.tmp").string(), (d / "a.txt").string());
  EXPECT_EQ(slurp(d / "a.txt"), "new\n");
  EXPECT_FALSE(fs::exists(d / "a.tmp"));
  fs::create_directories(d / "folder" / "inside");
  std::ofstream(d / "b.tmp") << "x";
  try {
    core::commit_file((d / "b.tmp").string(), (d / "folder").string());
    ADD_FAILURE() << "a file renamed over a folder";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("folder"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(d / "b.tmp"));
  EXPECT_THROW(core::write_file_atomic((d / "folder").string(), "x"), IoError);
  // A folder: the old one's files are gone, the new one's are there.
  fs::create_directories(d / "ckpt");
  std::ofstream(d / "ckpt" / "old.pt") << "1";
  fs::create_directories(d / "ckpt.tmp" / "sub");
  std::ofstream(d / "ckpt.tmp" / "new.pt") << "2";
  std::ofstream(d / "ckpt.tmp" / "sub" / "deep.pt") << "3";
  core::commit_folder((d / "ckpt.tmp").string(), (d / "ckpt").string());
  EXPECT_FALSE(fs::exists(d / "ckpt" / "old.pt"));
  EXPECT_EQ(slurp(d / "ckpt" / "new.pt"), "2");
  EXPECT_EQ(slurp(d / "ckpt" / "sub" / "deep.pt"), "3");
  EXPECT_FALSE(fs::exists(d / "ckpt.tmp"));
}

// lock_fd: an exclusive lock excludes every other, shared ones coexist, a
// bounded wait gives up, and FileClaim goes through it.
TEST(Files, LockFdExcludesAndWaitsBoundedly) {
  namespace fs = std::filesystem;
  const fs::path d = fs::path(BOMS_BINARY_DIR) / "test_tmp" / "lock";
  fs::create_directories(d);
  const std::string p = (d / "f").string();
  std::ofstream(p) << "x";
  const int a = ::open(p.c_str(), O_RDWR), b = ::open(p.c_str(), O_RDWR);
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  EXPECT_TRUE(core::lock_fd(a, core::LockMode::exclusive, 0.0, p));
  EXPECT_FALSE(core::lock_fd(b, core::LockMode::exclusive, 0.0, p));
  EXPECT_FALSE(core::lock_fd(b, core::LockMode::shared, 0.05, p));
  ::close(a);  // releases
  EXPECT_TRUE(core::lock_fd(b, core::LockMode::shared, 0.0, p));
  const int c = ::open(p.c_str(), O_RDWR);
  EXPECT_TRUE(core::lock_fd(c, core::LockMode::shared, 0.0, p));
  ::close(b);
  ::close(c);
  {
    core::FileClaim first((d / "g.claim").string(), false);
    core::FileClaim second((d / "g.claim").string(), false);
    EXPECT_TRUE(first.held());
    EXPECT_FALSE(second.held());
  }
  EXPECT_FALSE(fs::exists(d / "g.claim"));  // removed by its holder
}

TEST(Rng, SameSeedSameStreamDifferentNamesDiffer) {
  core::Rng a(42), b(42);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a.next_u64(), b.next_u64());
  core::Rng x = core::Rng(42).derive("boms"), y = core::Rng(42).derive("boms"),
            z = core::Rng(42).derive("random");
  EXPECT_EQ(x.next_u64(), y.next_u64());
  EXPECT_NE(core::Rng(42).derive("boms").next_u64(), z.next_u64());
  EXPECT_NE(core::Rng(42).derive("t", 0).next_u64(), core::Rng(42).derive("t", 1).next_u64());
  // Deriving does not advance the parent.
  core::Rng p(7), q(7);
  (void)p.derive("child");
  EXPECT_EQ(p.next_u64(), q.next_u64());
}

// stream_seed is the seed of the named stream, so a seed handed to another
// library (torch generator, environment reset) comes from the same derivation.
TEST(Rng, StreamSeedIsTheNamedStreamsSeed) {
  EXPECT_EQ(core::stream_seed(42, "dataset-actions"), core::Rng(42).derive("dataset-actions").seed());
  EXPECT_EQ(core::stream_seed(42, "row", 3), core::Rng(42).derive("row", 3).seed());
  EXPECT_NE(core::stream_seed(42, "row", 3), core::stream_seed(42, "row", 4));
  EXPECT_NE(core::stream_seed(42, "a"), core::stream_seed(43, "a"));
  EXPECT_NE(core::stream_seed(42, "a"), core::stream_seed(42, "b"));
  EXPECT_NE(core::stream_seed(0, "a"), 0u);  // not the raw seed
}

TEST(Rng, PermutationIsAPermutation) {
  core::Rng r(3);
  auto p = r.permutation(100);
  std::set<int> s(p.begin(), p.end());
  EXPECT_EQ(s.size(), 100u);
  EXPECT_EQ(*s.begin(), 0);
  EXPECT_EQ(*s.rbegin(), 99);
  double m = 0;
  for (int i = 0; i < 10000; ++i) m += r.uniform(2.0, 4.0);
  EXPECT_NEAR(m / 10000, 3.0, 0.05);
}

// A registered stream derives exactly as its name did before the registry
// (so no number moved), in its form only; names are unique.
TEST(Streams, RegisteredStreamsDeriveAsTheirNames) {
  std::set<std::string_view> names;
  for (const core::Stream& s : core::all_streams()) {
    EXPECT_TRUE(names.insert(s.name).second) << s.name;
    EXPECT_FALSE(s.seeds.empty()) << s.name;
    const core::Rng root(42);
    switch (s.form) {
      case core::Stream::Form::plain:
        EXPECT_EQ(root.derive(s).seed(), root.derive(s.name).seed()) << s.name;
        EXPECT_EQ(core::stream_seed(42, s), root.derive(s.name).seed()) << s.name;
        EXPECT_THROW(root.derive(s, 1), std::logic_error) << s.name;
        break;
      case core::Stream::Form::indexed:
        EXPECT_EQ(root.derive(s, 5).seed(), root.derive(s.name, 5).seed()) << s.name;
        EXPECT_EQ(core::stream_seed(42, s, 5), root.derive(s.name, 5).seed()) << s.name;
        EXPECT_THROW(root.derive(s), std::logic_error) << s.name;
        break;
      case core::Stream::Form::suffixed:
        EXPECT_EQ(root.derive(s, "abc").seed(), root.derive(std::string(s.name) + "abc").seed()) << s.name;
        EXPECT_THROW(root.derive(s, 1), std::logic_error) << s.name;
        break;
    }
  }
  EXPECT_EQ(core::streams::policy_shared.name, "policy-shared");  // a renamed stream would move every policy
  EXPECT_EQ(core::evaluation_block::bank, 4000000u);              // and these every committed bank's episodes
  EXPECT_EQ(core::evaluation_block::oracle, 3000000u);
}

namespace {
std::string read_source(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
}  // namespace

// No component derives a stream by a literal name or seeds from an ad hoc
// string: every stream is in core/streams.hpp, and all_streams() lists
// every constant declared there.
TEST(Streams, EveryStreamIsRegistered) {
  namespace fs = std::filesystem;
  const fs::path root(BOMS_SOURCE_DIR);
  const std::regex literal(R"((derive|stream_seed)\([^;]*?"[^"]*")");
  std::vector<std::string> offenders;
  for (const char* dir : {"src", "apps", "python", "bench"})
    for (const auto& e : fs::recursive_directory_iterator(root / dir)) {
      const auto ext = e.path().extension();
      if (ext != ".cpp" && ext != ".hpp") continue;
      const std::string rel = fs::relative(e.path(), root).string();
      if (rel.rfind("src/core/rng.", 0) == 0) continue;
      std::istringstream lines(read_source(e.path()));
      std::string line;
      for (int n = 1; std::getline(lines, line); ++n) {
        const auto code = line.substr(0, line.find("//"));
        if (std::regex_search(code, literal))
          offenders.push_back(rel + ":" + std::to_string(n) + ": " + line);
      }
    }
  for (const auto& o : offenders) ADD_FAILURE() << "a stream by a literal name: " << o;
  const std::string header = read_source(root / "src/core/streams.hpp");
  std::size_t declared = 0;
  for (std::size_t at = 0; (at = header.find("inline constexpr Stream ", at)) != std::string::npos; ++at)
    ++declared;
  EXPECT_EQ(declared, core::all_streams().size());
}

// docs/ARCHITECTURE.md, "How a seed flows", names every registered stream.
TEST(Streams, ArchitectureListsEveryStream) {
  const std::string doc = read_source(std::filesystem::path(BOMS_SOURCE_DIR) / "docs/ARCHITECTURE.md");
  const auto begin = doc.find("## How a seed flows");
  ASSERT_NE(begin, std::string::npos);
  const std::string section = doc.substr(begin, doc.find("\n## ", begin + 1) - begin);
  for (const core::Stream& s : core::all_streams())
    EXPECT_NE(section.find("`" + std::string(s.name)), std::string::npos)
        << "docs/ARCHITECTURE.md, \"How a seed flows\", does not list the stream " << s.name;
}

TEST(Config, ReadsTypedValuesAndSections) {
  auto c = core::Config::parse("a = 1.5\nb = 3\nname = \"x\"\nflag = true\nv = [1, 2.5]\n[sec]\nk = 7\n",
                               "t.toml");
  EXPECT_DOUBLE_EQ(c.get("a", 0.0), 1.5);
  EXPECT_DOUBLE_EQ(c.get("b", 0.0), 3.0);  // integers read as numbers
  EXPECT_EQ(c.get("b", 0), 3);
  EXPECT_EQ(c.get("name", "y"), "x");
  EXPECT_EQ(c.get("flag", false), true);
  EXPECT_EQ(c.get("v", std::vector<double>{}), (std::vector<double>{1, 2.5}));
  EXPECT_EQ(c.get("missing", 9), 9);
  EXPECT_EQ(c.section("sec").get("k", 0), 7);
  EXPECT_NO_THROW(c.check_all_used());
}

TEST(Config, RejectsUnknownKeysWithTheirName) {
  auto c = core::Config::parse("a = 1\n[sec]\nk = 7\ntypo = 2\n", "p.toml");
  c.get("a", 0);
  c.section("sec").get("k", 0);
  try {
    c.check_all_used();
    FAIL() << "unknown key accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("sec.typo"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("p.toml"), std::string::npos) << e.what();
  }
}

TEST(Config, WrongTypeAndSyntaxErrorsAreClear) {
  auto c = core::Config::parse("a = \"text\"\n", "p.toml");
  try {
    c.get("a", 1.0);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("expected a number, found a string"), std::string::npos) << e.what();
  }
  try {
    core::Config::parse("a = = 1\n", "bad.toml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml:1:"), std::string::npos) << e.what();
  }
  EXPECT_THROW(core::Config::load_file("/nonexistent/x.toml"), IoError);
}

TEST(Progress, SilentWithoutTerminalAndFormatsTime) {
  core::Progress p("x", 10);  // ctest runs with stderr not a terminal
  EXPECT_FALSE(p.enabled());
  EXPECT_EQ(core::Progress::format_seconds(12.34), "12.3s");
  EXPECT_EQ(core::Progress::format_seconds(185), "3m05s");
  EXPECT_EQ(core::Progress::format_seconds(3720), "1h02m");
}

// Without a terminal, a long loop still reports: one info line per log
// interval with the counters, and nothing with --quiet.
TEST(Progress, LogsAStatusLinePerIntervalWithoutTerminal) {
  core::set_log_level("info");  // installs the boms logger, which set_quiet keeps
  std::ostringstream out;
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(out);
  auto logger = spdlog::default_logger();
  logger->sinks().push_back(sink);
  core::Progress::set_log_interval(1e-9);
  {
    core::Progress p("episodes", 10, "ep");
    p.note("best 3.5");
    p.set(3);
    EXPECT_NE(out.str().find("progress: episodes  3/10 ep"), std::string::npos) << out.str();
    EXPECT_NE(out.str().find("best 3.5"), std::string::npos) << out.str();
    EXPECT_EQ(p.status().rfind("episodes  3/10 ep", 0), 0u) << p.status();
  }
  out.str("");
  core::set_quiet(true);
  {
    core::Progress p("episodes", 10, "ep");
    p.set(5);
  }
  core::set_quiet(false);
  core::set_log_level("info");
  EXPECT_EQ(out.str(), "");
  core::Progress::set_log_interval(3600);
  {
    core::Progress p("episodes", 10, "ep");
    p.set(5);  // within the interval: no line
  }
  EXPECT_EQ(out.str(), "");
  core::Progress::set_log_interval(0);
  logger->sinks().pop_back();
}

TEST(Process, ArgumentsAreNeverParsedByAShell) {
  namespace fs = std::filesystem;
  const auto dir = fs::temp_directory_path() / "boms-process-test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string hostile = (dir / "x';touch PWNED;' $(touch PWNED2) \"q\"").string();
  EXPECT_EQ(core::run_process({"/usr/bin/touch", hostile}), 0);
  EXPECT_TRUE(fs::exists(hostile));  // one file with exactly that name
  EXPECT_FALSE(fs::exists(dir / "PWNED"));
  EXPECT_FALSE(fs::exists("PWNED"));
  EXPECT_FALSE(fs::exists("PWNED2"));
  EXPECT_EQ(core::run_process({"/bin/sh", "-c", "exit 7"}), 7);  // exit status comes back
  const int missing = core::run_process({"/no/such/program"});   // glibc reports the failed exec: -1
  EXPECT_TRUE(missing == -1 || missing == 127) << missing;
  EXPECT_EQ(core::run_process({"relative/path"}), -1);  // no PATH search
  fs::remove_all(dir);
}
