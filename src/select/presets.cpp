#include "select/presets.hpp"

#include "core/error.hpp"
#include "core/fields.hpp"

namespace boms::select {

std::vector<std::string> preset_names() { return {"paper", "tuned", "authors"}; }

BomsConfig preset(const std::string& name, int generation) {
  require(generation >= 1 && generation <= kPresetGeneration, "preset generation",
          "1 to " + std::to_string(kPresetGeneration), std::to_string(generation));
  BomsConfig c;
  if (name == "paper") {
    c.kernel = KernelType::rbf;
    c.lengthscale_mode = LengthscaleMode::median;
    c.lengthscale = 1.0;
    c.noise_mode = NoiseMode::fixed;
    c.noise_floor = 1e-4;
    c.acquisition.type = AcquisitionType::ucb;
    c.acquisition.delta = 0.1;
    c.acquisition.beta_scale = 1.0;
    c.recommend = RecommendMode::best_observed;
    c.allow_repeats = true;
    return c;
  }
  if (name == "authors") {
    // The BOMS authors' implementation (rl-bandits-lab/BOMS), where it differs
    // from the paper's text (docs/SELECTION.md): K = exp(-d / 2) with no
    // lengthscale, noise variance 1 on standardized returns, UCB with a fixed
    // kappa of 2.5, repeats as separate observations, and the whole distance
    // matrix, symmetric, before the first evaluation.
    c = preset("paper", generation);
    c.kernel = KernelType::matern12;
    c.lengthscale_mode = LengthscaleMode::fixed;
    c.lengthscale = 2.0;
    c.noise_floor = 1.0;
    c.acquisition.type = AcquisitionType::ucb_constant;
    c.acquisition.ucb_coef = 2.5;
    c.repeats = Repeats::separate;
    c.distances = DistanceSource::matrix;
    return c;
  }
  if (name == "tuned") {
    // The paper's model, plus four changes measured in docs/SELECTION.md and
    // docs/RESULTS.md: recommend the argmax of the posterior mean among evaluated
    // candidates (robust to a lucky K-episode mean), never spend budget
    // re-evaluating a candidate, fit the lengthscale (MAP, log-normal prior at
    // the median distance) instead of fixing it at the median, and give the GP
    // the validation score (minus the holdout MSE, known for every candidate
    // before any evaluation) as a covariate of weight 0.25, first pick at
    // random. The last two were chosen on the 13 MOPO banks with held-out
    // trial seeds (scripts/tune_select.sh, scripts/tuning_compare.py).
    c = preset("paper", generation);
    c.recommend = RecommendMode::posterior_mean;
    c.allow_repeats = false;
    c.lengthscale_mode = LengthscaleMode::fitted;
    if (generation < 2) return c;  // generation 1 (boms 0.2 and earlier): no covariate
    c.score_prior = 0.25;
    c.score = "validation";
    c.score_first = false;
    return c;
  }
  throw InputError("preset", "one of paper, tuned, authors", "'" + name + "'");
}

namespace {
// The [select] keys over a preset (the preset key itself is read first).
const core::Fields<BomsConfig>& select_fields() {
  using C = BomsConfig;
  using namespace core;
  auto names = [](auto v) { return to_string(v); };
  static const Fields<C> f =
      Fields<C>()
          .choice("kernel", &C::kernel, parse_kernel_type, names)
          .choice("lengthscale_mode", &C::lengthscale_mode, parse_lengthscale_mode, names)
          .add("lengthscale", &C::lengthscale, above(0))
          .add("outputscale", &C::outputscale, above(0))
          .choice("noise", &C::noise_mode, parse_noise_mode, names)
          .add("noise_floor", &C::noise_floor, at_least(0))
          .choice(
              "acquisition", [](C& c) -> AcquisitionType& { return c.acquisition.type; },
              parse_acquisition_type, names)
          .add(
              "delta", [](C& c) -> double& { return c.acquisition.delta; }, between(0, 1, "()"))
          .add(
              "beta_scale", [](C& c) -> double& { return c.acquisition.beta_scale; }, at_least(0))
          .add(
              "ucb_coef", [](C& c) -> double& { return c.acquisition.ucb_coef; }, at_least(0))
          .add(
              "nei_samples", [](C& c) -> int& { return c.acquisition.nei_samples; }, above(0))
          .choice("recommend", &C::recommend, parse_recommend_mode, names)
          .add("allow_repeats", &C::allow_repeats)
          .add(
              "fit_restarts", [](C& c) -> int& { return c.fit.restarts; }, at_least(0))
          .add("score_prior", &C::score_prior, at_least(0))
          .one_of("score", &C::score, {"fqe", "validation"}, "fqe or validation")
          .add("score_first", &C::score_first)
          .choice("indefinite", &C::indefinite, parse_indefinite_mode, names)
          .choice("negative_variance", &C::negative_variance, parse_negative_variance, names)
          .choice("repeats", &C::repeats, parse_repeats, names)
          .choice("distances", &C::distances, parse_distance_source, names);
  return f;
}
}  // namespace

BomsConfig config_from_toml(const core::Config& t, const std::string& base, int generation) {
  return select_fields().read(t, "select", preset(t.get("preset", base), generation));
}

std::string config_to_toml(const BomsConfig& c) { return "[select]\n" + select_fields().toml(c); }

BomsConfig config_from_text(const std::string& toml, const std::string& source, const std::string& base,
                            int generation) {
  if (toml.empty()) return preset(base, generation);
  auto c = core::Config::parse(toml, source);
  auto cfg = config_from_toml(c.section("select"), base, generation);
  c.check_all_used();
  return cfg;
}

}  // namespace boms::select
