// `boms bench --bank FILE...`: the paper's regret tables and the kernel's
// premise, replayed from banks (src/bank/).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "bank/bank.hpp"
#include "bank/tables.hpp"
#include "cli_common.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "distance/variants.hpp"
#include "select/presets.hpp"

namespace boms::cli {

namespace {

struct BenchCli {
  std::vector<std::string> banks;
  bank::BenchOptions o;
  std::string out;
  std::string select;
  std::string normalize = "paper";
};

// --methods are known names; --select is given exactly with boms-custom, whose config it reads.
void check_methods_and_custom(BenchCli& c) {
  for (const auto& m : c.o.methods) {
    const auto names = bank::method_names();
    if (std::find(names.begin(), names.end(), m) == names.end())
      throw InputError(
          "--methods",
          "a list of boms, boms-tuned, boms-authors, boms-independent, boms-custom, random, validation, ope",
          "'" + m + "'");
  }
  const bool custom = std::find(c.o.methods.begin(), c.o.methods.end(), "boms-custom") != c.o.methods.end();
  if (custom != !c.select.empty())
    throw InputError("--select", "a [select] file exactly when --methods lists boms-custom",
                     custom ? "boms-custom without --select" : "--select without boms-custom in --methods");
  if (custom) {
    auto cfg = core::Config::load_file(c.select);
    c.o.trial.custom =
        std::make_shared<const select::BomsConfig>(select::config_from_toml(cfg.section("select")));
    cfg.check_all_used();
    c.o.trial.custom_label = std::filesystem::path(c.select).stem().string();
  }
}

void run_bench(BenchCli& c, std::uint64_t seed) {
  check_methods_and_custom(c);
  c.o.trial.normalization = bank::normalization_from_name(c.normalize);
  c.o.seed = seed;
  std::vector<bank::Bank> banks;
  for (const auto& f : c.banks) banks.push_back(bank::read_bank(f));
  bank::disambiguate_labels(banks);
  const auto t = bank::bench_tables(banks, c.o);
  const bool success =
      std::any_of(banks.begin(), banks.end(), [](const bank::Bank& b) { return b.has_successes(); });
  if (c.out.empty()) {
    std::printf("%s\n%s%s", t.regret_md.c_str(), success ? (t.success_md + "\n").c_str() : "",
                t.premise_md.c_str());
    return;
  }
  std::filesystem::create_directories(c.out);
  std::vector<std::pair<std::string, const std::string*>> files = {
      {"regret.md", &t.regret_md},     {"regret.csv", &t.regret_csv}, {"premise.md", &t.premise_md},
      {"premise.csv", &t.premise_csv}, {"curves.csv", &t.curves_csv}, {"rewards.md", &t.rewards_md},
      {"rewards.csv", &t.rewards_csv}, {"banks.md", &t.banks_md},     {"banks.csv", &t.banks_csv}};
  if (success) {  // banks of tasks with a success rule (pen, door)
    files.emplace_back("success.md", &t.success_md);
    files.emplace_back("success.csv", &t.success_csv);
  }
  for (const auto& [name, text] : files) core::write_file_atomic(c.out + "/" + name, *text);
  std::printf("%s\nwrote %s/{regret,rewards,%spremise,banks}.{md,csv} and curves.csv\n", t.regret_md.c_str(),
              c.out.c_str(), success ? "success," : "");
}

}  // namespace

void register_bench(CLI::App& app, const GlobalOptions& g) {
  auto c = std::make_shared<BenchCli>();
  auto* b = app.add_subcommand("bench",
                               "Replay selection on banks: normalized regret tables (the paper's format) and "
                               "the kernel's premise");
  b->add_option("--bank", c->banks, "Bank files (boms-bank/1 JSON), one per dataset")->required();
  b->add_option("--methods", c->o.methods,
                "Methods: boms, boms-tuned, boms-authors, boms-independent (the paper preset on independent "
                "arms: lengthscale 1e-6 x the median), boms-custom (needs --select), random, validation, ope")
      ->delimiter(',')
      ->default_str("boms,random,validation,ope");
  b->add_option("--trials", c->o.trials, "Trials per method and bank")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  b->add_option("--T", c->o.trial.T, "Evaluations per trial (the largest T column)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  b->add_option("--K", c->o.trial.K, "Stored returns drawn (without replacement) per evaluation")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  b->add_option("--shuffles", c->o.shuffles, "Relabellings of the returns for the premise's permutation null")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  b->add_option("--kernel", c->o.trial.variant,
                "The bank's distance variant the BOMS methods use: " + distance::distance_variant_help())
      ->capture_default_str();
  b->add_option("--against-kernel", c->o.against_variant,
                "Also mark each BOMS cell +P / -P: ahead of / behind BOMS (paper preset) with this distance "
                "variant instead of --kernel, paired over the same trial seeds (a kernel variant against "
                "the paper distance: --kernel paper-l5 --against-kernel paper)");
  b->add_option("--select", c->select,
                "TOML file whose [select] table configures boms-custom (keys as in boms run's "
                "[select]; its preset key is the base); labelled by the file's name");
  b->add_option("--normalize", c->normalize,
                "Regret normalization: paper (100 x regret / best true value, 100 a return of 0; needs a "
                "positive best) or range (100 x regret / (best - worst), 100 the worst candidate; returns "
                "of any sign, such as costs; not comparable with the paper's numbers)")
      ->capture_default_str();
  b->add_option("--ensemble-size", c->o.ensemble_size,
                "Candidates per ensemble (the profile's keep_last; a bank lists them ensemble by ensemble): "
                "the banks table adds ICC(1) of the true values by ensemble, with its 95% interval and p "
                "(0: no such column)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  b->add_option("--out", c->out,
                "Folder for regret, rewards and premise tables (.md, .csv) and curves.csv (default: print)");
  b->callback([c, &g] { run_bench(*c, g.seed); });
}

}  // namespace boms::cli
