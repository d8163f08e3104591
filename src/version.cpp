#include <vlcloc/version.hpp>

namespace vlcloc {

const char* version() noexcept { return VLCLOC_VERSION; }

bool built_with_ceres() noexcept {
#ifdef VLCLOC_HAVE_CERES
  return true;
#else
  return false;
#endif
}

}  // namespace vlcloc
