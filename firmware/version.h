#pragma once

namespace brdf::fw {

// "brdf-sensor MAJOR.MINOR.PATCH": the project VERSION of the top-level CMakeLists.txt.
const char* firmware_version();

}  // namespace brdf::fw
