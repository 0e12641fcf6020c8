#include "nn/threads.hpp"

#include <malloc.h>
#include <torch/torch.h>

extern "C" void openblas_set_num_threads(int);

namespace boms::nn {

void set_threads(int n) {
  if (n <= 0) n = 1;
  openblas_set_num_threads(1);
  torch::set_num_threads(n);
  // Denormal floats (tiny activations and gradients late in training) are ~100x
  // slower on x86; flushing them to zero changes nothing that matters here.
  at::globalContext().setFlushDenormal(true);
  // Keep freed blocks in the heap: by default glibc returns allocations above
  // 128 KiB to the OS at every free, and each tensor or BLAS buffer of a training
  // step then page-faults afresh (15% of a SAC update under perf).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
}

int threads() { return torch::get_num_threads(); }

}  // namespace boms::nn
