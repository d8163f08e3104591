// All pose solvers.
#pragma once

#include <vlcloc/solvers/centres.hpp>
#include <vlcloc/solvers/exact.hpp>
#include <vlcloc/solvers/p3p.hpp>
#include <vlcloc/solvers/patent.hpp>
#include <vlcloc/solvers/pnp.hpp>
#include <vlcloc/solvers/up2p.hpp>
