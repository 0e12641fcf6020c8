// boms_select: the selection core (select/, session/) for Python programs.
//
//   import numpy as np, boms_select as bs
//   sel = bs.Selector(n, distances=D, preset="paper", seed=0)
//   i = sel.ask()                       # or sel.ask(q=4) for a batch
//   sel.tell(i, returns=[r1, r2, ...])  # row=d(M_i, .) when D was not given
//   mean, sd = sel.posterior()
//
//   with bs.Session.init("runs/s1", distances=D) as s:   # crash-safe journal
//       i = s.next(); s.tell(i, returns=[...])
//
// The Session is the same journal as `boms select`: a session written here is
// read by the CLI and the reverse. Errors are Python exceptions carrying the
// C++ message: bad input -> ValueError (DuplicateTell is a subclass), files ->
// OSError, numerical failures -> ArithmeticError.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/rng.hpp"
#include "select/presets.hpp"
#include "select/selector.hpp"
#include "session/distance_file.hpp"
#include "session/session.hpp"

namespace py = pybind11;
using namespace boms;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

py::object json_to_python(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

select::BomsConfig config_of(const std::string& preset, const std::optional<std::string>& toml) {
  if (!toml) return select::preset(preset);
  auto c = core::Config::parse(*toml, "config");
  auto cfg = select::config_from_toml(c.section("select"), preset);
  c.check_all_used();
  return cfg;
}

// Keyword evaluation arguments -> Evaluation: returns=[...] or mean= with sem=.
select::Evaluation evaluation_of(const std::optional<std::vector<double>>& returns,
                                 const std::optional<double>& mean, const std::optional<double>& sem,
                                 int episodes) {
  if (returns && (mean || sem)) throw InputError("tell", "returns=... or mean=/sem=", "both");
  if (returns) return select::Evaluation::from_returns(*returns);
  if (!mean || !sem) throw InputError("tell", "returns=[r1, r2, ...] or both mean= and sem=", "neither");
  auto e = select::Evaluation::from_mean_sem(*mean, *sem);
  require(episodes >= 1, "tell: episodes", ">= 1", std::to_string(episodes));
  e.episodes = episodes;
  return e;
}

py::object one_or_list(const std::vector<int>& v, bool batch) {
  if (batch) return py::cast(v);
  return py::cast(v.front());
}

py::tuple posterior_of(select::BomsSelector& s) {
  require(s.n_tells() > 0, "posterior", "at least one tell", "none");
  auto p = s.posterior();
  return py::make_tuple(p.mean, p.sd);
}

py::dict recommendation_of(const select::BomsSelector& s) {
  auto r = s.recommend();
  py::dict d;
  d["candidate"] = r.candidate >= 0 ? py::cast(r.candidate) : py::none();
  d["observed_mean"] = r.observed_mean;
  d["posterior_mean"] = r.posterior_mean;
  d["rule"] = select::to_string(s.config().recommend);
  return d;
}

// A session handle: the journal lock is held while it is open.
class PySession {
 public:
  explicit PySession(session::Session s) : s_(std::make_unique<session::Session>(std::move(s))) {}

  session::Session& get() {
    if (!s_) throw InputError("Session", "an open session", "a closed one (open it again with Session.open)");
    return *s_;
  }
  void close() { s_.reset(); }
  bool closed() const { return !s_; }

 private:
  std::unique_ptr<session::Session> s_;
};

session::Journal::Mode mode_of(const std::string& m) {
  if (m == "write") return session::Journal::Mode::write;
  if (m == "read") return session::Journal::Mode::read;
  throw InputError("Session.open: mode", "'write' or 'read'", "'" + m + "'");
}

PySession init_session(const std::string& path, std::optional<int> n, py::object distances,
                       const std::string& preset, std::uint64_t seed, std::optional<std::string> config,
                       py::object provenance, std::optional<std::vector<double>> scores) {
  session::SessionSpec spec;
  spec.preset = preset;
  spec.scores = std::move(scores);
  spec.seed = seed;
  if (config) spec.config = select::config_from_text(*config, "Session.init config", preset);
  if (!provenance.is_none())
    spec.provenance =
        nlohmann::json::parse(py::module_::import("json").attr("dumps")(provenance).cast<std::string>());
  require(spec.provenance.is_object(), "Session.init: provenance", "a dict",
          spec.provenance.dump().substr(0, 60));
  if (distances.is_none()) {
    if (!n) throw InputError("Session.init", "n= (every first tell brings its row) or distances=", "neither");
    spec.n = *n;
    spec.provenance["distances"] = "tell";
  } else {
    std::string source = "distances";
    if (py::isinstance<py::str>(distances)) {
      source = distances.cast<std::string>();
      spec.distances_text = core::read_text(source, "a distance file");
      spec.provenance["distances_source"] = source;
    } else {
      spec.distances_text = session::format_matrix(distances.cast<MatrixXd>(), "boms_select");
    }
    spec.distances = session::parse_distances(spec.distances_text, source, n ? *n : -1);
    spec.n = spec.distances->n;
    spec.provenance["distances"] = "file";
  }
  session::Session::create(path, spec);
  return PySession(session::Session::open(path, session::Journal::Mode::write));
}

// Python exceptions for boms's error kinds.
void bind_errors(py::module_& m) {
  static py::exception<session::DuplicateTell> duplicate(m, "DuplicateTell", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const session::DuplicateTell& e) {
      duplicate(e.what());
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const ConfigError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const IoError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const NumericalError& e) {
      PyErr_SetString(PyExc_ArithmeticError, e.what());
    }
  });
}

