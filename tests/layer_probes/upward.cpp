// Must not compile: select/ is below loop/, so its include path has no loop/.
#include "loop/profile.hpp"
int probe_upward() { return 0; }
