#include "dynamics/probabilistic_ensemble.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>

#include "core/error.hpp"
#include "core/files.hpp"
#include "nn/device_tensor.hpp"
#include "nn/serialize.hpp"

namespace boms::dynamics {

ProbabilisticEnsembleImpl::ProbabilisticEnsembleImpl(int od, int ad, const EnsembleConfig& cfg)
    : obs_dim(od), act_dim(ad), members(cfg.members), weight_decay(cfg.weight_decay) {
  int in = od + ad, out = od + 1, prev = in;
  std::vector<int> widths = cfg.hidden;
  widths.push_back(2 * out);
  for (std::size_t l = 0; l < widths.size(); ++l) {
    std::string name = "l";  // appended, not "l" + ...: GCC 12 warns falsely (array-bounds) on the sum
    name += std::to_string(l);
    layers.push_back(register_module(name, nn::EnsembleLinear(members, prev, widths[l])));
    prev = widths[l];
  }
  // Made on the device (nn/device.hpp); reset() draws on the host and copies.
  max_logvar = register_parameter("max_logvar", torch::full({1, 1, out}, 0.5, nn::options()));
  min_logvar = register_parameter("min_logvar", torch::full({1, 1, out}, -10.0, nn::options()));
  scaler_mean = register_buffer("scaler_mean", torch::zeros({in}, nn::options()));
  scaler_std = register_buffer("scaler_std", torch::ones({in}, nn::options()));
  std::vector<std::int64_t> e(std::min(cfg.elites, cfg.members));
  std::iota(e.begin(), e.end(), 0);
  elite_index = register_buffer("elite_index", nn::to_device(torch::tensor(e, torch::kLong)));
}

void ProbabilisticEnsembleImpl::reset(torch::Generator& gen) {
  for (auto& l : layers) l->reset_truncated_normal(gen);
}

std::pair<torch::Tensor, torch::Tensor> ProbabilisticEnsembleImpl::forward(torch::Tensor x) {
  if (x.dim() == 2) x = x.unsqueeze(0).expand({members, x.size(0), x.size(1)});
  for (std::size_t l = 0; l < layers.size(); ++l) {
    x = layers[l]->forward(x);
    if (l + 1 < layers.size()) x = torch::silu(x);
  }
  const int out = obs_dim + 1;
  auto mean = x.narrow(2, 0, out);
  auto logvar = x.narrow(2, out, out);
  logvar = max_logvar - torch::softplus(max_logvar - logvar);
  logvar = min_logvar + torch::softplus(logvar - min_logvar);
  return {mean, logvar};
}

torch::Tensor ProbabilisticEnsembleImpl::standardize(const torch::Tensor& in) const {
  return (in - scaler_mean) / scaler_std;
}

void ProbabilisticEnsembleImpl::set_scaler(const torch::Tensor& mean, const torch::Tensor& std) {
  torch::NoGradGuard ng;
  scaler_mean.copy_(mean);
  scaler_std.copy_(torch::where(std < 1e-12, torch::ones_like(std), std));
}

void ProbabilisticEnsembleImpl::set_elites(const std::vector<int>& e) {
  std::vector<std::int64_t> v(e.begin(), e.end());
  torch::NoGradGuard ng;
  require(static_cast<std::int64_t>(v.size()) == elite_index.size(0), "set_elites",
          std::to_string(elite_index.size(0)) + " elites", std::to_string(v.size()));
  elite_index.copy_(torch::tensor(v, torch::kLong));
}

std::vector<int> ProbabilisticEnsembleImpl::elites() const {
  std::vector<int> e;
  const auto idx = nn::host(elite_index).contiguous();
  for (int i = 0; i < idx.size(0); ++i) e.push_back(static_cast<int>(idx.data_ptr<std::int64_t>()[i]));
  return e;
}

torch::Tensor ProbabilisticEnsembleImpl::decay_loss() const {
  torch::Tensor total = torch::zeros({}, nn::options().device(layers.front()->weight.device()));
  for (std::size_t l = 0; l < layers.size(); ++l)
    total = total + 0.5 * weight_decay[l] * layers[l]->weight.pow(2).sum();
  return total;
}

std::pair<torch::Tensor, torch::Tensor> ProbabilisticEnsembleImpl::predict_members(const torch::Tensor& obs,
                                                                                   const torch::Tensor& act) {
  return forward(standardize(torch::cat({obs, act}, 1)));
}

ProbabilisticEnsembleImpl::Step ProbabilisticEnsembleImpl::step(const torch::Tensor& obs,
                                                                const torch::Tensor& act,
                                                                torch::Generator& gen, bool with_penalty) {
  torch::NoGradGuard ng;
  auto [mean, logvar] = predict_members(obs, act);
  auto std = (0.5 * logvar).exp();
  const auto b = obs.size(0);
  auto pick = elite_index.index_select(0, nn::randint(elite_index.size(0), {b}, gen, mean.device()));
  auto rows = torch::arange(b, torch::TensorOptions(torch::kLong).device(mean.device()));
  auto m = mean.index({pick, rows}), s = std.index({pick, rows});  // [B, out]
  auto sample = m + s * nn::randn(m.sizes(), gen, m.device());
  Step st;
  st.next_obs = obs + sample.narrow(1, 0, obs_dim);
  st.reward = sample.narrow(1, obs_dim, 1);
  if (with_penalty) st.penalty = std::get<0>(std.norm(2, {2}).max(0)).unsqueeze(1);
  return st;
}

const std::vector<std::string>& ProbabilisticEnsembleImpl::penalty_kinds() {
  static const std::vector<std::string> k = {"aleatoric", "aleatoric_obs", "pairwise_diff", "ensemble_std"};
  return k;
}

std::string ProbabilisticEnsembleImpl::penalty_kind_list() {
  const auto& k = penalty_kinds();
  std::string s;
  for (std::size_t i = 0; i < k.size(); ++i) s += (i == 0 ? "" : i + 1 == k.size() ? " or " : ", ") + k[i];
  return s;
}

torch::Tensor ProbabilisticEnsembleImpl::penalty_of(const std::string& kind, const torch::Tensor& mean,
                                                    const torch::Tensor& std, int obs_dim) {
  if (kind == "aleatoric") return std::get<0>(std.norm(2, {2}).max(0)).unsqueeze(1);
  if (kind == "aleatoric_obs") return std::get<0>(std.narrow(2, 0, obs_dim).norm(2, {2}).max(0)).unsqueeze(1);
  auto m = mean.narrow(2, 0, obs_dim);  // [K, B, od]
  if (kind == "pairwise_diff") {
    auto d = (m.unsqueeze(0) - m.unsqueeze(1)).norm(2, {3});  // [K, K, B]
    return std::get<0>(d.flatten(0, 1).max(0)).unsqueeze(1);
  }
  if (kind == "ensemble_std") return m.var(0, /*unbiased=*/false).sum(1).sqrt().unsqueeze(1);
  throw InputError("penalty kind", penalty_kind_list(), "'" + kind + "'");
}

ProbabilisticEnsembleImpl::Step ProbabilisticEnsembleImpl::mean_step(const torch::Tensor& obs,
                                                                     const torch::Tensor& act) {
  torch::NoGradGuard ng;
  auto [mean, logvar] = predict_members(obs, act);
  auto m = mean.index_select(0, elite_index).mean(0);
  Step st;
  st.next_obs = obs + m.narrow(1, 0, obs_dim);
  st.reward = m.narrow(1, obs_dim, 1);
  st.penalty = std::get<0>((0.5 * logvar).exp().norm(2, {2}).max(0)).unsqueeze(1);
  return st;
}

// ------------------------------------------------------------ stop rule, elites

StopRule::StopRule(int members, double improvement, int patience)
    : best_(members, INFINITY), improvement_(improvement), patience_(patience) {}

bool StopRule::update(const std::vector<double>& losses) {
  bool improved = false;
  for (std::size_t k = 0; k < best_.size(); ++k) {
    double rel = std::isfinite(best_[k]) ? (best_[k] - losses[k]) / best_[k] : INFINITY;
    if (rel > improvement_) {
      best_[k] = losses[k];
      improved = true;
    }
  }
  since_ = improved ? 0 : since_ + 1;
  return since_ >= patience_;
}

void StopRule::restore(const std::vector<double>& best, int since) {
  require(best.size() == best_.size(), "StopRule::restore", std::to_string(best_.size()) + " members",
          std::to_string(best.size()));
  best_ = best;
  since_ = since;
}

std::vector<int> choose_elites(const std::vector<double>& mse, int elites) {
  std::vector<int> idx(mse.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return mse[a] < mse[b]; });
  idx.resize(std::min<std::size_t>(elites, idx.size()));
  return idx;
}

