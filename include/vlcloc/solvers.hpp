// All pose solvers.
#pragma once

#include <vlcloc/solvers/patent.hpp>
