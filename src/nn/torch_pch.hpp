// Precompiled header for every target that includes LibTorch.
#pragma once
#include <torch/torch.h>
