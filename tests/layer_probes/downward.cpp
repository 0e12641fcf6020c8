// Must compile: select/ sees itself and core/ below it.
#include "core/error.hpp"
#include "select/selector.hpp"
int probe_downward() { return 0; }