// ------------------------------------------------------------ training

TrainingArrays training_arrays(const data::Dataset& d) {
  const auto n = d.size();
  auto obs =
      torch::from_blob(const_cast<float*>(d.observations.data()), {n, d.obs_dim}, torch::kFloat).clone();
  auto act = torch::from_blob(const_cast<float*>(d.actions.data()), {n, d.act_dim}, torch::kFloat).clone();
  auto next =
      torch::from_blob(const_cast<float*>(d.next_observations.data()), {n, d.obs_dim}, torch::kFloat).clone();
  auto rew = torch::from_blob(const_cast<float*>(d.rewards.data()), {n, 1}, torch::kFloat).clone();
  return {nn::to_device(torch::cat({obs, act}, 1)), nn::to_device(torch::cat({next - obs, rew}, 1))};
}

namespace {

// What a training checkpoint must agree with to be resumed.
nlohmann::json training_identity(std::uint64_t seed, std::int64_t n, const EnsembleConfig& cfg) {
  return {{"seed", std::to_string(seed)},
          {"transitions", n},
          {"members", cfg.members},
          {"hidden", cfg.hidden},
          {"batch_size", cfg.batch_size}};
}

std::string epoch_base(const std::string& state_file, int epoch) {
  return state_file + "." + std::to_string(epoch);
}

nlohmann::json read_state_file(const std::string& state_file) {
  std::ifstream in(state_file);
  if (!in) throw IoError(state_file, "a readable training checkpoint", "a file that cannot be opened");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(state_file, "a training checkpoint (JSON)", e.what());
  }
  require(j.is_object() && j.contains("epoch") && j["epoch"].is_number_integer() && j.contains("stopped") &&
              j["stopped"].is_boolean(),
          state_file, "a training checkpoint with an integer \"epoch\" and a boolean \"stopped\"", j.dump());
  return j;
}

