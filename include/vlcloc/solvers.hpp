// All pose solvers.
#pragma once

#include <vlcloc/solvers/exact.hpp>
#include <vlcloc/solvers/patent.hpp>
#include <vlcloc/solvers/pnp.hpp>
