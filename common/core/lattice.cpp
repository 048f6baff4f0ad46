#include "core/lattice.hpp"
