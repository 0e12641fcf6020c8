// The compute device (nn/device.hpp): device specs and their errors, policy
// files that load on another device, and an audit that every learner, the
// planner, FQE, the distance rows and evaluation put their tensors on the
// device asked for. The audit runs on LibTorch's meta device (shapes without
// data), which every CPU build has: a tensor made on the host where the
// device was asked for fails the first operation that mixes the two.
#include <ATen/core/dispatch/Dispatcher.h>
#include <gtest/gtest.h>
#include <torch/library.h>

#include <filesystem>

#include "core/error.hpp"
#include "distance/model_distance.hpp"
#include "envs/vec_env.hpp"
#include "nn/device_tensor.hpp"
#include "nn/serialize.hpp"
#include "rl/actor_file.hpp"
#include "rl/finetune.hpp"
#include "rl/fqe.hpp"
#include "rl/mopo.hpp"
#include "rl/planner.hpp"
#include "rl/policy.hpp"
#include "rl/rambo.hpp"
#include "rl/sac.hpp"
#include "rl/stacked_sac.hpp"
#include "test_util.hpp"

using namespace boms;

namespace {

// LibTorch 1.13 has meta kernels for most operators but not all (abs, the
// norms, ...). For those, this test program runs the operator on host zeros
// of the same shapes and returns meta tensors of the result's shapes, so the
// audit goes on through a whole training step. It keeps the device check:
// a host tensor (other than a 0-dim scalar) among the arguments is the same
// error a kernel with device checks gives.
void meta_via_host(const c10::OperatorHandle& op, torch::jit::Stack* stack) {
  const auto n = op.schema().arguments().size();
  std::vector<std::pair<at::Tensor, at::Tensor>> stand_ins;  // (meta argument, its host zeros)
  auto to_host = [&](const at::Tensor& t) -> at::Tensor {
    if (!t.defined()) return t;
    if (t.is_meta()) {
      auto c = at::zeros(t.sizes(), t.options().device(at::kCPU));
      stand_ins.emplace_back(t, c);
      return c;
    }
    TORCH_CHECK(t.dim() == 0,
                "Expected all tensors to be on the same device, but found at least two devices, meta and ",
                t.device(), "! (", op.schema().name(), ")");
    return t;
  };
  for (auto i = stack->size() - n; i < stack->size(); ++i) {
    auto& v = (*stack)[i];
    if (v.isTensor()) {
      v = to_host(v.toTensor());
    } else if (v.isTensorList()) {
      std::vector<at::Tensor> l;
      for (const at::Tensor& t : v.toTensorVector()) l.push_back(to_host(t));
      v = c10::IValue(l);
    }
  }
  op.callBoxed(stack);
  at::AutoDispatchBelowADInplaceOrView below;
  auto back = [&](const at::Tensor& r) -> at::Tensor {
    for (auto& [meta, host] : stand_ins)
      if (r.is_same(host)) {
        if (!meta.sizes().equals(host.sizes())) meta.resize_(host.sizes());
        return meta;
      }
    return at::empty(r.sizes(), r.options().device(at::kMeta));
  };
  for (auto& [meta, host] : stand_ins)  // out= arguments the operator resized
    if (!meta.sizes().equals(host.sizes())) meta.resize_(host.sizes());
  const auto outs = op.schema().returns().size();
  for (auto i = stack->size() - outs; i < stack->size(); ++i) {
    auto& v = (*stack)[i];
    if (v.isTensor()) {
      v = back(v.toTensor());
    } else if (v.isTensorList()) {
      std::vector<at::Tensor> l;
      for (const at::Tensor& t : v.toTensorVector()) l.push_back(back(t));
      v = c10::IValue(l);
    }
  }
}

}  // namespace

TORCH_LIBRARY_IMPL(_, Meta, m) { m.fallback(torch::CppFunction::makeFromBoxedFunction<&meta_via_host>()); }
// A scalar read from a meta tensor (a loss logged with item()) reads as 0.
TORCH_LIBRARY_IMPL(aten, Meta, m) {
  m.impl("_local_scalar_dense", [](const at::Tensor&) -> at::Scalar { return at::Scalar(0); });
}

