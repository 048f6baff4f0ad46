#pragma once
// A small run-time table of named models (drag laws, mappings, fluid models...). An
// unknown name is an InputError that lists the valid names.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace cgc {

template <typename Product>
class Registry {
 public:
  using Factory = std::function<Product()>;

  /// Adds `name`; a second registration of the same name is a programming error.
  void add(const std::string& name, Factory factory, std::string doc = {}) {
    CGC_ASSERT(entries_.count(name) == 0, "model registered twice: " + name);
    entries_.emplace(name, Entry{std::move(factory), std::move(doc)});
  }

  /// Builds the model called `name`; `field` is the scene path that chose it.
  Product make(const std::string& name, const std::string& field) const {
    auto it = entries_.find(name);
    if (it == entries_.end())
      throw InputError(field, "unknown model '" + name + "'; valid: " + joined_names());
    return it->second.factory();
  }

  bool contains(const std::string& name) const { return entries_.count(name) != 0; }

  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& [name, entry] : entries_) out.push_back(name);
    return out;
  }

  std::string joined_names() const {
    std::string s;
    for (const auto& [name, entry] : entries_) s += (s.empty() ? "" : ", ") + name;
    return s;
  }

 private:
  struct Entry {
    Factory factory;
    std::string doc;
  };
  std::map<std::string, Entry> entries_;
};

}  // namespace cgc
