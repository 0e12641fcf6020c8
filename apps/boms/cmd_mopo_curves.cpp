// `boms mopo curves`: learning curves of many candidate x SAC-seed policies, trained together.
#include <cstdio>
#include <fstream>
#include <memory>

#include "campaign/learning_curves.hpp"
#include "cli_common.hpp"
#include "core/error.hpp"

namespace boms::cli {

void register_mopo_curves(CLI::App* mopo) {
  auto o = std::make_shared<campaign::CurveOptions>();
  auto out = std::make_shared<std::string>();
  auto* c =
      mopo->add_subcommand("curves",
                           "MOPO learning curves for candidates x SAC seeds, all policies trained at once "
                           "as stacked networks (CSV on stdout or --out)");
  c->add_option("--candidates", o->manifest, "Candidate manifest")->required();
  c->add_option("--dataset", o->dataset, "The D4RL .hdf5 the candidates were trained on")->required();
  c->add_option("--indices", o->candidates, "Candidate indices, e.g. 0,9,29")->required()->delimiter(',');
  c->add_option("--seeds", o->seeds, "SAC seeds, e.g. 0,1,2")->delimiter(',')->default_str("0");
  c->add_option("--profile", o->profile, "Profile for the MOPO settings")->capture_default_str();
  c->add_option("--kind", o->kind, "Dataset kind, for the (h, lambda) defaults")->capture_default_str();
  c->add_option("--epochs", o->epochs, "Override the profile's MOPO epochs")->check(CLI::NonNegativeNumber);
  c->add_option("--eval-every", o->eval_every, "Epochs between evaluations")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  c->add_option("--eval-episodes", o->eval_episodes, "Episodes per evaluation")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  c->add_option("--save-dir", o->save_dir, "Save each policy's final actor here (candidate_I_seed_S.pt)");
  c->add_option("--out", *out,
                "CSV file (each row written as it arrives; default stdout); with --state, a resumed "
                "run keeps its rows up to the checkpoint and appends");
  c->add_option("--state", o->state_dir,
                "Checkpoint folder: the training state at every evaluation; an existing "
                "checkpoint resumes (long runs across sessions)");
  c->callback([o, out] {
    if (o->seeds.empty()) o->seeds = {0};
    std::FILE* f = stdout;
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(nullptr, &std::fclose);
    std::vector<std::string> kept;  // a resumed run's rows up to its checkpoint
    if (!out->empty() && !o->state_dir.empty())
      kept = campaign::curve_rows_upto(*out, campaign::curve_checkpoint_epoch(o->state_dir));
    if (!out->empty()) {
      file.reset(std::fopen(out->c_str(), "w"));
      if (!file) throw IoError(*out, "a writable CSV file", "cannot open");
      f = file.get();
    }
    std::fprintf(f, "%s\n", campaign::curve_csv_header().c_str());
    for (const auto& r : kept) std::fprintf(f, "%s\n", r.c_str());
    std::fflush(f);
    campaign::mopo_learning_curves(*o, [&](const campaign::CurveRow& r) {
      std::fprintf(f, "%s\n", campaign::curve_csv_row(r).c_str());
      std::fflush(f);
    });
  });
}

}  // namespace boms::cli
