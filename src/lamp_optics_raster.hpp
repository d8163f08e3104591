// Raster side of include/vlcloc/lamp_optics.hpp, used by the renderer (src/simulator.cpp).
#pragma once

#include <vlcloc/lamp_optics.hpp>

#include <vector>

namespace vlcloc::detail {

// buf (w x h, zero outside) <- (1 - f) buf + f (M * buf), M the glare halo kernel
// (lamp_optics.hpp). The caller's box must hold the halo: a margin of
// glare_halo_radius_px around the light. No-op when the halo is off.
void apply_glare(std::vector<float>& buf, int w, int h, const GlarePsf& glare);

}  // namespace vlcloc::detail
