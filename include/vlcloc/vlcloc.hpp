// Umbrella header: everything vlcloc offers, layer by layer (docs/architecture.md).
// Link vlcloc::vlcloc for the geometry, decoder, simulator and dataset parts,
// vlcloc::localizer for the localizer, refinement and replay, vlcloc::survey for
// the lamp survey; vlcloc::geometry alone needs only the first block.
#pragma once

// Geometry and closed-form solvers (vlcloc::geometry: header-only, Eigen only).
#include <vlcloc/attitude.hpp>
#include <vlcloc/camera.hpp>
#include <vlcloc/common.hpp>
#include <vlcloc/conic.hpp>
#include <vlcloc/conic_fit.hpp>
#include <vlcloc/crlb.hpp>
#include <vlcloc/led_map.hpp>
#include <vlcloc/observation.hpp>
#include <vlcloc/pose.hpp>
#include <vlcloc/solvers.hpp>

// Files, images, decoding and rendering (vlcloc::vlcloc).
#include <vlcloc/dataset.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/image.hpp>
#include <vlcloc/json.hpp>
#include <vlcloc/lamp_optics.hpp>
#include <vlcloc/simulator.hpp>
#include <vlcloc/version.hpp>
#include <vlcloc/video.hpp>

// Refinement, per-frame localization and replay (vlcloc::localizer).
#include <vlcloc/localizer.hpp>
#include <vlcloc/motion.hpp>
#include <vlcloc/refinement.hpp>
#include <vlcloc/replay.hpp>

// The lamp-map survey (vlcloc::survey).
#include <vlcloc/survey.hpp>
