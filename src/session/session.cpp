#include "session/session.hpp"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "core/claim.hpp"
#include "core/config.hpp"
#include "core/files.hpp"
#include "core/hash.hpp"
#include "core/rng.hpp"
#include "select/presets.hpp"

namespace boms::session {

namespace fs = std::filesystem;
using core::hex8;
using core::read_text;
using nlohmann::json;

namespace {

std::string now_utc() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

// The session is built in a temporary folder beside `dir` and moved into
// place under a lock: a failed or killed init leaves no session (at most a
// hidden temporary folder, removed by the next init of that name), and of two
// racing inits exactly one succeeds. Into an absent or empty folder the whole
// folder is renamed; into a folder with other files, the distance file and
// then the journal are hard-linked (a link never replaces an existing file),
// so the journal's appearance is the commit.
void install_session(const std::string& dir, const json& init, const std::string* distances_text) {
  const fs::path target = fs::path(dir).lexically_normal();
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string name = target.filename().string();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw IoError(parent.string(), "a folder that can be created", ec.message());
  if (fs::exists(target) && !fs::is_directory(target))
    throw InputError(dir, "a folder for the session", "a file");
  core::FileClaim lock((parent / ("." + name + ".init-lock")).string(), /*wait=*/true);
  const auto refuse = [&] {
    return InputError(dir, "a folder without a session (init never overwrites one)",
                      "an existing " + std::string(Session::kJournal) + " (made by another init?)");
  };
  if (fs::exists(target / Session::kJournal)) throw refuse();
  const std::string stale = "." + name + ".init-";
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string f = e.path().filename().string();
    if (f.rfind(stale, 0) == 0 && f != "." + name + ".init-lock") fs::remove_all(e.path(), ec);
  }
  const fs::path tmp =
      parent / (stale + std::to_string(::getpid()) + "-" + std::to_string(std::random_device{}()));
  fs::create_directories(tmp, ec);
  if (ec) throw IoError(tmp.string(), "a folder that can be created", ec.message());
  try {
    if (distances_text) core::write_file_atomic((tmp / Session::kDistances).string(), *distances_text);
    Journal::create((tmp / Session::kJournal).string(), init);
    if (!fs::exists(target) || fs::is_empty(target)) {
      fs::rename(tmp, target, ec);  // not commit_folder: an existing session folder is never replaced
      if (ec) throw refuse();
      core::fsync_parent(target.string());
    } else {
      if (distances_text) {
        fs::create_hard_link(tmp / Session::kDistances, target / Session::kDistances, ec);
        if (ec)
          throw InputError(dir, "a folder without a " + std::string(Session::kDistances),
                           "one already there");
      }
      fs::create_hard_link(tmp / Session::kJournal, target / Session::kJournal, ec);
      if (ec) {
        if (distances_text) fs::remove(target / Session::kDistances);
        throw refuse();
      }
      fs::remove_all(tmp);
    }
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

// Typed access to a journal record's fields; errors name the record.
struct Fields {
  const json& j;
  std::string where;
  const json& at(const std::string& k) const {
    if (!j.contains(k)) throw IoError(where, "a field '" + k + "'", "none");
    return j.at(k);
  }
  std::int64_t integer(const std::string& k, std::int64_t lo, std::int64_t hi) const {
    const json& v = at(k);
    if (!v.is_number_integer() || v.get<std::int64_t>() < lo || v.get<std::int64_t>() > hi)
      throw IoError(where + "." + k, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
                    v.dump());
    return v.get<std::int64_t>();
  }
  double number(const std::string& k) const {
    const json& v = at(k);
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      throw IoError(where + "." + k, "a finite number", v.dump());
    return v.get<double>();
  }
  std::string string(const std::string& k) const {
    const json& v = at(k);
    if (!v.is_string()) throw IoError(where + "." + k, "a string", v.dump());
    return v.get<std::string>();
  }
  std::vector<double> numbers(const std::string& k) const {
    const json& v = at(k);
    if (!v.is_array()) throw IoError(where + "." + k, "an array of numbers", v.dump().substr(0, 80));
    std::vector<double> out;
    for (const auto& x : v) {
      if (!x.is_number() || !std::isfinite(x.get<double>()))
        throw IoError(where + "." + k, "finite numbers", x.dump());
      out.push_back(x.get<double>());
    }
    return out;
  }
};

}  // namespace

std::string evaluation_id(int c, const select::Evaluation& e, std::int64_t transitions) {
  json j;
  j["candidate"] = c;
  if (!e.returns.empty()) {
    j["returns"] = e.returns;
  } else {
    j["mean"] = e.mean;
    j["sem"] = e.sem.value_or(0.0);
  }
  j["transitions"] = transitions;
  return "auto-" + hex8(crc32(j.dump()));
}

void Session::create(const std::string& dir, const SessionSpec& spec) {
  require(spec.n >= 1 && spec.n <= 100000, "select init: candidates", "1 to 100000", std::to_string(spec.n));
  const std::string jpath = (fs::path(dir) / kJournal).string();
  if (fs::exists(jpath))
    throw InputError(dir, "a folder without a session (init never overwrites one)",
                     "an existing " + std::string(kJournal));
  // Validate everything before the first byte is written.
  const select::BomsConfig cfg = spec.config ? *spec.config : select::preset(spec.preset);
  if (spec.scores) {
    require(static_cast<int>(spec.scores->size()) == spec.n, "select init --scores",
            std::to_string(spec.n) + " scores (one per candidate)", std::to_string(spec.scores->size()));
    for (std::size_t j = 0; j < spec.scores->size(); ++j)
      require(std::isfinite((*spec.scores)[j]), "select init --scores: candidate " + std::to_string(j),
              "a finite number", std::to_string((*spec.scores)[j]));
  }
  require(cfg.score_prior <= 0 || spec.scores.has_value(), "select init",
          "--scores FILE (the [select] table sets score_prior > 0)", "no scores");
  if (spec.distances)
    require(spec.distances->n == spec.n, "select init: distances", std::to_string(spec.n) + " candidates",
            std::to_string(spec.distances->n));
  require(cfg.distances == select::DistanceSource::rows || (spec.distances && spec.distances->full),
          "select init: preset " + spec.preset + " ([select] distances = \"matrix\")",
          "--distances FILE holding a whole N x N matrix",
          spec.distances ? "distance rows only" : "no distance file");
  json init;
  init["type"] = "init";
  init["format"] = kFormat;
  init["n"] = spec.n;
  init["preset"] = spec.preset;
  init["preset_generation"] = select::kPresetGeneration;  // what the preset meant at init (presets.hpp)
  // The resolved configuration, every key: it reads back to `cfg` whatever
  // the preset comes to mean later (older journals hold the user's table).
  init["config_toml"] = select::config_to_toml(cfg);
  init["seed"] = spec.seed;
  init["created"] = now_utc();
  init["provenance"] = spec.provenance;
  init["scores"] = spec.scores ? json(*spec.scores) : json(nullptr);
  if (spec.distances) {
    init["distances"] = {{"file", kDistances},
                         {"crc32", hex8(crc32(spec.distances_text))},
                         {"form", spec.distances->full ? "matrix" : "rows"}};
  } else {
    init["distances"] = nullptr;
  }
  try {
    (void)init.dump();
  } catch (const json::exception&) {
    throw InputError(
        "select init", "file names and settings in UTF-8",
        "a byte that is not UTF-8 (in a path given to --distances, --scores, --candidates or --config?)");
  }
  install_session(dir, init, spec.distances ? &spec.distances_text : nullptr);
}

Session::Session(std::string dir, Journal j) : dir_(std::move(dir)), journal_(std::move(j)) {}

Session Session::open(const std::string& dir, Journal::Mode mode) {
  const std::string jpath = (fs::path(dir) / kJournal).string();
  if (!fs::exists(jpath))
    throw IoError(dir, "a session folder (made by `boms select init`)", "no " + std::string(kJournal));
  Session s(dir, Journal::open(jpath, mode));
  s.replay();
  return s;
}

// The init record's offline scores, if it has any (absent in older sessions).
static std::optional<Eigen::VectorXd> init_scores(const json& init, const std::string& where, int n) {
  if (!init.contains("scores") || init.at("scores").is_null()) return std::nullopt;
  const json& sv = init.at("scores");
  if (!sv.is_array() || static_cast<int>(sv.size()) != n)
    throw IoError(where, std::to_string(n) + " numbers", sv.dump().substr(0, 80));
  Eigen::VectorXd z(n);
  for (int j = 0; j < n; ++j) {
    if (!sv[j].is_number()) throw IoError(where + "[" + std::to_string(j) + "]", "a number", sv[j].dump());
    z[j] = sv[j].get<double>();
  }
  return z;
}

namespace {
// The session's distance file, checked against the CRC-32 its init record holds.
DistanceInput checked_distance_file(const std::string& dir, const Fields& d, int n) {
  const std::string file = (fs::path(dir) / Session::kDistances).string();
  const std::string text = read_text(file, "the session's distance file");
  if (hex8(crc32(text)) != d.string("crc32"))
    throw IoError(file, "checksum " + d.string("crc32") + " (from the init record)",
                  "checksum " + hex8(crc32(text)) + ": the file changed after init");
  return parse_distances(text, file, n);
}
}  // namespace

void Session::replay() {
  const auto& recs = journal_.contents().records;
  const std::string jpath = journal_.path();
  if (recs.empty())
    throw IoError(jpath, "an init record first",
                  journal_.contents().tail.bad ? "only a torn record (init was cut off: "
                                                 "delete the folder and init again)"
                                               : "an empty journal");
  Fields init{recs[0].body, jpath + ":1"};
  if (init.string("type") != "init")
    throw IoError(jpath + ":1", "an init record", "type '" + init.string("type") + "'");
  if (init.string("format") != kFormat)
    throw IoError(jpath + ":1", std::string("format ") + kFormat, "'" + init.string("format") + "'");
  const int n = static_cast<int>(init.integer("n", 1, 100000));
  const json& seedv = init.at("seed");
  if (!seedv.is_number_unsigned() && !(seedv.is_number_integer() && seedv.get<std::int64_t>() >= 0))
    throw IoError(jpath + ":1.seed", "an integer >= 0", seedv.dump());
  const std::uint64_t seed = seedv.get<std::uint64_t>();
  // Journals from before the field have generation 1: a `tuned` session made
  // before the validation covariate reopens without the scores it never had.
  const int generation =
      recs[0].body.contains("preset_generation")
          ? static_cast<int>(init.integer("preset_generation", 1, select::kPresetGeneration))
          : 1;
  select::BomsConfig cfg;
  try {
    cfg = select::config_from_text(init.string("config_toml"), jpath + ":1 config_toml",
                                   init.string("preset"), generation);
  } catch (const Error& e) {
    throw IoError(jpath + ":1", "a valid selector configuration", e.what());
  }
  if (!init.at("provenance").is_object())
    throw IoError(jpath + ":1.provenance", "an object", init.at("provenance").dump().substr(0, 80));
  std::optional<Eigen::MatrixXd> full;
  const json& dist = init.at("distances");
  if (!dist.is_null()) {
    DistanceInput in = checked_distance_file(dir_, Fields{dist, jpath + ":1.distances"}, n);
    full = std::move(in.full);
    file_rows_ = std::move(in.rows);
  }
  selector_ = std::make_unique<select::BomsSelector>(n, cfg, core::Rng(seed).derive(core::streams::select),
                                                     std::move(full));
  if (const auto z = init_scores(recs[0].body, jpath + ":1.scores", n)) {
    try {
      selector_->set_scores(*z);
    } catch (const Error& e) {
      throw IoError(jpath + ":1.scores", "finite scores", e.what());
    }
  }
  for (const auto& [c, row] : file_rows_) selector_->provide_row(c, row);
  for (std::size_t k = 1; k < recs.size(); ++k) {
    Fields r{recs[k].body, jpath + ":" + std::to_string(k + 1)};
    const std::string type = r.string("type");
    if (type == "ask" && recs[k].body.contains("candidates")) {
      replay_batch_ask(recs[k].body, r.where);
    } else if (type == "ask") {
      const int c = static_cast<int>(r.integer("candidate", 0, n - 1));
      const int again = selector_->ask();
      if (again != c) {
        spdlog::warn("{}: recorded ask {} but this build asks {}; keeping the recorded one", r.where, c,
                     again);
        selector_->restore_pending(c);
      }
    } else if (type == "tell") {
      try {
        apply_tell(recs[k].body, static_cast<std::int64_t>(k));
      } catch (const IoError&) {
        throw;
      } catch (const Error& e) {
        throw IoError(r.where, "a tell record this selector accepts", e.what());
      }
    } else {
      throw IoError(r.where, "a record of type ask or tell", "type '" + type + "'");
    }
  }
}

void Session::replay_batch_ask(const json& rec, const std::string& where) {
  Fields r{rec, where};
  const int q = static_cast<int>(r.integer("q", 1, n()));
  std::vector<int> recorded;
  const json& v = r.at("candidates");
  if (!v.is_array() || v.empty() || static_cast<int>(v.size()) > n())
    throw IoError(r.where + ".candidates", "a list of 1 to " + std::to_string(n()) + " candidates",
                  v.dump().substr(0, 80));
  for (const auto& x : v) {
    if (!x.is_number_integer() || x.get<std::int64_t>() < 0 || x.get<std::int64_t>() >= n())
      throw IoError(r.where + ".candidates", "indices in [0, " + std::to_string(n()) + ")", x.dump());
    recorded.push_back(x.get<int>());
  }
  std::vector<int> again;
  try {
    again = selector_->ask_batch(q);
  } catch (const Error& e) {
    throw IoError(r.where, "a batch ask this selector can replay", e.what());
  }
  if (again != recorded) {
    spdlog::warn("{}: recorded batch differs from the one this build asks; keeping the recorded one",
                 r.where);
    try {
      selector_->restore_pending_batch(recorded);
    } catch (const Error& e) {
      throw IoError(r.where, "a batch of distinct candidates", e.what());
    }
  }
}

std::vector<int> Session::next_batch(int q) {
  require(q >= 1 && q <= n(), "next --batch", "1 to " + std::to_string(n()) + " (the number of candidates)",
          std::to_string(q));
  if (q == 1) return {next()};
  const std::vector<int> before = selector_->pending_list();
  if (static_cast<int>(before.size()) >= q) return before;
  const std::vector<int> batch = selector_->ask_batch(q);
  json rec;
  rec["type"] = "ask";
  rec["candidates"] = batch;
  rec["q"] = q;
  rec["time"] = now_utc();
  journal_.append(rec);
  return batch;
}

void Session::apply_tell(const json& rec, std::int64_t seq) {
  const std::string where = journal_.path() + ":" + std::to_string(seq + 1);
  Fields r{rec, where};
  const int c = static_cast<int>(r.integer("candidate", 0, n() - 1));
  const std::string id = r.string("id");
  if (ids_.count(id))
    throw IoError(where, "a new evaluation id",
                  "'" + id + "', already at record " + std::to_string(ids_[id] + 1));
  select::Evaluation e;
  if (rec.contains("returns")) {
    e = select::Evaluation::from_returns(r.numbers("returns"));
  } else {
    e = select::Evaluation::from_mean_sem(r.number("mean"), r.number("sem"));
    e.episodes = static_cast<int>(r.integer("episodes", 1, 1 << 30));
  }
  const std::int64_t transitions = r.integer("transitions", 0, std::int64_t(1) << 50);
  std::optional<Eigen::VectorXd> row;
  if (rec.contains("row")) {
    auto v = r.numbers("row");
    row = Eigen::Map<Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
    check_row(*row, c, n(), where + ".row");
  } else if (auto it = file_rows_.find(c); it != file_rows_.end()) {
    row = it->second;
  }
  selector_->tell(c, e, row ? &*row : nullptr);
  ids_[id] = seq;
  episodes_ += e.episodes;
  transitions_ += transitions;
}

bool Session::needs_row(int c) const { return selector_->needs_row(c) && !file_rows_.count(c); }

int Session::next() {
  if (auto p = selector_->pending()) return *p;
  const int c = selector_->ask();
  json rec;
  rec["type"] = "ask";
  rec["candidate"] = c;
  rec["time"] = now_utc();
  journal_.append(rec);
  return c;
}

Told Session::tell(const TellInput& in) {
  require(in.candidate >= 0 && in.candidate < n(), "tell: candidate",
          "an index in [0, " + std::to_string(n()) + ")", std::to_string(in.candidate));
  require(in.transitions >= 0 && in.transitions <= (std::int64_t(1) << 50), "tell: transitions",
          "an integer in [0, 2^50]", std::to_string(in.transitions));
  const std::string id = in.id ? *in.id : evaluation_id(in.candidate, in.evaluation, in.transitions);
  require(!id.empty() && id.size() <= 200, "tell: --id", "1 to 200 characters", std::to_string(id.size()));
  if (auto it = ids_.find(id); it != ids_.end())
    throw DuplicateTell(
        "tell: candidate " + std::to_string(in.candidate), "a new evaluation (nothing was written)",
        "evaluation id '" + id + "' already recorded at journal record " + std::to_string(it->second + 1) +
            (in.id ? "" : " (same candidate and values; give --id to tell a distinct evaluation)"));
  json rec;
  rec["type"] = "tell";
  rec["candidate"] = in.candidate;
  rec["id"] = id;
  if (!in.evaluation.returns.empty()) {
    rec["returns"] = in.evaluation.returns;
  } else {
    rec["mean"] = in.evaluation.mean;
    rec["sem"] = in.evaluation.sem.value_or(0.0);
    rec["episodes"] = in.evaluation.episodes;
  }
  rec["transitions"] = in.transitions;
  const bool need = needs_row(in.candidate);
  if (need) {
    if (!in.row)
      throw InputError(
          "tell: candidate " + std::to_string(in.candidate),
          "its distance row d(M_i, .) (first evaluation, and the session has no row for it): --row FILE",
          "none");
    check_row(*in.row, in.candidate, n(), "tell: --row");
    rec["row"] = std::vector<double>(in.row->data(), in.row->data() + in.row->size());
  } else if (in.row) {
    spdlog::warn("tell: candidate {} already has its distance row; the given row is not used", in.candidate);
  }
  if (!in.note.is_null()) {
    require(in.note.is_object(), "tell: note", "a JSON object", in.note.dump().substr(0, 60));
    rec["note"] = in.note;
  }
  rec["time"] = now_utc();
  // Apply first (it validates and may fail numerically), then make it durable.
  const std::int64_t seq = static_cast<std::int64_t>(journal_.contents().records.size());
  apply_tell(rec, seq);
  if (in.annotate) {
    json extra = in.annotate(*selector_);
    if (!rec.contains("note")) rec["note"] = json::object();
    rec["note"].update(extra);
  }
  journal_.append(rec);
  return {seq, id, in.candidate};
}

std::vector<json> Session::tells() const {
  std::vector<json> out;
  for (const auto& r : journal_.contents().records)
    if (r.body.value("type", "") == "tell") out.push_back(r.body);
  return out;
}

json Session::summary() {
  json s;
  s["session"] = dir_;
  s["candidates"] = n();
  s["tells"] = selector_->n_tells();
  s["episodes"] = episodes_;
  s["transitions"] = transitions_;
  s["preset"] = init().value("preset", "");
  if (auto p = selector_->pending())
    s["pending"] = *p;
  else
    s["pending"] = nullptr;
  s["pending_all"] = selector_->pending_list();  // a batch handed out and not yet told
  const json prov = init().value("provenance", json::object());
  if (prov.is_object() && prov.contains("dataset_transitions") && prov["dataset_transitions"].is_number() &&
      prov["dataset_transitions"].get<double>() > 0)
    s["budget_percent_of_dataset"] = 100.0 * transitions_ / prov["dataset_transitions"].get<double>();
  json table = json::array();
  if (selector_->n_tells() > 0) {
    auto post = selector_->posterior();
    for (int c = 0; c < n(); ++c) {
      const auto& r = selector_->records()[c];
      json row = {{"candidate", c},
                  {"posterior_mean", post.mean[c]},
                  {"posterior_sd", post.sd[c]},
                  {"tells", r.tells}};
      if (r.tells > 0) {
        row["observed_mean"] = r.mean();
        row["episodes"] = r.episodes;
      }
      table.push_back(row);
    }
    auto rec = selector_->recommend();
    s["best"] = {{"candidate", rec.candidate},
                 {"observed_mean", rec.observed_mean},
                 {"posterior_mean", rec.posterior_mean},
                 {"rule", select::to_string(selector_->config().recommend)}};
    // The evaluated candidates' kernel matrix was indefinite and is used
    // clipped to its nearest PSD matrix ([select] indefinite = "clip").
    if (selector_->gp().clipped())
      s["kernel_clipped"] = {{"smallest_eigenvalue_removed", selector_->gp().clipped_eigenvalue()}};
    // Unevaluated candidates whose posterior variance came out negative (rows
    // under different policies): now, and summed over the session's replayed posteriors.
    s["negative_variances"] = {{"now", selector_->gp().negative_variances()},
                               {"total", selector_->gp().negative_variance_total()},
                               {"handled_by", select::to_string(selector_->config().negative_variance)}};
  } else {
    s["best"] = nullptr;
  }
  s["posterior"] = table;
  if (tail().bad) s["ignored_tail"] = tail().reason;
  return s;
}

namespace {
// The 1-based journal line an IoError of a replay names ("<journal>:<line>[...]"), or 0.
std::int64_t line_named(const std::string& where, const std::string& jpath) {
  const std::string prefix = jpath + ":";
  if (where.rfind(prefix, 0) != 0) return 0;
  std::int64_t line = 0;
  for (std::size_t i = prefix.size(); i < where.size() && std::isdigit(static_cast<unsigned char>(where[i]));
       ++i)
    line = line * 10 + (where[i] - '0');
  return line;
}
}  // namespace

JournalRepair repair_session(const std::string& dir) {
  const std::string jpath = (fs::path(dir) / Session::kJournal).string();
  JournalRepair total = repair_journal(jpath);
  for (;;) {
    std::int64_t line = 0;
    std::string reason;
    try {
      Session::open(dir, Journal::Mode::read);
      return total;
    } catch (const IoError& e) {
      line = line_named(e.where(), jpath);
      reason = e.what();
      if (line <= 1) throw;  // not a record's content, or the init record: nothing to move aside
    }
    // Move line `line` aside; repair_journal then closes the seq gap.
    const std::string bytes = read_text(jpath, "the session's journal");
    std::size_t pos = 0;
    for (std::int64_t l = 1; l < line; ++l) pos = bytes.find('\n', pos) + 1;
    const std::size_t end = std::min(bytes.find('\n', pos), bytes.size() - 1) + 1;
    JournalRepair::Bad b;
    b.line = line;
    b.offset = static_cast<std::int64_t>(pos);
    b.reason = "intact, but the session refuses it: " + reason;
    b.aside = jpath + ".bad-" + std::to_string(pos);
    core::write_file_atomic(b.aside, bytes.substr(pos, end - pos));
    core::write_file_atomic(jpath, bytes.substr(0, pos) + bytes.substr(end));
    total.bad.push_back(b);
    const JournalRepair again = repair_journal(jpath);
    total.renumbered += again.renumbered;
    // The record moved aside above is one the count still includes: reported as bad, not as missing.
    total.missing += std::max<std::int64_t>(0, again.missing - 1);
    total.kept = again.kept;
    total.bad.insert(total.bad.end(), again.bad.begin(), again.bad.end());
  }
}

}  // namespace boms::session
