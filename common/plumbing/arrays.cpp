#include "plumbing/arrays.hpp"

#include <cmath>
#include <cstring>

#include "core/error.hpp"

namespace cgc::plumbing {
namespace {

void check(const Doubles& in, std::size_t expected, const std::string& what) {
  if (static_cast<std::size_t>(in.size()) != expected)
    throw RunError(what + " has " + std::to_string(in.size()) + " values, expected " +
                   std::to_string(expected));
  for (int i = 0; i < in.size(); ++i)
    if (!std::isfinite(in[i]))
      throw RunError(what + " holds a non-finite value at index " + std::to_string(i));
}

}  // namespace

void put(const std::vector<Vec3>& v, Doubles* out) {
  out->Resize(static_cast<int>(3 * v.size()), 0.0);
  if (!v.empty()) std::memcpy(out->mutable_data(), v.data(), v.size() * sizeof(Vec3));
}

void put(const std::vector<double>& v, Doubles* out) {
  out->Resize(static_cast<int>(v.size()), 0.0);
  if (!v.empty()) std::memcpy(out->mutable_data(), v.data(), v.size() * sizeof(double));
}

std::vector<Vec3> get_vec3(const Doubles& in, std::size_t count, const std::string& what) {
  check(in, 3 * count, what);
  std::vector<Vec3> v(count);
  if (count) std::memcpy(static_cast<void*>(v.data()), in.data(), count * sizeof(Vec3));
  return v;
}

std::vector<double> get_scalars(const Doubles& in, std::size_t count, const std::string& what) {
  check(in, count, what);
  return {in.begin(), in.end()};
}

}  // namespace cgc::plumbing
