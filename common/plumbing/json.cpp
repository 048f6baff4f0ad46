#include "plumbing/json.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "core/error.hpp"

namespace cgc::plumbing {
namespace {

std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", c);
          out += b;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

}  // namespace

Json::Entry& Json::slot(const std::string& key) {
  for (auto& e : entries_)
    if (e.key == key) return e;
  entries_.push_back({key, "", nullptr});
  return entries_.back();
}

Json& Json::set(const std::string& key, double v) { slot(key).literal = number(v); return *this; }
Json& Json::set(const std::string& key, long long v) { slot(key).literal = std::to_string(v); return *this; }
Json& Json::set(const std::string& key, bool v) { slot(key).literal = v ? "true" : "false"; return *this; }
Json& Json::set(const std::string& key, const std::string& v) { slot(key).literal = quoted(v); return *this; }
Json& Json::set(const std::string& key, const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + number(v[i]);
  slot(key).literal = s + "]";
  return *this;
}

Json& Json::object(const std::string& key) {
  Entry& e = slot(key);
  if (!e.child) e.child = std::make_unique<Json>();
  e.literal.clear();
  return *e.child;
}

std::string Json::dump(int indent) const {
  const std::string pad(indent + 2, ' ');
  std::string out = "{\n";
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const Entry& e = entries_[i];
    out += pad + quoted(e.key) + ": " + (e.child ? e.child->dump(indent + 2) : e.literal);
    out += i + 1 < entries_.size() ? ",\n" : "\n";
  }
  return out + std::string(indent, ' ') + "}";
}

void Json::write(const std::string& path) const {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) throw RunError("cannot write " + tmp);
    f << dump() << "\n";
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw RunError("cannot rename " + tmp + " to " + path);
}

}  // namespace cgc::plumbing
