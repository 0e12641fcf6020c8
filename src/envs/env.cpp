#include "envs/env.hpp"

#include <mujoco/mujoco.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "core/error.hpp"

#ifndef BOMS_SOURCE_ASSETS
#define BOMS_SOURCE_ASSETS ""
#endif

namespace boms::envs {

namespace fs = std::filesystem;

namespace {
fs::path exe_dir() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : p.parent_path();
}

std::vector<fs::path> asset_candidates() {
  std::vector<fs::path> c;
  if (const char* env = std::getenv("BOMS_ASSETS")) c.emplace_back(env);
  fs::path e = exe_dir();
  if (!e.empty()) {
    c.push_back(e / ".." / "assets");
    c.push_back(e / ".." / "share" / "boms" / "assets");
    c.push_back(e / ".." / ".." / "assets");
  }
  if (std::string(BOMS_SOURCE_ASSETS).size()) c.emplace_back(BOMS_SOURCE_ASSETS);
  return c;
}
}  // namespace

std::string asset_dir() {
  auto c = asset_candidates();
  for (const auto& p : c)
    if (fs::exists(p / "hopper.xml")) return fs::weakly_canonical(p).string();
  return c.empty() ? std::string() : c.front().string();
}

std::string asset_path(const std::string& file) {
  std::string tried;
  for (const auto& p : asset_candidates()) {
    if (fs::exists(p / file)) return fs::weakly_canonical(p / file).string();
    tried += (tried.empty() ? "" : ", ") + (p / file).string();
  }
  throw IoError("asset " + file, "an asset file (set BOMS_ASSETS to the assets folder)", "none at: " + tried);
}

// ----------------------------------------------------------------- Model

std::shared_ptr<const Model> Model::load(const TaskSpec& spec) {
  return load_file(spec, asset_path(spec.asset));
}

std::shared_ptr<const Model> Model::load_file(const TaskSpec& spec, const std::string& path) {
  if (!fs::exists(path)) throw IoError(path, "an MJCF file for task " + spec.name, "no such file");
  char err[1024] = {0};
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  if (!m)
    throw InputError(path, "a valid MJCF model for task " + spec.name, std::string("MuJoCo error: ") + err);
  if (spec.hooks) {
    if (m->nu != spec.hooks->nu || m->nq != spec.hooks->nq) {
      std::string found = "nq=" + std::to_string(m->nq) + " nu=" + std::to_string(m->nu);
      mj_deleteModel(m);
      throw InputError(path,
                       "a model with nq=" + std::to_string(spec.hooks->nq) +
                           " and nu=" + std::to_string(spec.hooks->nu) + " (task " + spec.name + ")",
                       found);
    }
  } else if (m->nu != spec.act_dim || m->nq - spec.obs_qpos_skip != spec.obs_dim - m->nv) {
    std::string found =
        "nq=" + std::to_string(m->nq) + " nv=" + std::to_string(m->nv) + " nu=" + std::to_string(m->nu);
    mj_deleteModel(m);
    throw InputError(path,
                     "a model with " + std::to_string(spec.act_dim) + " actuators and obs_dim " +
                         std::to_string(spec.obs_dim) + " = (nq - " + std::to_string(spec.obs_qpos_skip) +
                         ") + nv",
                     found);
  }
  if (spec.hooks && spec.hooks->prepare) {
    try {
      spec.hooks->prepare(m);
    } catch (...) {
      mj_deleteModel(m);
      throw;
    }
  }
  auto model = std::shared_ptr<Model>(new Model());
  model->m_ = m;
  model->spec_ = &spec;
  return model;
}

Model::~Model() {
  if (m_) mj_deleteModel(m_);
}
int Model::nq() const { return m_->nq; }
int Model::nv() const { return m_->nv; }
double Model::dt() const { return m_->opt.timestep * spec_->frame_skip; }

std::vector<std::string> Model::body_names() const {
  std::vector<std::string> v;
  for (int b = 1; b < m_->nbody; ++b) v.emplace_back(mj_id2name(m_, mjOBJ_BODY, b));
  return v;
}
std::vector<double> Model::body_masses() const {
  return std::vector<double>(m_->body_mass + 1, m_->body_mass + m_->nbody);
}

// ----------------------------------------------------------------- Env

Env::Env(std::shared_ptr<const Model> model) : model_(std::move(model)) {
  d_ = mj_makeData(model_->raw());
  if (!d_) throw Error("Env", "mj_makeData to succeed", "allocation failure");
}

Env::Env(const std::string& task) : Env(task_spec(task)) {}

Env::Env(const TaskSpec& task) : Env(Model::load(task)) {}

Env::~Env() {
  if (d_) mj_deleteData(d_);
}

std::vector<double> Env::reset(std::uint64_t seed) {
  core::Rng rng(seed);
  return reset(rng);
}

std::vector<double> Env::reset(core::Rng& rng) {
  const mjModel* m = model_->raw();
  mj_resetData(m, d_);
  if (spec().hooks) {
    spec().hooks->reset(m, d_, rng);
  } else if (spec().reset_rule == ResetRule::halfcheetah) {
    for (int i = 0; i < m->nq; ++i) d_->qpos[i] = m->qpos0[i] + rng.uniform(-0.1, 0.1);
    for (int i = 0; i < m->nv; ++i) d_->qvel[i] = 0.1 * rng.normal();
  } else {
    const double r = spec().reset_noise;
    for (int i = 0; i < m->nq; ++i) d_->qpos[i] = m->qpos0[i] + rng.uniform(-r, r);
    for (int i = 0; i < m->nv; ++i) d_->qvel[i] = rng.uniform(-r, r);
  }
  mj_forward(m, d_);
  steps_ = 0;
  done_ = false;
  return observe();
}

