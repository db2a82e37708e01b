#include "ironbag/core/version.hpp"

namespace ironbag {
const char* version() { return IRONBAG_VERSION; }
}  // namespace ironbag
