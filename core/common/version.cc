#include "core/common/version.h"

#ifndef SHOAL_VERSION
#error "SHOAL_VERSION is set by core/CMakeLists.txt from the project's version"
#endif

namespace shoal {

const char* Version() { return SHOAL_VERSION; }

std::string ToolVersion() { return std::string("shoal ") + SHOAL_VERSION; }

}  // namespace shoal
