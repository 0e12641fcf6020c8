// Thread settings for LibTorch and OpenBLAS. On a 2-core machine the two
// thread pools compete; boms runs OpenBLAS single-threaded and gives LibTorch
// the intra-op threads (measured in docs/PERFORMANCE.md).
#pragma once

namespace boms::nn {

// n <= 0: the default (1 intra-op thread: small networks gain nothing from more).
void set_threads(int n);
int threads();

}  // namespace boms::nn
