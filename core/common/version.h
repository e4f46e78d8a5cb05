#pragma once
/// @file
/// The version of shoal, from the CMake project (one source: `project(shoal VERSION ...)`).

#include <string>

namespace shoal {

/// "0.1.0"
const char* Version();

/// "shoal 0.1.0": what certificates record as their tool.
std::string ToolVersion();

}  // namespace shoal
