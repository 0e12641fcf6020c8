// A crash-safe BOMS selection session for evaluations done outside boms (a
// robot, an A/B test, someone else's simulator): `boms select init|next|tell|
// status|best`. The state is the journal (session/journal.hpp) in the session
// folder; every command replays it, so a session survives kill -9, reboots and
// days between evaluations. Acknowledged records are on disk (fsync) before
// the call returns.
//
//   SESSION/journal.jsonl   init record, then ask and tell records
//   SESSION/distances.txt   the distance file given at init (hash in init)
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>

#include "core/error.hpp"
#include "select/selector.hpp"
#include "session/distance_file.hpp"
#include "session/journal.hpp"

namespace boms::session {

// A tell that repeats an evaluation already recorded (same id).
class DuplicateTell : public InputError {
  using InputError::InputError;
};

struct SessionSpec {
  int n = 0;  // candidates
  std::string preset = "paper";
  // The selector's configuration, parsed once by the caller
  // (select::config_from_text, a profile's [select]); none: the preset.
  std::optional<select::BomsConfig> config;
  std::uint64_t seed = 0;
  std::optional<DistanceInput> distances;  // none: every tell brings its row
  std::string distances_text;              // the file's text (copied into the session)
  // Offline scores of all N candidates (e.g. FQE), kept in the init record;
  // used by a [select] table with score_prior > 0, which requires them.
  std::optional<std::vector<double>> scores;
  nlohmann::json provenance = nlohmann::json::object();  // manifest, dataset, ... (kept in init)
};

struct TellInput {
  int candidate = -1;
  select::Evaluation evaluation;
  std::optional<std::string> id;       // default: derived from candidate and values
  std::optional<Eigen::VectorXd> row;  // d(M_candidate, .) when the session lacks it
  std::int64_t transitions = 0;        // environment steps this evaluation took (budget)
  nlohmann::json note;                 // optional object kept with the record, ignored by replay
                                       // (`boms run`: iteration, posterior, timings)
  // Optional: called after the evaluation is applied and before the record is
  // written; its object joins the note (the posterior the tell produced).
  std::function<nlohmann::json(select::BomsSelector&)> annotate;
};

struct Told {
  std::int64_t seq = 0;  // journal record
  std::string id;
  int candidate = -1;
};

class Session {
 public:
  static constexpr const char* kJournal = "journal.jsonl";
  static constexpr const char* kDistances = "distances.txt";
  static constexpr const char* kFormat = "boms-select-1";

  // Creates the folder (it must not hold a session) and the init record.
  static void create(const std::string& dir, const SessionSpec& spec);
  // Replays the journal; write mode holds an exclusive lock until destroyed.
  static Session open(const std::string& dir, Journal::Mode mode);

  int n() const { return selector_->n_candidates(); }
  const nlohmann::json& init() const { return journal_.contents().records.front().body; }
  const JournalTail& tail() const { return journal_.contents().tail; }
  const std::string& dir() const { return dir_; }
  std::optional<int> pending() const { return selector_->pending(); }
  // The next candidate to evaluate; the same until a tell. Journals the ask.
  int next();
  // q distinct candidates to evaluate in parallel (select::Selector::ask_batch):
  // the pending ones, topped up to q with new ones. Journals the new batch, so
  // the handed-out evaluations survive a crash; each tell resolves one.
  std::vector<int> next_batch(int q);
  // True when a tell of candidate c must bring its distance row.
  bool needs_row(int c) const;
  // Records an evaluation (validated first; refused with DuplicateTell when its id is known).
  Told tell(const TellInput& in);

  // Every tell record's body in journal order (notes included).
  std::vector<nlohmann::json> tells() const;

  select::BomsSelector& selector() { return *selector_; }
  const select::BomsSelector& selector() const { return *selector_; }
  std::int64_t episodes() const { return episodes_; }
  std::int64_t transitions() const { return transitions_; }
  // Summary for status/best (--json): posterior table, recommendation, budget.
  nlohmann::json summary();

 private:
  Session(std::string dir, Journal j);
  void replay();
  void apply_tell(const nlohmann::json& rec, std::int64_t seq);
  void replay_batch_ask(const nlohmann::json& rec, const std::string& where);
  std::string dir_;
  Journal journal_;
  std::unique_ptr<select::BomsSelector> selector_;
  std::map<int, Eigen::VectorXd> file_rows_;
  std::map<std::string, std::int64_t> ids_;  // evaluation id -> journal seq
  std::int64_t episodes_ = 0, transitions_ = 0;
};

// The default evaluation id: a checksum of the candidate and the values told.
std::string evaluation_id(int candidate, const select::Evaluation& e, std::int64_t transitions);

// `boms select repair`: repair_journal (torn, damaged, duplicated records),
// then the session is replayed, and a record it refuses although its
// checksum holds (content impossible given the records before it: a tell
// of candidate 919 of 30, a repeated id) is moved aside as well, one at a
// time, until the session opens. The init record is never moved.
JournalRepair repair_session(const std::string& dir);

}  // namespace boms::session
