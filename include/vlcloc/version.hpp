#pragma once

namespace vlcloc {

// The library's version, "MAJOR.MINOR.PATCH".
const char* version() noexcept;
// Whether the Ceres refinement (vlcloc::refine) was built with this library.
bool built_with_ceres() noexcept;

}  // namespace vlcloc
