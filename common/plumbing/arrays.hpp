#pragma once
// Packing of per-particle and per-cell arrays to and from the wire's packed doubles,
// with the checks every receiver makes: the size it expects and finite numbers only.
#include <google/protobuf/repeated_field.h>

#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace cgc::plumbing {

using Doubles = google::protobuf::RepeatedField<double>;

/// Writes `v` as x0 y0 z0 x1 ... into `out` (replacing its contents).
void put(const std::vector<Vec3>& v, Doubles* out);
/// Writes `v` into `out` (replacing its contents).
void put(const std::vector<double>& v, Doubles* out);

/// Reads `count` vectors; throws RunError naming `what` on a wrong size or a non-finite value.
std::vector<Vec3> get_vec3(const Doubles& in, std::size_t count, const std::string& what);
/// Reads `count` scalars; throws RunError naming `what` on a wrong size or a non-finite value.
std::vector<double> get_scalars(const Doubles& in, std::size_t count, const std::string& what);

}  // namespace cgc::plumbing
