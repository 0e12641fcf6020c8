// Must not compile: rl/ (the learning algorithms) is below datagen/ (datasets
// by protocol, behavior policies), so rl's include path has no datagen/.
#include "datagen/datasets.hpp"
int probe_rl_upward() { return 0; }
