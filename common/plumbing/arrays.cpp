#include "plumbing/arrays.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>

#include "core/error.hpp"

namespace cgc::plumbing {
namespace {

/// Copies `n` doubles from `in` to `out` in one pass and says whether all were finite.
/// Branch-free (an OR of exponent tests), so the compiler vectorises it: receivers check
/// every array, and this pass runs at memcpy speed.
bool copy_finite(const double* in, std::size_t n, double* out) {
  constexpr std::uint64_t kExponent = 0x7ff0000000000000ULL;  // all ones: inf or NaN
  std::uint64_t bad = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t bits;
    std::memcpy(&bits, in + i, sizeof bits);
    bad |= static_cast<std::uint64_t>((bits & kExponent) == kExponent);
    out[i] = in[i];
  }
  return bad == 0;
}

/// Checks the size of `in`, copies it to `out` and names the first non-finite value.
void checked_copy(const Doubles& in, std::size_t expected, const std::string& what, double* out) {
  if (static_cast<std::size_t>(in.size()) != expected)
    throw RunError(what + " has " + std::to_string(in.size()) + " values, expected " +
                   std::to_string(expected));
  if (copy_finite(in.data(), expected, out)) return;
  for (std::size_t i = 0; i < expected; ++i)
    if (!std::isfinite(in[static_cast<int>(i)]))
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

void read_vec3(const Doubles& in, std::size_t count, const std::string& what, std::vector<Vec3>& out) {
  out.resize(count);
  checked_copy(in, 3 * count, what, reinterpret_cast<double*>(out.data()));
}

void read_scalars(const Doubles& in, std::size_t count, const std::string& what, std::vector<double>& out) {
  out.resize(count);
  checked_copy(in, count, what, out.data());
}

void read_scalars(const Doubles& in, std::size_t count, const std::string& what, std::vector<double>& out,
                  const ScalarRange& range) {
  if (static_cast<std::size_t>(in.size()) != count)
    throw RunError(what + " has " + std::to_string(in.size()) + " values, expected " + std::to_string(count));
  out.resize(count);
  // One branch-free pass: a NaN fails both comparisons, an infinity the finite test.
  const double* x = in.data();
  bool bad = false;
  for (std::size_t i = 0; i < count; ++i) {
    const double v = x[i];
    bad |= !(range.min_open ? v > range.min : v >= range.min) | !(v <= range.max) | !std::isfinite(v);
    out[i] = v;
  }
  if (!bad) return;
  for (std::size_t i = 0; i < count; ++i) {
    const double v = x[i];
    if (!(range.min_open ? v > range.min : v >= range.min) || !(v <= range.max) || !std::isfinite(v))
      throw RunError(what + "[" + std::to_string(i) + "] = " + std::to_string(v) + " is outside " +
                     (range.min_open ? "(" : "[") + std::to_string(range.min) + ", " + std::to_string(range.max) + "]");
  }
}

std::vector<Vec3> get_vec3(const Doubles& in, std::size_t count, const std::string& what) {
  std::vector<Vec3> v;
  read_vec3(in, count, what, v);
  return v;
}

std::vector<double> get_scalars(const Doubles& in, std::size_t count, const std::string& what) {
  std::vector<double> v;
  read_scalars(in, count, what, v);
  return v;
}

}  // namespace cgc::plumbing
