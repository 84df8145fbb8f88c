#include "src/version.hpp"
namespace sph {
const char* version() { return SPLITSPH_VERSION; }
}  // namespace sph
