#pragma once
namespace sph {
/// The code version (CMake project version), written to every output.
const char* version();
}  // namespace sph