void Env::observe_into(double* obs) const {
  const mjModel* m = model_->raw();
  if (spec().hooks) return spec().hooks->observe(m, d_, obs);
  int k = 0;
  for (int i = spec().obs_qpos_skip; i < m->nq; ++i) obs[k++] = d_->qpos[i];
  double clip = spec().qvel_clip;
  for (int i = 0; i < m->nv; ++i) {
    double v = d_->qvel[i];
    obs[k++] = clip > 0 ? std::clamp(v, -clip, clip) : v;
  }
}

std::vector<double> Env::observe() const {
  std::vector<double> o(obs_dim());
  observe_into(o.data());
  return o;
}

StepResult Env::step(std::span<const double> action) {
  StepResult r;
  step_into(action, r);
  return r;
}

void Env::step_into(std::span<const double> a, StepResult& r) {
  const mjModel* m = model_->raw();
  const TaskSpec& s = spec();
  if (static_cast<int>(a.size()) != s.act_dim)
    throw InputError(s.name + " step: action", std::to_string(s.act_dim) + " values",
                     std::to_string(a.size()) + " values");
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!std::isfinite(a[i]))
      throw InputError(s.name + " step: action[" + std::to_string(i) + "]", "a finite number",
                       std::to_string(a[i]));
  if (done_)
    throw InputError(s.name + " step", "reset() before stepping a new episode",
                     steps_ == 0 ? "no reset yet" : "the episode had ended");
  if (s.hooks) return step_hooks(a, r);
  double x0 = d_->qpos[0];
  double ctrl = 0;
  for (int i = 0; i < s.act_dim; ++i) {
    d_->ctrl[i] = a[i];
    ctrl += a[i] * a[i];
  }
  for (int k = 0; k < s.frame_skip; ++k) mj_step(m, d_);
  ++steps_;
  double dt = model_->dt();
  r.info.x_position = d_->qpos[0];
  r.info.x_velocity = (d_->qpos[0] - x0) / dt;
  r.info.reward_forward = s.forward_weight * r.info.x_velocity;
  r.info.reward_ctrl = -s.ctrl_cost_weight * ctrl;
  r.info.reward_healthy = s.healthy_reward;
  r.reward = r.info.reward_forward + r.info.reward_healthy + r.info.reward_ctrl;
  r.terminated = !is_healthy(s, d_->qpos, d_->qvel, m->nq, m->nv);
  r.truncated = steps_ >= s.max_episode_steps;
  r.obs.resize(s.obs_dim);
  observe_into(r.obs.data());
  done_ = r.terminated || r.truncated;
}

void Env::step_hooks(std::span<const double> a, StepResult& r) {
  const mjModel* m = model_->raw();
  const TaskSpec& s = spec();
  s.hooks->act(m, d_, a.data());
  for (int k = 0; k < s.frame_skip; ++k) mj_step(m, d_);
  if (s.hooks->forward_after_step) mj_forward(m, d_);
  ++steps_;
  r.obs.resize(s.obs_dim);
  observe_into(r.obs.data());
  StepOutcome o = s.hooks->outcome(m, d_, a.data(), r.obs.data());
  r.info = StepInfo{};
  r.info.success = o.success;
  r.reward = o.reward;
  r.terminated = o.terminated;
  r.truncated = steps_ >= s.max_episode_steps;
  done_ = r.terminated || r.truncated;
}

int Env::nmocap() const { return model_->raw()->nmocap; }

std::vector<double> Env::mocap() const {
  std::vector<double> v;
  for (int b = 0; b < nmocap(); ++b) {
    v.insert(v.end(), d_->mocap_pos + 3 * b, d_->mocap_pos + 3 * b + 3);
    v.insert(v.end(), d_->mocap_quat + 4 * b, d_->mocap_quat + 4 * b + 4);
  }
  return v;
}

void Env::set_mocap(std::span<const double> p) {
  if (static_cast<int>(p.size()) != 7 * nmocap())
    throw InputError(spec().name + " set_mocap",
                     std::to_string(7 * nmocap()) + " values (pos, quat per mocap body)",
                     std::to_string(p.size()));
  for (int b = 0; b < nmocap(); ++b) {
    for (int k = 0; k < 3; ++k) d_->mocap_pos[3 * b + k] = p[7 * b + k];
    for (int k = 0; k < 4; ++k) d_->mocap_quat[4 * b + k] = p[7 * b + 3 + k];
  }
  mj_forward(model_->raw(), d_);
}

std::vector<double> Env::qpos() const { return std::vector<double>(d_->qpos, d_->qpos + nq()); }
std::vector<double> Env::qvel() const { return std::vector<double>(d_->qvel, d_->qvel + nv()); }

void Env::set_state(std::span<const double> qpos, std::span<const double> qvel) {
  if (static_cast<int>(qpos.size()) != nq() || static_cast<int>(qvel.size()) != nv())
    throw InputError(spec().name + " set_state",
                     "qpos of " + std::to_string(nq()) + " and qvel of " + std::to_string(nv()) + " values",
                     std::to_string(qpos.size()) + " and " + std::to_string(qvel.size()));
  for (int i = 0; i < nq(); ++i) d_->qpos[i] = qpos[i];
  for (int i = 0; i < nv(); ++i) d_->qvel[i] = qvel[i];
  mj_forward(model_->raw(), d_);
  if (done_) {
    done_ = false;
    steps_ = 0;
  }
}

}  // namespace boms::envs
