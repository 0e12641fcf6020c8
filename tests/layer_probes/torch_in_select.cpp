// Must not compile: select/ builds without LibTorch.
#include <torch/torch.h>
int probe_torch() { return 0; }
