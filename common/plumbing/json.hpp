#pragma once
// A small ordered JSON object writer for summary.json (numbers, text, booleans, nested
// objects and number arrays). Non-finite numbers are written as null.
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace cgc::plumbing {

class Json {
 public:
  Json& set(const std::string& key, double v);
  Json& set(const std::string& key, long long v);
  Json& set(const std::string& key, int v) { return set(key, static_cast<long long>(v)); }
  Json& set(const std::string& key, std::size_t v) { return set(key, static_cast<long long>(v)); }
  Json& set(const std::string& key, bool v);
  Json& set(const std::string& key, const std::string& v);
  Json& set(const std::string& key, const char* v) { return set(key, std::string(v)); }
  Json& set(const std::string& key, const std::vector<double>& v);
  /// The nested object at `key` (created on first use).
  Json& object(const std::string& key);

  std::string dump(int indent = 0) const;
  /// Writes to `path` atomically (temporary file, then rename).
  void write(const std::string& path) const;

 private:
  struct Entry {
    std::string key;
    std::string literal;            ///< the value's JSON text, or empty for an object
    std::unique_ptr<Json> child;
  };
  Entry& slot(const std::string& key);
  std::vector<Entry> entries_;
};

}  // namespace cgc::plumbing
