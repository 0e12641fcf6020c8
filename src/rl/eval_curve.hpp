// A learning curve of online SAC (rl::OnlineSacTrainer): one evaluation per
// row of curve.csv. No LibTorch: the CLI and the behavior-policy tools read it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace boms::rl {

// One evaluation of an online run's learning curve (curve.csv).
struct EvalPoint {
  std::int64_t step = 0;
  double mean_return = 0, std_return = 0, normalized = 0;
  double wall_seconds = 0;
  double alpha = 0, critic_loss = 0;
};
std::vector<EvalPoint> read_curve_csv(const std::string& path);
void write_curve_csv(const std::string& path, const std::vector<EvalPoint>& curve);

}  // namespace boms::rl
