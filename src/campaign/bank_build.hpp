// `boms bank build`: a benchmark bank (src/bank/) from a candidate set. Per
// candidate (row i under candidate i's own policy): its policy, `episodes`
// evaluation returns one by one, holdout MSE, FQE estimate, and its distance
// rows for every per-policy kernel variant; then the whole-matrix variants
// (weight distance, the three fixed-policy distances). Each candidate's entry
// is its own file in the work folder, so an interrupted build resumes without
// recomputing finished candidates; workers (local processes, or the ranks of
// mpirun / srun) share the candidates through claim files.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "loop/boms_run.hpp"

namespace boms::campaign {

struct BankBuildOptions {
  loop::RunOptions run;  // task, kind, profile, seed, data/runs dirs, --dataset, --candidates, --name
  int episodes = 50;     // evaluation episodes per candidate
  // Episode k of every candidate from the same seed (the same start state and
  // policy noise: common random numbers, so the gaps between candidates carry
  // less episode noise); false: each candidate's episodes have their own seeds.
  bool shared_evaluation_seeds = false;
  int workers = 1;         // local processes (this one included); ignored under an MPI launcher
  int worker = 0, of = 1;  // this process's share (--worker/--of, or the launcher's rank and size)
  std::string out;         // the bank file ("" = results/banks/<task>-<kind>-<profile>.json)
  std::string policies;    // a policy cache to use (e.g. runs/NAME/policies of a run with the same
                           // profile and seed: its policies are reused); "" = the work folder's
  std::string command;     // the command line, recorded in the bank
  // The per-candidate distance variants to compute (bank_row_variants names);
  // empty: all of them. Multi-step variants query the policy at every step in
  // every model, which is costly for a planner.
  std::vector<std::string> rows;
};

struct BankBuildReport {
  std::string bank_file;                // written by worker 0 only ("" elsewhere)
  std::string work_dir;                 // runs/<name>/bank
  int n = 0, computed = 0, reused = 0;  // candidates; computed by this process; found finished
};

// The per-candidate distance variants a bank holds (name -> kind, alpha, l),
// and the whole-matrix ones.
std::vector<std::string> bank_row_variants();
std::vector<std::string> bank_matrix_variants();

// The rank and size of an MPI launcher (OMPI_COMM_WORLD_*, PMI_*, SLURM_PROCID / SLURM_NTASKS), or {0, 1}.
std::pair<int, int> launcher_rank();

// worker_command(k): the argv of local worker k (1..workers-1), started by
// worker 0 of a local build; unused under a launcher or with one worker.
BankBuildReport build_bank(const BankBuildOptions& o,
                           const std::function<std::vector<std::string>(int worker)>& worker_command = {});

}  // namespace boms::campaign
