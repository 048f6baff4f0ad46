#pragma once
// Packing of per-particle and per-cell arrays to and from the wire's packed doubles,
// with the checks every receiver makes: the size it expects and finite numbers only.
#include <google/protobuf/repeated_field.h>

#include "cgcosim.pb.h"

#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace cgc::plumbing {

using Doubles = google::protobuf::RepeatedField<double>;

/// A wire vector as a Vec3.
inline Vec3 from_wire(const cgcosim::wire::Vec3& v) { return {v.x(), v.y(), v.z()}; }
/// A Vec3 into a wire vector.
inline void to_wire(const Vec3& v, cgcosim::wire::Vec3* out) {
  out->set_x(v.x);
  out->set_y(v.y);
  out->set_z(v.z);
}

/// Writes `v` as x0 y0 z0 x1 ... into `out` (replacing its contents).
void put(const std::vector<Vec3>& v, Doubles* out);
/// Writes `v` into `out` (replacing its contents).
void put(const std::vector<double>& v, Doubles* out);

/// The allowed range of received scalars: [min, max], or (min, max] when `min_open`.
struct ScalarRange {
  double min = 0.0, max = 0.0;
  bool min_open = false;
};

/// Reads `count` vectors into `out` (its storage reused); throws RunError naming `what` on a
/// wrong size or a non-finite value.
void read_vec3(const Doubles& in, std::size_t count, const std::string& what, std::vector<Vec3>& out);
/// Reads `count` scalars into `out` (its storage reused), as read_vec3.
void read_scalars(const Doubles& in, std::size_t count, const std::string& what, std::vector<double>& out);
/// Reads `count` finite scalars within `range` into `out` in one pass; throws RunError
/// naming `what`, the index and the value of the first one outside it.
void read_scalars(const Doubles& in, std::size_t count, const std::string& what, std::vector<double>& out,
                  const ScalarRange& range);

/// Reads `count` vectors; throws RunError naming `what` on a wrong size or a non-finite value.
std::vector<Vec3> get_vec3(const Doubles& in, std::size_t count, const std::string& what);
/// Reads `count` scalars; throws RunError naming `what` on a wrong size or a non-finite value.
std::vector<double> get_scalars(const Doubles& in, std::size_t count, const std::string& what);

}  // namespace cgc::plumbing
