#pragma once
// A flat byte image of plain data, for checkpoints: each part of the run (the DEM solver,
// the gas model, the coupler's state) writes what its next step depends on into a
// ByteWriter and reads it back, in the same order, from a ByteReader. Both offer item()
// and sized(), so that one function template lists a layout once for both directions:
//   template <typename IO, typename S> void image(IO& io, S& s) {  // S const when writing
//     io.item(s.count, s.flag);
//     io.sized(s.count, "positions", s.x, s.v);  // vectors that must hold `count` entries
//   } Values are stored as
// their bytes (the same machine and build resume them bit for bit); a vector is its length
// and its elements. The reader checks every length against the bytes left before it
// allocates, so a truncated or hostile image is a RunError naming `what`, never a crash
// or an allocation sized by the image.
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/error.hpp"

namespace cgc {

template <typename T>
concept Plain = std::is_trivially_copyable_v<T> && !std::is_pointer_v<T>;

class ByteWriter {
 public:
  template <Plain T>
  void put(const T& value) {
    out_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  template <Plain T>
  void put(const std::vector<T>& values) {
    put<std::uint64_t>(values.size());
    out_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
  }
  void put(const std::vector<bool>& values) {
    put<std::uint64_t>(values.size());
    for (bool b : values) out_.push_back(b ? 1 : 0);
  }
  void put(std::string_view text) {
    put<std::uint64_t>(text.size());
    out_.append(text);
  }
  void put(const std::string& text) { put(std::string_view(text)); }
  void put(const char* text) { put(std::string_view(text)); }

  /// The layout interface (see the top of this file).
  template <typename... T>
  void item(const T&... values) {
    (put(values), ...);
  }
  template <typename... T>
  void sized(std::size_t, const char*, const T&... values) {
    (put(values), ...);
  }

  /// The image so far (moved out).
  std::string take() { return std::move(out_); }
  std::size_t size() const { return out_.size(); }

 private:
  std::string out_;
};

class ByteReader {
 public:
  /// Reads `bytes`, which must outlive the reader; `what` names the image in errors.
  ByteReader(std::string_view bytes, std::string what) : in_(bytes), what_(std::move(what)) {}

  template <Plain T>
  T get() {
    T value;
    std::memcpy(&value, take(sizeof(T)), sizeof(T));
    return value;
  }
  template <Plain T>
  void get(T& value) {
    value = get<T>();
  }
  template <Plain T>
  void get(std::vector<T>& values) {
    const std::uint64_t n = length(sizeof(T));
    values.resize(n);
    if (n > 0) std::memcpy(values.data(), take(n * sizeof(T)), n * sizeof(T));
  }
  void get(std::vector<bool>& values) {
    const std::uint64_t n = length(1);
    const char* p = take(n);
    values.assign(n, false);
    for (std::uint64_t k = 0; k < n; ++k) values[k] = p[k] != 0;
  }
  void get(std::string& text) {
    const std::uint64_t n = length(1);
    text.assign(take(n), n);
  }
  /// A vector whose length must be `n` (a per-particle or per-cell array).
  template <typename T>
  void get(std::vector<T>& values, std::size_t n, const char* name) {
    get(values);
    if (values.size() != n)
      throw RunError(what_ + ": " + name + " holds " + std::to_string(values.size()) + " entries, expected " +
                     std::to_string(n));
  }

  /// The layout interface (see the top of this file): sized() checks each vector's length.
  template <typename... T>
  void item(T&... values) {
    (get(values), ...);
  }
  template <typename... T>
  void sized(std::size_t n, const char* name, T&... values) {
    (get(values, n, name), ...);
  }

  /// Throws unless every byte has been read (an image of another layout).
  void finish() const {
    if (at_ != in_.size())
      throw RunError(what_ + ": " + std::to_string(in_.size() - at_) + " bytes left over (another layout)");
  }
  const std::string& what() const { return what_; }

 private:
  const char* take(std::size_t n) {
    if (n > in_.size() - at_) throw RunError(what_ + " is truncated (another layout, or a damaged file)");
    const char* p = in_.data() + at_;
    at_ += n;
    return p;
  }
  std::uint64_t length(std::size_t element) {
    const std::uint64_t n = get<std::uint64_t>();
    if (n > (in_.size() - at_) / element)
      throw RunError(what_ + " is truncated (a length of " + std::to_string(n) + " past its end)");
    return n;
  }

  std::string_view in_;
  std::size_t at_ = 0;
  std::string what_;
};

}  // namespace cgc