void bind_selector(py::module_& m) {
  py::class_<select::BomsSelector>(m, "Selector",
                                   "In-memory BOMS selector over candidates 0..n-1 (no journal; see Session)")
      .def(py::init([](int n, const std::string& preset, std::uint64_t seed,
                       std::optional<MatrixXd> distances, std::optional<std::string> config) {
             // Seeded like a Session with the same seed, so both ask the same.
             return std::make_unique<select::BomsSelector>(n, config_of(preset, config),
                                                           core::Rng(seed).derive(core::streams::select),
                                                           std::move(distances));
           }),
           py::arg("n"), py::arg("preset") = "paper", py::arg("seed") = 0, py::arg("distances") = py::none(),
           py::arg("config") = py::none(),
           "n candidates; distances: optional N x N matrix d(M_i, M_j); config: TOML text with a [select] "
           "table")
      .def(
          "ask",
          [](select::BomsSelector& s, std::optional<int> q) {
            return q ? one_or_list(s.ask_batch(*q), true) : one_or_list({s.ask()}, false);
          },
          py::arg("q") = py::none(),
          "The candidate to evaluate next (int), or q distinct ones to evaluate in parallel (list)")
      .def(
          "tell",
          [](select::BomsSelector& s, int i, std::optional<std::vector<double>> returns,
             std::optional<double> mean, std::optional<double> sem, int episodes,
             std::optional<VectorXd> row) {
            s.tell(i, evaluation_of(returns, mean, sem, episodes), row ? &*row : nullptr);
          },
          py::arg("i"), py::kw_only(), py::arg("returns") = py::none(), py::arg("mean") = py::none(),
          py::arg("sem") = py::none(), py::arg("episodes") = 1, py::arg("row") = py::none(),
          "Record an evaluation: returns=[...] or mean=, sem=; row=d(M_i, .) on a candidate's first tell "
          "when the selector has no matrix")
      .def("needs_row", &select::BomsSelector::needs_row, py::arg("i"))
      .def("provide_row", &select::BomsSelector::provide_row, py::arg("i"), py::arg("row"),
           "A candidate's distance row known before its first tell (used for batch fantasies)")
      .def("set_scores", &select::BomsSelector::set_scores, py::arg("scores"),
           "Offline scores of all candidates (larger is better), before the first tell; needed when the "
           "preset "
           "or [select] table sets score_prior > 0 (preset tuned: minus each candidate's holdout MSE)")
      .def("posterior", &posterior_of, "(mean, sd) of every candidate in return units")
      .def("recommend", &recommendation_of, "The candidate to deploy now")
      .def_property_readonly("n", &select::BomsSelector::n_candidates)
      .def_property_readonly("n_tells", &select::BomsSelector::n_tells)
      .def_property_readonly("pending", [](const select::BomsSelector& s) { return s.pending_list(); })
      .def_property_readonly("history", [](const select::BomsSelector& s) { return s.history(); });
}

