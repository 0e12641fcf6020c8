#include "select/presets.hpp"

#include "core/error.hpp"

namespace boms::select {

namespace {
// A named choice from the [select] table: an unknown name is a ConfigError
// naming the file and key (as a value of the wrong type is).
template <class Parse>
auto config_choice(const core::Config& t, const std::string& key, const std::string& fallback, Parse parse) {
  const std::string v = t.get(key, fallback);
  try {
    return parse(v);
  } catch (const InputError& e) {
    throw ConfigError(t.source() + ": select." + key, e.expected(), e.found());
  }
}
}  // namespace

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

BomsConfig config_from_toml(const core::Config& t, const std::string& base, int generation) {
  BomsConfig c = preset(t.get("preset", base), generation);
  c.kernel = config_choice(t, "kernel", to_string(c.kernel), parse_kernel_type);
  c.lengthscale_mode =
      config_choice(t, "lengthscale_mode", to_string(c.lengthscale_mode), parse_lengthscale_mode);
  c.lengthscale = t.get("lengthscale", c.lengthscale);
  c.outputscale = t.get("outputscale", c.outputscale);
  c.noise_mode = config_choice(t, "noise", to_string(c.noise_mode), parse_noise_mode);
  c.noise_floor = t.get("noise_floor", c.noise_floor);
  c.acquisition.type = config_choice(t, "acquisition", to_string(c.acquisition.type), parse_acquisition_type);
  c.acquisition.delta = t.get("delta", c.acquisition.delta);
  c.acquisition.beta_scale = t.get("beta_scale", c.acquisition.beta_scale);
  c.acquisition.ucb_coef = t.get("ucb_coef", c.acquisition.ucb_coef);
  c.acquisition.nei_samples = t.get("nei_samples", c.acquisition.nei_samples);
  c.recommend = config_choice(t, "recommend", to_string(c.recommend), parse_recommend_mode);
  c.allow_repeats = t.get("allow_repeats", c.allow_repeats);
  c.fit.restarts = t.get("fit_restarts", c.fit.restarts);
  c.score_prior = t.get("score_prior", c.score_prior);
  c.score = t.get("score", c.score);
  c.score_first = t.get("score_first", c.score_first);
  c.indefinite = config_choice(t, "indefinite", to_string(c.indefinite), parse_indefinite_mode);
  c.negative_variance =
      config_choice(t, "negative_variance", to_string(c.negative_variance), parse_negative_variance);
  c.repeats = config_choice(t, "repeats", to_string(c.repeats), parse_repeats);
  c.distances = config_choice(t, "distances", to_string(c.distances), parse_distance_source);
  require_config(c.score == "fqe" || c.score == "validation", t.source() + ": select.score",
                 "fqe or validation", "'" + c.score + "'");
  require_config(c.score_prior >= 0, t.source() + ": select.score_prior", ">= 0",
                 std::to_string(c.score_prior));
  require_config(c.lengthscale > 0, t.source() + ": select.lengthscale", "> 0",
                 std::to_string(c.lengthscale));
  require_config(c.outputscale > 0, t.source() + ": select.outputscale", "> 0",
                 std::to_string(c.outputscale));
  require_config(c.noise_floor >= 0, t.source() + ": select.noise_floor", ">= 0",
                 std::to_string(c.noise_floor));
  require_config(c.acquisition.delta > 0 && c.acquisition.delta < 1, t.source() + ": select.delta",
                 "in (0, 1)", std::to_string(c.acquisition.delta));
  require_config(c.acquisition.nei_samples > 0, t.source() + ": select.nei_samples", "> 0",
                 std::to_string(c.acquisition.nei_samples));
  return c;
}

}  // namespace boms::select