namespace {

constexpr int kOd = 11, kAd = 3;  // hopper's sizes: its termination rule and simulator are used

data::Dataset synthetic_data(int rows, std::uint64_t seed) {
  auto gen = nn::make_generator(seed);
  auto obs = 0.1 * torch::randn({rows, kOd}, gen);
  obs.select(1, 0).add_(1.25);
  auto next = obs + 0.01 * torch::randn({rows, kOd}, gen);
  auto act = torch::tanh(torch::randn({rows, kAd}, gen));
  data::Dataset d;
  d.obs_dim = kOd;
  d.act_dim = kAd;
  auto push = [](std::vector<float>& v, const torch::Tensor& t) {
    auto c = t.contiguous();
    v.assign(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  };
  push(d.observations, obs);
  push(d.next_observations, next);
  push(d.actions, act);
  d.rewards.assign(rows, 1.0f);
  d.terminals.assign(rows, 0);
  d.timeouts.assign(rows, 0);
  for (int i = 49; i < rows; i += 50) d.timeouts[i] = 1;
  return d;
}

dynamics::EnsembleConfig small_ensemble() {
  dynamics::EnsembleConfig cfg;
  cfg.members = 3;
  cfg.elites = 2;
  cfg.hidden = {16, 16};
  cfg.weight_decay = {1e-5, 1e-5, 1e-5};
  cfg.batch_size = 64;
  cfg.max_epochs = 2;
  return cfg;
}

dynamics::ProbabilisticEnsemble random_ensemble(std::uint64_t seed) {
  dynamics::ProbabilisticEnsemble m(kOd, kAd, small_ensemble());
  auto gen = nn::make_generator(seed);
  m->reset(gen);
  return m;
}

rl::SacConfig small_sac() {
  rl::SacConfig c;
  c.hidden = {16, 16};
  c.batch_size = 32;
  return c;
}

rl::MopoConfig small_mopo() {
  rl::MopoConfig c;
  c.sac = small_sac();
  c.epochs = 1;
  c.steps_per_epoch = 6;
  c.rollout_freq = 3;
  c.rollout_batch = 20;
  c.rollout_length = 2;
  return c;
}

bool on(const torch::nn::Module& m, torch::Device d) {
  for (const auto& p : m.parameters())
    if (p.device() != d) return false;
  for (const auto& b : m.buffers())
    if (b.device() != d) return false;
  return true;
}

// Every test leaves the device as it found it: the CPU.
class DeviceAudit : public ::testing::Test {
 protected:
  void SetUp() override { nn::set_device_for_tests(torch::kMeta); }
  void TearDown() override { nn::set_device_for_tests(torch::kCPU); }
  const torch::Device meta{torch::kMeta};
  const data::Dataset d = synthetic_data(200, 1);
};

}  // namespace

TEST(Device, SpecsAreCheckedAndCudaNeedsACudaBuild) {
  EXPECT_THROW(nn::set_device("gpu"), InputError);
  EXPECT_THROW(nn::set_device("cuda:x"), InputError);
  EXPECT_THROW(nn::set_device("CPU"), InputError);
  if (!torch::cuda::is_available()) {
    try {
      nn::set_device("cuda:0", "--device");
      FAIL() << "cuda accepted by a LibTorch without CUDA";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("no CUDA"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("--device"), std::string::npos) << e.what();
    }
  }
  nn::set_device("cpu");
  EXPECT_EQ(nn::device_name(), "cpu");
  EXPECT_TRUE(nn::device().is_cpu());
  nn::set_device_default("cuda:7", "profile");  // --device (here: set_device) wins over a profile
  EXPECT_EQ(nn::device_name(), "cpu");
}

// The audit is not vacuous: a host tensor meeting a device tensor fails.
TEST_F(DeviceAudit, AHostTensorMeetingTheDeviceFails) {
  auto dev = torch::zeros({4}, nn::options());
  EXPECT_TRUE(dev.is_meta());
  EXPECT_THROW((void)(dev + torch::zeros({4})), c10::Error);
  EXPECT_TRUE(nn::host(dev).is_cpu());
  EXPECT_EQ(nn::scalar(dev.sum()), 0.0);
}

TEST_F(DeviceAudit, EnsembleTrainingAndItsRollouts) {
  auto m = dynamics::train_ensemble(d, small_ensemble(), 3, {}, "");
  EXPECT_TRUE(on(*m, meta));
  auto gen = nn::make_generator(4);
  auto obs = torch::zeros({5, kOd}, nn::options()), act = torch::zeros({5, kAd}, nn::options());
  auto st = m->step(obs, act, gen, true);
  EXPECT_TRUE(st.next_obs.is_meta() && st.reward.is_meta() && st.penalty.is_meta());
  EXPECT_TRUE(m->mean_step(obs, act).next_obs.is_meta());
}

TEST_F(DeviceAudit, SacStackedSacAndMopo) {
  rl::Sac sac(kOd, kAd, small_sac(), 5);
  rl::ReplayBuffer real(d.size(), kOd, kAd);
  real.add_batch(rl::dataset_batch(d));
  const double o[kOd] = {1.25}, a[kAd] = {0.1, 0.2, 0.3};
  real.add(o, a, 1.0, o, false);  // a host row into the device storage
  for (int u = 0; u < 3; ++u) sac.update(real.sample(32, sac.generator()));
  EXPECT_TRUE(on(*sac.actor(), meta) && on(*sac.critic(), meta));
  EXPECT_EQ(sac.act(std::vector<double>(kOd, 0.0), true).size(), static_cast<std::size_t>(kAd));

  rl::StackedSac stacked(kOd, kAd, small_sac(), {1, 2});
  auto b = rl::stack_batches({real.sample(32, sac.generator()), real.sample(32, sac.generator())});
  EXPECT_EQ(stacked.update(b).size(), 2u);
  EXPECT_TRUE(stacked.sample_action(1, b.obs[1]).is_meta());
  EXPECT_TRUE(on(*stacked.actor(0), meta));

  rl::Mopo mopo(envs::task_spec("hopper"), d, random_ensemble(6), small_mopo(), 7);
  mopo.train();
  EXPECT_EQ(mopo.stats().updates, 6);
  EXPECT_TRUE(on(*mopo.sac().actor(), meta));
}

TEST_F(DeviceAudit, RamboAndTheFineTune) {
  rl::RamboConfig rc;
  rc.policy = small_mopo();
  rc.bc_epochs = 1;
  rc.bc_batch = 64;
  rc.adv_steps = 2;
  rc.adv_batch = 16;
  rc.adv_weight = 0.1;
  rl::Rambo rambo(envs::task_spec("hopper"), d, random_ensemble(8), rc, 9);
  rambo.pretrain_bc();
  rambo.adversarial_phase();

  rl::FinetuneConfig fc;
  fc.tune = small_mopo();
  fc.bc_epochs = 1;
  fc.bc_batch = 64;
  fc.base_updates = 3;
  fc.updates = 4;
  auto base = rl::train_finetune_base(d, fc, 10);
  EXPECT_TRUE(on(*base.actor(), meta) && on(*base.critic(), meta));
}

TEST_F(DeviceAudit, FqePlannerDistanceRowsAndEvaluation) {
  nn::TanhGaussianActor actor(kOd, kAd, std::vector<int>{16, 16});
  auto policy = rl::make_actor_policy(actor);
  EXPECT_TRUE(on(*actor, meta));
  rl::FqeConfig fq;
  fq.hidden = {16};
  fq.batch_size = 32;
  fq.updates = 3;
  (void)rl::fqe_estimate(d, *policy, fq, 11, 100);

  rl::PlannerConfig pc;
  pc.hidden = {16};
  pc.prior_updates = 3;
  pc.prior_batch = 32;
  pc.horizon = 2;
  pc.population = 6;
  pc.value_horizon = 5;
  auto prior = rl::train_planner_prior(d, pc, 12);
  EXPECT_TRUE(on(*prior, meta));
  rl::MppiPlanner planner(envs::task_spec("hopper"), random_ensemble(13), prior, pc, 14);
  planner.reset(4, 1);
  EXPECT_TRUE(planner.act(torch::zeros({4, kOd}), false).is_meta());
  EXPECT_TRUE(planner.act_states(torch::zeros({5, kOd}), false, 2).is_meta());
  (void)rl::fqe_estimate(d, planner, fq, 15, 20);  // FQE on the planner's actions

  std::vector<dynamics::ProbabilisticEnsemble> models = {random_ensemble(16), random_ensemble(17)};
  distance::StackedModels stacked(models);
  auto states = nn::to_device(torch::zeros({8, kOd}));
  distance::DistanceConfig dc;
  EXPECT_EQ(distance::distance_row(stacked, 0, states, distance::actor_actions(actor, 3), dc, 18).size(), 2);
  EXPECT_EQ(distance::distance_matrix(stacked, states, rl::state_actions(policy, false, 3), dc, 19).rows(),
            2);
  dc.rollout_length = 2;
  EXPECT_EQ(distance::distance_row(stacked, 1, states, distance::uniform_actions(kAd, 4), dc, 20).size(), 2);
  (void)distance::rollout_states(models[0], states, distance::uniform_actions(kAd, 5), 3,
                                 envs::task_spec("hopper"), 21);

  // Evaluation: MuJoCo on the host, one batched transfer each way per step.
  auto stats = envs::run_episodes(envs::Model::load(envs::task_spec("hopper")),
                                  rl::batch_policy(policy, true, 22), 2, 23);
  EXPECT_EQ(stats.returns.size(), 2u);
}

// Files are written from the host and load onto any device: an actor saved
// on the CPU loads onto the meta device, and its archive holds host tensors.
TEST(Device, PolicyFilesLoadOnAnotherDevice) {
  const std::string dir = test::tmpdir("device_files");
  nn::TanhGaussianActor actor(kOd, kAd, std::vector<int>{16});
  auto gen = nn::make_generator(1);
  actor->reset(gen);
  const std::string path = dir + "/actor.pt";
  rl::save_actor_module(actor, kOd, kAd, {16}, path, {{"task", "hopper"}});
  torch::serialize::InputArchive ar;
  ar.load_from(path);  // no map_location: where the file's tensors were put
  for (const auto& p : actor->named_parameters()) {
    torch::Tensor t;
    ASSERT_TRUE(ar.try_read("p/" + p.key(), t));
    EXPECT_TRUE(t.is_cpu()) << p.key();
  }
  nn::set_device_for_tests(torch::kMeta);
  auto on_meta = rl::load_actor_file(path, kOd, kAd);
  EXPECT_TRUE(on(*on_meta, torch::Device(torch::kMeta)));
  nn::set_device_for_tests(torch::kCPU);
  auto back = rl::load_actor_file(path, kOd, kAd);
  auto pa = actor->parameters(), pb = back->parameters();
  for (std::size_t k = 0; k < pa.size(); ++k) EXPECT_TRUE(torch::equal(pa[k], pb[k]));
}