void bind_session(py::module_& m) {
  py::class_<PySession>(m, "Session", "A crash-safe selection session (the journal of `boms select`)")
      .def_static(
          "init", &init_session, py::arg("path"), py::kw_only(), py::arg("n") = py::none(),
          py::arg("distances") = py::none(), py::arg("preset") = "paper", py::arg("seed") = 0,
          py::arg("config") = py::none(), py::arg("provenance") = py::none(), py::arg("scores") = py::none(),
          "Create a session folder and open it for writing. distances: N x N array, a distance file's "
          "path, or None (each first tell brings row=); scores: offline scores of all N candidates "
          "(for a config with score_prior > 0), kept in the journal")
      .def_static(
          "open",
          [](const std::string& path, const std::string& mode) {
            return PySession(session::Session::open(path, mode_of(mode)));
          },
          py::arg("path"), py::arg("mode") = "write",
          "Replay a session; mode 'write' holds its lock until close()")
      .def(
          "next",
          [](PySession& p, std::optional<int> batch) {
            auto& s = p.get();
            return batch ? one_or_list(s.next_batch(*batch), true) : one_or_list({s.next()}, false);
          },
          py::arg("batch") = py::none(),
          "The candidate to evaluate (journaled), or a list of `batch` distinct ones")
      .def(
          "tell",
          [](PySession& p, int i, std::optional<std::vector<double>> returns, std::optional<double> mean,
             std::optional<double> sem, int episodes, std::optional<VectorXd> row, std::int64_t transitions,
             std::optional<std::string> id) {
            session::TellInput in;
            in.candidate = i;
            in.evaluation = evaluation_of(returns, mean, sem, episodes);
            in.row = std::move(row);
            in.transitions = transitions;
            in.id = std::move(id);
            auto told = p.get().tell(in);
            py::dict d;
            d["record"] = told.seq + 1;
            d["id"] = told.id;
            d["candidate"] = told.candidate;
            return d;
          },
          py::arg("i"), py::kw_only(), py::arg("returns") = py::none(), py::arg("mean") = py::none(),
          py::arg("sem") = py::none(), py::arg("episodes") = 1, py::arg("row") = py::none(),
          py::arg("transitions") = 0, py::arg("id") = py::none(),
          "Record an evaluation durably (fsync before it returns); a repeated id raises DuplicateTell")
      .def(
          "status", [](PySession& p) { return json_to_python(p.get().summary()); },
          "The summary `boms select status --json` prints")
      .def("best", [](PySession& p) { return recommendation_of(p.get().selector()); })
      .def("posterior", [](PySession& p) { return posterior_of(p.get().selector()); })
      .def(
          "needs_row", [](PySession& p, int i) { return p.get().needs_row(i); }, py::arg("i"))
      .def_property_readonly("n", [](PySession& p) { return p.get().n(); })
      .def_property_readonly("n_tells", [](PySession& p) { return p.get().selector().n_tells(); })
      .def_property_readonly("pending", [](PySession& p) { return p.get().selector().pending_list(); })
      .def_property_readonly("path", [](PySession& p) { return p.get().dir(); })
      .def_property_readonly("closed", &PySession::closed)
      .def("close", &PySession::close, "Release the journal lock")
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](PySession& p, py::args) { p.close(); });
}

}  // namespace

PYBIND11_MODULE(boms_select, m) {
  m.doc() = "BOMS active model selection: Gaussian-process ask/tell over candidates with model distances";
  bind_errors(m);
  m.def("presets", &select::preset_names, "Names of the BOMS presets");
  bind_selector(m);
  bind_session(m);
}
