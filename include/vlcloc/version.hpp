#pragma once

namespace vlcloc {

// The library's version, "MAJOR.MINOR.PATCH".
const char* version() noexcept;
// Whether vlcloc was built with Ceres: the refinement's kCeres backend (refinement.hpp) and
// the survey's fits (survey.hpp). The default refinement backend needs no Ceres.
bool built_with_ceres() noexcept;

}  // namespace vlcloc
