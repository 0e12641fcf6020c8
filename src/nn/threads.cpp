#include "nn/threads.hpp"

#include <torch/torch.h>

extern "C" void openblas_set_num_threads(int);

namespace boms::nn {

void set_threads(int n) {
  if (n <= 0) n = 1;
  openblas_set_num_threads(1);
  torch::set_num_threads(n);
}

int threads() { return torch::get_num_threads(); }

}  // namespace boms::nn
