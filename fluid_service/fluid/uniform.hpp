#pragma once
#include "fluid/model.hpp"

namespace cgc::fluid {

/// The `uniform` model: the gas moves at Setup::uniform_velocity everywhere with zero
/// modified-pressure gradient, whatever the particles do. For dilute single-particle tests.
std::unique_ptr<Model> make_uniform(const Setup& setup);

}  // namespace cgc::fluid