// Writes epoch E's files, then points state_file at them, then drops epoch E - 1's.
void save_training_state(const std::string& state_file, const nlohmann::json& identity, int epoch,
                         bool stopped, ProbabilisticEnsemble& model, const torch::optim::Adam& opt,
                         torch::Generator& gen, const StopRule& stop) {
  const std::string base = epoch_base(state_file, epoch);
  nn::save_module(*model, base + ".model");
  nn::save_adam(opt, base + ".adam");
  nn::save_tensors({{"gen_state", gen.get_state()},
                    {"best", torch::tensor(stop.best(), torch::kFloat64)},
                    {"since", torch::tensor(static_cast<std::int64_t>(stop.epochs_since_improvement()))}},
                   base + ".state");
  nlohmann::json j = identity;
  j["epoch"] = epoch;
  j["stopped"] = stopped;
  core::write_file_atomic(state_file, j.dump(1) + "\n");
  for (const char* ext : {".model", ".adam", ".state"})
    std::filesystem::remove(epoch_base(state_file, epoch - 1) + ext);
}

// Restores a checkpoint into the freshly set-up training; returns {epoch, stopped} ({0, false}: none).
std::pair<int, bool> load_training_state(const std::string& state_file, const nlohmann::json& identity,
                                         ProbabilisticEnsemble& model, torch::optim::Adam& opt,
                                         torch::Generator& gen, StopRule& stop) {
  if (state_file.empty() || !std::filesystem::exists(state_file)) return {0, false};
  const auto j = read_state_file(state_file);
  for (const auto& [k, v] : identity.items())
    if (!j.contains(k) || j.at(k) != v)
      throw InputError(state_file, k + " = " + v.dump() + " (this training run)",
                       (j.contains(k) ? j.at(k).dump() : std::string("no ") + k) +
                           ": the checkpoint belongs to another run; delete it to start over");
  const int epoch = j.at("epoch").get<int>();
  const std::string base = epoch_base(state_file, epoch);
  nn::load_module(*model, base + ".model");
  nn::load_adam(opt, base + ".adam");
  auto t = nn::load_tensors(base + ".state");
  gen.set_state(t.at("gen_state"));
  auto best = t.at("best").contiguous();
  stop.restore(std::vector<double>(best.data_ptr<double>(), best.data_ptr<double>() + best.numel()),
               static_cast<int>(t.at("since").item<std::int64_t>()));
  return {epoch, j.at("stopped").get<bool>()};
}

}  // namespace

int checkpointed_epoch(const std::string& state_file) {
  if (!std::filesystem::exists(state_file)) return 0;
  return read_state_file(state_file).at("epoch").get<int>();
}

void remove_training_state(const std::string& state_file) {
  if (!std::filesystem::exists(state_file)) return;
  const int e = checkpointed_epoch(state_file);
  for (const char* ext : {".model", ".adam", ".state"})
    std::filesystem::remove(epoch_base(state_file, e) + ext);
  std::filesystem::remove(state_file);
}

namespace {
// Each member's mean squared error on the holdout rows (eval mode, no gradients).
std::vector<double> holdout_mse(ProbabilisticEnsemble& model, const torch::Tensor& x,
                                const torch::Tensor& y) {
  torch::NoGradGuard ng;
  model->eval();
  auto [mean, logvar] = model->forward(x);
  auto mse =
      nn::host((mean - y.unsqueeze(0)).pow(2).mean(torch::IntArrayRef{1, 2})).to(torch::kDouble).contiguous();
  return std::vector<double>(mse.data_ptr<double>(), mse.data_ptr<double>() + mse.numel());
}
}  // namespace

