// vedem::kVersion: the project version (CMake `project(vedem VERSION ...)`), printed by
// `vedem --version` and echoed in every summary.json. Keep it equal to the CMake project version.
#pragma once

namespace vedem {

inline constexpr const char* kVersion = "0.1.0";

}  // namespace vedem
