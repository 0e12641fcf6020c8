// The registry of seed streams: every named stream boms derives from a seed,
// with what it seeds. A component takes its randomness from one of these
// (core::Rng::derive(stream[, index | suffix]), core::stream_seed(seed,
// stream[, index])), never from a string literal or arithmetic on a seed
// (CTest Streams.EveryStreamIsRegistered). A stream's name is its identity:
// renaming one moves every number made from it, so names stay as they are
// even where two read alike ("select" and "selector" seed different things).
// docs/ARCHITECTURE.md, "How a seed flows", lists every stream here
// (CTest Streams.ArchitectureListsEveryStream). Torch-free.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

namespace boms::core {

struct Stream {
  enum class Form {
    plain,     // derive(stream)
    indexed,   // derive(stream, index): a family (iteration t, candidate i, trial k, ...)
    suffixed,  // derive(stream, suffix): the name plus a key (a candidate's hash, a dataset kind)
  };
  std::string_view name;
  Form form;
  std::string_view seeds;  // what it seeds (for the docs)
};

namespace streams {
using F = Stream::Form;
// Selection.
inline constexpr Stream select{"select", F::plain,
                               "the selector of a run or a session (Python's Selector(seed=S))"};
inline constexpr Stream selector{"selector", F::plain,
                                 "the selector of one bench replay, from its trial's stream"};
inline constexpr Stream fit{"fit", F::indexed, "the selector's hyperparameter restarts after tell n"};
inline constexpr Stream bank_trial{"bank-trial", F::indexed, "bench replay trial k"};
inline constexpr Stream returns{"returns", F::plain, "a bench replay's draws of stored episode returns"};
inline constexpr Stream premise_shuffle{"premise-shuffle", F::plain, "the premise's permutation null"};
// Distances.
inline constexpr Stream distance_states{"distance-states", F::plain,
                                        "the states the distance rows are taken on"};
inline constexpr Stream distance{"distance", F::indexed,
                                 "the row computed at iteration t of a run or a session"};
inline constexpr Stream oracle_distance{"oracle-distance", F::indexed, "row i of the oracle's full matrices"};
inline constexpr Stream bank_row{"bank-row", F::indexed, "candidate i's rows in a bank"};
inline constexpr Stream fixed_policy_distance{"fixed-policy-distance", F::plain,
                                              "the fixed-policy ablations' matrices"};
inline constexpr Stream fixed_policy_rollout{"fixed-policy-rollout", F::indexed,
                                             "row i's rollout of a fixed policy in model i"};
inline constexpr Stream fixed_policy_row{"fixed-policy-row", F::indexed, "row i of a fixed-policy matrix"};
// Evaluation.
inline constexpr Stream evaluation{"evaluation", F::indexed,
                                   "evaluation index t's episodes (the index blocks below)"};
inline constexpr Stream episode{"episode", F::indexed,
                                "environment i's reset within a batch of episodes (a child stream)"};
inline constexpr Stream eval{
    "eval", F::indexed, "`boms online`'s evaluation at step t; `boms select demo`'s noise for problem k"};
// Policies.
inline constexpr Stream policy_shared{"policy-shared", F::plain,
                                      "every candidate's policy under [policy] seeds = \"shared\""};
inline constexpr Stream mopo_policy{"mopo-policy/", F::suffixed,
                                    "a candidate's policy under \"per-candidate\" (suffix: its hash)"};
inline constexpr Stream planner_prior{
    "planner-prior", F::plain, "of seed 0: the planner's prior and value, the same for every run seed"};
inline constexpr Stream planner_noise{"planner-noise", F::indexed, "the planner's noise at reset s"};
inline constexpr Stream row{"row", F::indexed, "the planner noise of batch row b (a child of planner-noise)"};
inline constexpr Stream finetune_base{"finetune-base", F::plain,
                                      "of seed 0: the finetune arm's base, the same for every run seed"};
inline constexpr Stream fqe_rows{"fqe-rows", F::plain, "the transitions FQE of a planner fits on"};
inline constexpr Stream fqe_actions{"fqe-actions", F::plain, "a planner's actions at those transitions"};
inline constexpr Stream influence_states{"influence-states", F::plain,
                                         "the data states `boms policies influence` plans at"};
inline constexpr Stream influence_noise{"influence-noise", F::indexed,
                                        "`boms policies influence`'s noise draw r (rows: stream row)"};
inline constexpr Stream rambo_adversary{"rambo-adversary", F::plain, "RAMBO's model-phase sampling"};
inline constexpr Stream rambo_holdout{"rambo-holdout", F::plain, "the RAMBO candidates' holdout split"};
inline constexpr Stream rambo_start{"rambo-start", F::indexed, "the RAMBO run started from candidate i"};
inline constexpr Stream online{"online", F::indexed, "`boms online`'s episodes from step t"};
// Models.
inline constexpr Stream dynamics{"dynamics", F::indexed, "candidate ensemble s's training"};
inline constexpr Stream model_check_sample{"model-check-sample", F::plain, "`boms mopo check`'s model draws"};
inline constexpr Stream model_check_episode{"model-check-episode", F::indexed,
                                            "`boms mopo check`'s episode e"};
inline constexpr Stream model_check_from_data{"model-check-from-data", F::indexed,
                                              "`boms mopo check`'s reset k from a data state"};
// Datasets and environments.
inline constexpr Stream data{"data-", F::suffixed, "a dataset by protocol (suffix: its kind)"};
inline constexpr Stream dataset_actions{"dataset-actions", F::plain,
                                        "the noise of the dataset protocol's policy, random or behavior"};
inline constexpr Stream demonstrator{"demonstrator", F::plain, "the noise of a manipulation demonstrator"};
inline constexpr Stream cloned_demos{"cloned-demos", F::plain,
                                     "the demonstrations a cloned dataset learns from"};
inline constexpr Stream cloned_bc_init{"cloned-bc-init", F::plain, "the cloned policy's initial weights"};
inline constexpr Stream cloned_bc{"cloned-bc", F::plain, "the cloned policy's minibatches"};
inline constexpr Stream cloned_actions{"cloned-actions", F::plain, "the cloned policy's action noise"};
inline constexpr Stream cloned_rollouts{"cloned-rollouts", F::plain, "the cloned policy's episodes"};
inline constexpr Stream replay_actions{"replay-actions", F::plain, "a medium-replay dataset's policy noise"};
inline constexpr Stream replay_uniform{"replay-uniform", F::plain,
                                       "a medium-replay dataset's uniform actions"};
inline constexpr Stream collect{"collect", F::plain, "a collection's first resets"};
inline constexpr Stream resets{"resets", F::plain, "a collection's later resets"};
inline constexpr Stream env_random_policy{"env-random-policy", F::plain,
                                          "`boms env rollout`'s random policy"};
inline constexpr Stream env_policy_noise{"env-policy-noise", F::plain, "`boms env rollout`'s policy noise"};
inline constexpr Stream env_action_noise{"env-action-noise", F::plain, "`boms env rollout --noise`"};
// `boms select demo`'s synthetic problems.
inline constexpr Stream problem{"problem", F::indexed, "synthetic problem k"};
inline constexpr Stream boms{"boms", F::indexed, "BOMS's selector on synthetic problem k"};
inline constexpr Stream random{"random", F::indexed, "Random's selector on synthetic problem k"};
}  // namespace streams

// Every stream above, in order (docs and tests).
const std::vector<Stream>& all_streams();

// Index blocks of the "evaluation" stream: evaluation t of a run is index t
// (1, 2, ...); the one-shot baselines and the whole-set evaluations have
// blocks of their own, so no two evaluations share their episodes' starts.
namespace evaluation_block {
inline constexpr std::uint64_t validation = 1000000;  // the Validation baseline's pick
inline constexpr std::uint64_t ope = 2000000;         // the OPE baseline's pick
inline constexpr std::uint64_t oracle = 3000000;      // + i: candidate i (`--oracle`, `boms policies eval`)
inline constexpr std::uint64_t bank = 4000000;        // + i: candidate i's bank episodes
}  // namespace evaluation_block

// The learning-curve diagnostics (`boms mopo train|curves`, `boms rambo
// train`) evaluate epoch e on episode seeds curve_episodes + e for every run,
// so curves of different runs start from the same states.
inline constexpr std::uint64_t curve_episodes = 1000;

}  // namespace boms::core
