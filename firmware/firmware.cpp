// The firmware's version, reported by `brdf-sensor --version` and in every output header.
#include "firmware/version.h"

namespace brdf::fw {

// BRDF_VERSION: the project VERSION of the top-level CMakeLists.txt (firmware/CMakeLists.txt).
const char* firmware_version() { return "brdf-sensor " BRDF_VERSION; }

}  // namespace brdf::fw