ProbabilisticEnsemble train_ensemble(
    const data::Dataset& d, const EnsembleConfig& cfg, std::uint64_t seed,
    const std::function<void(const EpochReport&, ProbabilisticEnsemble&)>& on_epoch,
    const std::string& state_file) {
  require(d.size() >= 10, "train_ensemble", "a dataset of at least 10 transitions", std::to_string(d.size()));
  auto gen = nn::make_generator(seed);
  ProbabilisticEnsemble model(d.obs_dim, d.act_dim, cfg);
  model->reset(gen);
  auto arrays = training_arrays(d);
  const std::int64_t n = arrays.inputs.size(0);
  std::int64_t n_hold =
      std::min<std::int64_t>(static_cast<std::int64_t>(cfg.holdout_ratio * n), cfg.holdout_cap);
  n_hold = std::max<std::int64_t>(n_hold, 1);
  auto perm = nn::randperm(n, gen, arrays.inputs.device());
  auto hold_idx = perm.narrow(0, 0, n_hold), train_idx = perm.narrow(0, n_hold, n - n_hold);
  auto x_train = arrays.inputs.index_select(0, train_idx),
       y_train = arrays.targets.index_select(0, train_idx);
  auto x_hold = arrays.inputs.index_select(0, hold_idx), y_hold = arrays.targets.index_select(0, hold_idx);
  model->set_scaler(x_train.mean(0), x_train.std(0, false));
  x_train = model->standardize(x_train);
  x_hold = model->standardize(x_hold);
  const std::int64_t n_train = x_train.size(0), K = cfg.members, B = cfg.batch_size;
  auto boot = nn::randint(n_train, {K, n_train}, gen, x_train.device());  // a bootstrap per member
  if (!cfg.learn_max_logvar) model->max_logvar.set_requires_grad(false);
  std::vector<torch::Tensor> params;
  for (auto& q : model->parameters())
    if (q.requires_grad()) params.push_back(q);
  torch::optim::Adam opt(params, torch::optim::AdamOptions(cfg.lr));
  StopRule stop(cfg.members, cfg.improvement, cfg.patience);
  const auto identity = training_identity(seed, n, cfg);
  const auto [done, stopped] = load_training_state(state_file, identity, model, opt, gen, stop);
  if (stopped || (cfg.max_epochs > 0 && done >= cfg.max_epochs)) return model;  // nothing left to train
  for (int epoch = done + 1;; ++epoch) {
    model->train();
    // Shuffle each member's bootstrap.
    auto order =
        torch::argsort(nn::rand({K, n_train}, gen, x_train.device()), /*dim=*/1, /*descending=*/false);
    auto idx = torch::gather(boot, 1, order);
    double loss_sum = 0;
    int batches = 0;
    for (std::int64_t s = 0; s < n_train; s += B) {
      auto bi = idx.narrow(1, s, std::min(B, n_train - s));  // [K, b]
      auto flat = bi.reshape({-1});
      auto xb = x_train.index_select(0, flat).view({K, bi.size(1), -1});
      auto yb = y_train.index_select(0, flat).view({K, bi.size(1), -1});
      auto [mean, logvar] = model->forward(xb);
      auto inv_var = (-logvar).exp();
      auto mse_loss = ((mean - yb).pow(2) * inv_var).mean(torch::IntArrayRef{1, 2});
      auto var_loss = logvar.mean(torch::IntArrayRef{1, 2});
      auto loss = (mse_loss + var_loss).sum() +
                  cfg.logvar_coef * (model->max_logvar.sum() - model->min_logvar.sum()) + model->decay_loss();
      opt.zero_grad();
      loss.backward();
      opt.step();
      loss_sum += loss.item<double>();
      ++batches;
    }
    EpochReport rep;
    rep.epoch = epoch;
    rep.train_loss = loss_sum / std::max(batches, 1);
    rep.holdout_mse = holdout_mse(model, x_hold, y_hold);
    auto elites = choose_elites(rep.holdout_mse, cfg.elites);
    model->set_elites(elites);
    for (int e : elites) rep.elite_holdout_mse += rep.holdout_mse[e] / elites.size();
    bool s = stop.update(rep.holdout_mse);
    rep.stop = (s && epoch >= cfg.min_epochs) || (cfg.max_epochs > 0 && epoch >= cfg.max_epochs);
    if (on_epoch) on_epoch(rep, model);
    if (!state_file.empty())
      save_training_state(state_file, identity, epoch, rep.stop, model, opt, gen, stop);
    if (rep.stop) break;
  }
  return model;
}

}  // namespace boms::dynamics
