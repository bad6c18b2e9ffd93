// The library's version, compiled in so that a consumer can check at run time
// which adastab it is linked against (the headers carry ADASTAB_VERSION_* too).
#include "adastab/version.hpp"

namespace adastab {

Version version() noexcept { return Version{ADASTAB_VERSION_MAJOR, ADASTAB_VERSION_MINOR, ADASTAB_VERSION_PATCH}; }

const char* version_string() noexcept { return ADASTAB_VERSION_STRING; }

}  // namespace adastab
