// Umbrella header: everything vlcloc offers.
#pragma once

#include <vlcloc/attitude.hpp>
#include <vlcloc/camera.hpp>
#include <vlcloc/common.hpp>
#include <vlcloc/conic.hpp>
#include <vlcloc/dataset.hpp>
#include <vlcloc/image.hpp>
#include <vlcloc/json.hpp>
#include <vlcloc/led_map.hpp>
#include <vlcloc/observation.hpp>
#include <vlcloc/pose.hpp>
#include <vlcloc/simulator.hpp>
#include <vlcloc/solvers.hpp>
#include <vlcloc/version.hpp>
