#include "plumbing/scene_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/error.hpp"

namespace cgc::plumbing {
namespace {

std::string fmt(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[64];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

std::string range_text(double min, double max, bool min_open) {
  return std::string(min_open ? "(" : "[") + fmt(min) + ", " + fmt(max) + (std::isinf(max) ? ")" : "]");
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream in(s);
  std::string p;
  while (std::getline(in, p, sep)) parts.push_back(p);
  return parts;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// "particles.list[3].diameter" -> "particles.list[].diameter"
std::string generic(const std::string& p) {
  std::string out;
  bool in_index = false;
  for (char c : p) {
    if (c == '[') { in_index = true; out += "[]"; continue; }
    if (c == ']') { in_index = false; continue; }
    if (!in_index) out += c;
  }
  return out;
}

bool is_index(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::string shown(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a section";
  return "nothing";
}

/// A scalar as a double, or an InputError at `path` saying `expected` was wanted.
double as_number(const YAML::Node& n, const std::string& path, const char* expected) {
  try {
    if (!n.IsScalar()) throw YAML::BadConversion(n.Mark());
    return n.as<double>();
  } catch (const YAML::Exception&) {
    throw InputError(path, std::string("expected ") + expected + ", got " + shown(n));
  }
}

bool absent(const YAML::Node& n) { return !n || n.IsNull(); }

[[noreturn]] void missing(const std::string& path, const char* doc) {
  throw InputError(path, std::string("missing (required: ") + doc + ")");
}

}  // namespace

SceneReader::SceneReader(YAML::Node root, bool describe)
    : SceneReader(std::move(root), "", "", describe,
                  std::make_shared<std::vector<Declaration>>(),
                  std::make_shared<std::set<std::string>>()) {
  if (!describe_ && root_ && !root_.IsNull() && !root_.IsMap())
    throw InputError("", "a scene must be a YAML mapping of sections");
}

SceneReader::SceneReader(YAML::Node root, std::string prefix, std::string generic_prefix,
                         bool describe, std::shared_ptr<std::vector<Declaration>> declared,
                         std::shared_ptr<std::set<std::string>> used)
    : root_(std::move(root)),
      prefix_(std::move(prefix)),
      generic_prefix_(std::move(generic_prefix)),
      describe_(describe),
      declared_(std::move(declared)),
      used_(std::move(used)) {}

void SceneReader::declare(const std::string& key, std::string type, std::string def,
                          std::string range, std::string unit, std::string doc) {
  const std::string g = generic_prefix_ + key;
  for (const auto& d : *declared_)
    if (d.path == g) return;  // a records list declares its fields once per entry
  declared_->push_back({g, std::move(type), std::move(def), std::move(range), std::move(unit),
                        std::move(doc)});
}

YAML::Node SceneReader::find(const std::string& key) const {
  if (describe_ || !root_) return YAML::Node();
  YAML::Node n;
  n.reset(root_);
  std::string walked = prefix_;
  for (const std::string& part : split(key, '.')) {
    if (!n || n.IsNull()) return YAML::Node();
    if (!n.IsMap())
      throw InputError(walked.empty() ? part : walked.substr(0, walked.size() - 1),
                       "expected a section (a mapping), got " + shown(n));
    const YAML::Node& c = n;
    YAML::Node child = c[part];
    if (!child) return YAML::Node();  // absent (a zombie node must not be reset into)
    n.reset(child);
    walked += part + ".";
  }
  return n;
}

bool SceneReader::has(const std::string& key) const {
  const YAML::Node n = find(key);
  return n && !n.IsNull();
}

std::size_t SceneReader::count(const std::string& key) const {
  const YAML::Node n = find(key);
  return n && n.IsSequence() ? n.size() : 0;
}

double SceneReader::number(const NumberSpec& s) {
  declare(s.key, "number", s.def ? fmt(*s.def) : "required", range_text(s.min, s.max, s.min_open),
          s.unit, s.doc);
  const YAML::Node n = find(s.key);
  const std::string p = path(s.key);
  if (absent(n)) {
    if (s.def) return *s.def;
    if (describe_) return s.min_open || std::isinf(s.min) ? 1.0 : s.min;
    missing(p, s.doc);
  }
  used_->insert(p);
  const double v = as_number(n, p, "a number");
  const bool below = s.min_open ? !(v > s.min) : !(v >= s.min);
  if (below || !(v <= s.max) || std::isnan(v))
    throw InputError(p, fmt(v) + " is out of range; allowed " + range_text(s.min, s.max, s.min_open) +
                            (*s.unit ? std::string(" ") + s.unit : ""));
  return v;
}

std::optional<double> SceneReader::number_or_auto(const NumberSpec& s, bool auto_default) {
  // Declared here first: number() below then finds the key declared and adds nothing.
  declare(s.key, "number or auto", auto_default ? "auto" : s.def ? fmt(*s.def) : "required",
          range_text(s.min, s.max, s.min_open) + " or auto", s.unit, s.doc);
  const YAML::Node n = find(s.key);
  if (absent(n) && (auto_default || describe_)) return std::nullopt;
  if (!absent(n) && n.IsScalar() && n.Scalar() == "auto") {
    used_->insert(path(s.key));
    return std::nullopt;
  }
  if (!absent(n)) {
    try {
      (void)as_number(n, path(s.key), "a number");
    } catch (const InputError&) {
      throw InputError(path(s.key), "expected a number in " + range_text(s.min, s.max, s.min_open) +
                                        (*s.unit ? std::string(" ") + s.unit : "") + " or auto, got " + shown(n));
    }
  }
  NumberSpec spec = s;
  if (auto_default) spec.def = std::nullopt;
  return number(spec);
}

long long SceneReader::integer(const IntegerSpec& s) {
  declare(s.key, "integer", s.def ? std::to_string(*s.def) : "required",
          "[" + std::to_string(s.min) + ", " + std::to_string(s.max) + "]", "", s.doc);
  const YAML::Node n = find(s.key);
  const std::string p = path(s.key);
  if (absent(n)) {
    if (s.def) return *s.def;
    if (describe_) return std::max(s.min, 1LL);
    missing(p, s.doc);
  }
  used_->insert(p);
  const double v = as_number(n, p, "an integer");
  if (v != std::floor(v)) throw InputError(p, "expected an integer, got " + shown(n));
  if (v < static_cast<double>(s.min) || v > static_cast<double>(s.max))
    throw InputError(p, fmt(v) + " is out of range; allowed [" + std::to_string(s.min) + ", " +
                            std::to_string(s.max) + "]");
  return static_cast<long long>(v);
}

std::string SceneReader::text(const TextSpec& s) {
  std::string choices;
  for (const auto& c : s.choices) choices += (choices.empty() ? "" : ", ") + c;
  declare(s.key, "text", s.def ? *s.def : "required", choices, "", s.doc);
  const YAML::Node n = find(s.key);
  const std::string p = path(s.key);
  if (absent(n)) {
    if (s.def) return *s.def;
    if (describe_) return s.choices.empty() ? "" : s.choices.front();
    missing(p, s.doc);
  }
  used_->insert(p);
  if (!n.IsScalar()) throw InputError(p, "expected text, got " + shown(n));
  const std::string v = n.Scalar();
  if (!s.choices.empty() && std::find(s.choices.begin(), s.choices.end(), v) == s.choices.end())
    throw InputError(p, "'" + v + "' is not one of " + choices);
  return v;
}

std::vector<std::string> SceneReader::texts(const TextsSpec& s) {
  std::string choices, def = "required";
  for (const auto& c : s.choices) choices += (choices.empty() ? "" : ", ") + c;
  if (s.def) {
    def = "[";
    for (const auto& d : *s.def) def += (def.size() > 1 ? ", " : "") + d;
    def += "]";
  }
  declare(s.key, "list of text", def, choices, "", s.doc);
  const YAML::Node n = find(s.key);
  const std::string p = path(s.key);
  if (absent(n)) {
    if (s.def) return *s.def;
    if (describe_) return {};
    missing(p, s.doc);
  }
  used_->insert(p);
  if (!n.IsSequence() || n.size() == 0) throw InputError(p, "expected a list of at least one of " + choices + ", got " + shown(n));
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string at = p + "[" + std::to_string(i) + "]";
    if (!n[i].IsScalar()) throw InputError(at, "expected text, got " + shown(n[i]));
    const std::string v = n[i].Scalar();
    if (!s.choices.empty() && std::find(s.choices.begin(), s.choices.end(), v) == s.choices.end())
      throw InputError(at, "'" + v + "' is not one of " + choices);
    out.push_back(v);
  }
  return out;
}

std::map<std::string, std::string> SceneReader::text_map(const TextMapSpec& s) {
  declare(s.key, "mapping", "{}", "key: value", "", s.doc);
  std::map<std::string, std::string> out;
  const YAML::Node n = find(s.key);
  const std::string p = path(s.key);
  if (absent(n)) return out;
  if (!n.IsMap()) throw InputError(p, "expected a mapping of key: value, got " + shown(n));
  for (const auto& kv : n) {
    const std::string key = kv.first.as<std::string>(), at = p + "." + key;
    if (!kv.second.IsScalar()) throw InputError(at, "expected a single value, got " + shown(kv.second));
    used_->insert(at);
    out[key] = kv.second.Scalar();
  }
  return out;
}

bool SceneReader::boolean(const BoolSpec& s) {
  declare(s.key, "boolean", s.def ? (*s.def ? "true" : "false") : "required", "true, false", "",
          s.doc);
  const YAML::Node n = find(s.key);
  const std::string p = path(s.key);
  if (absent(n)) {
    if (s.def) return *s.def;
    if (describe_) return false;
    missing(p, s.doc);
  }
  used_->insert(p);
  try {
    if (!n.IsScalar()) throw YAML::BadConversion(n.Mark());
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    throw InputError(p, "expected true or false, got " + shown(n));
  }
}

std::vector<double> SceneReader::numbers(const NumbersSpec& s) {
  std::string def = "required";
  if (s.def) {
    def = "[";
    for (std::size_t i = 0; i < s.def->size(); ++i) def += (i ? ", " : "") + fmt((*s.def)[i]);
    def += "]";
  }
  declare(s.key, "list of numbers", def, "each in " + range_text(s.min, s.max, false), s.unit, s.doc);
  const YAML::Node n = find(s.key);
  const std::string p = path(s.key);
  if (absent(n)) {
    if (s.def) return *s.def;
    if (describe_) return std::vector<double>(s.min_size, 0.0);
    missing(p, s.doc);
  }
  used_->insert(p);
  if (!n.IsSequence()) throw InputError(p, "expected a list of numbers, got " + shown(n));
  if (n.size() < s.min_size || n.size() > s.max_size)
    throw InputError(p, "has " + std::to_string(n.size()) + " entries; " +
                            (s.min_size == s.max_size
                                 ? "it needs exactly " + std::to_string(s.min_size)
                                 : "allowed " + std::to_string(s.min_size) + " to " +
                                       (s.max_size == std::numeric_limits<std::size_t>::max()
                                            ? std::string("any")
                                            : std::to_string(s.max_size))));
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string pi = p + "[" + std::to_string(i) + "]";
    const double v = as_number(n[i], pi, "a number");
    if (!(v >= s.min && v <= s.max))
      throw InputError(pi, fmt(v) + " is out of range; allowed " + range_text(s.min, s.max, false) +
                               (*s.unit ? std::string(" ") + s.unit : ""));
    out.push_back(v);
  }
  return out;
}

Vec3 SceneReader::vec3(const Vec3Spec& s) {
  NumbersSpec ns{s.key, std::nullopt, s.min, s.max, 3, 3, s.unit, s.doc};
  if (s.def) ns.def = std::vector<double>{s.def->x, s.def->y, s.def->z};
  const std::size_t before = declared_->size();
  const std::vector<double> v = numbers(ns);
  if (declared_->size() > before) declared_->back().type = "3-vector";
  return {v[0], v[1], v[2]};
}

std::size_t SceneReader::records(const char* key, std::size_t min_items, const char* doc,
                                 const std::function<void(SceneReader&, std::size_t)>& item) {
  declare(key, "list of records", min_items ? "required" : "[]", "at least " + std::to_string(min_items) + " entries", "", doc);
  const std::string p = path(key);
  const YAML::Node n = find(key);
  if (describe_) {
    SceneReader sub(YAML::Node(), p + "[0].", generic_prefix_ + key + "[].", true, declared_, used_);
    item(sub, 0);
    return 0;
  }
  if (absent(n)) {
    if (min_items == 0) return 0;
    missing(p, doc);
  }
  if (!n.IsSequence()) throw InputError(p, "expected a list of entries, got " + shown(n));
  if (n.size() < min_items)
    throw InputError(p, "has " + std::to_string(n.size()) + " entries; at least " +
                            std::to_string(min_items) + " required");
  used_->insert(p + "[]");
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string pi = p + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) throw InputError(pi, "expected a record (a mapping), got " + shown(n[i]));
    SceneReader sub(n[i], pi + ".", generic_prefix_ + key + "[].", false, declared_, used_);
    item(sub, i);
  }
  return n.size();
}

void SceneReader::reject_unknown() const {
  std::function<void(const YAML::Node&, const std::string&)> walk =
      [&](const YAML::Node& n, const std::string& p) {
        if (n.IsMap()) {
          for (const auto& kv : n) {
            const std::string child = (p.empty() ? "" : p + ".") + kv.first.as<std::string>();
            walk(kv.second, child);
          }
          return;
        }
        if (used_->count(p)) return;
        if (n.IsSequence() && used_->count(p + "[]")) {
          for (std::size_t i = 0; i < n.size(); ++i) walk(n[i], p + "[" + std::to_string(i) + "]");
          return;
        }
        // Nobody read this key: suggest the nearest declared one.
        const std::string g = generic(p);
        std::string best;
        std::size_t best_d = std::string::npos;
        for (const auto& d : *declared_) {
          const std::size_t dist = edit_distance(g, d.path);
          if (dist < best_d) { best_d = dist; best = d.path; }
        }
        std::string msg = "unknown key";
        if (!best.empty() && best_d <= std::max<std::size_t>(3, g.size() / 3))
          msg += "; did you mean '" + best + "'?";
        else
          msg += " (docs/SCENES.md lists the keys)";
        throw InputError(p, msg);
      };
  if (root_) walk(root_, prefix_.empty() ? "" : prefix_.substr(0, prefix_.size() - 1));
}

YAML::Node SceneReader::with_overrides(YAML::Node root, const std::vector<std::string>& sets) {
  YAML::Node doc = YAML::Clone(root);
  if (!doc || doc.IsNull()) doc = YAML::Node(YAML::NodeType::Map);
  for (const std::string& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("--set", "'" + s + "' is not of the form key=value");
    const std::string key = s.substr(0, eq);
    YAML::Node value;
    try {
      value = YAML::Load(s.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      throw InputError(key, "cannot parse the --set value: " + std::string(e.what()));
    }
    const std::vector<std::string> parts = split(key, '.');
    YAML::Node n;
    n.reset(doc);
    std::string walked;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const std::string& part = parts[i];
      const bool last = i + 1 == parts.size();
      walked += (walked.empty() ? "" : ".") + part;
      if (n.IsSequence() && is_index(part)) {
        const std::size_t idx = std::stoul(part);
        if (idx >= n.size())
          throw InputError(walked, "index out of range (the list has " + std::to_string(n.size()) + " entries)");
        if (last) { n[idx] = value; break; }
        YAML::Node child = n[idx];
        n.reset(child);
        continue;
      }
      if (!n.IsMap() && !n.IsNull())
        throw InputError(walked, "cannot set a key inside " + shown(n));
      if (last) { n[part] = value; break; }
      {
        YAML::Node existing = n[part];
        if (!existing || existing.IsNull()) n[part] = YAML::Node(YAML::NodeType::Map);
      }
      YAML::Node child = n[part];
      n.reset(child);
    }
  }
  return doc;
}

std::string SceneReader::markdown(const std::vector<Declaration>& d) {
  std::string out = "| key | type | default | allowed | unit | meaning |\n|---|---|---|---|---|---|\n";
  for (const auto& x : d)
    out += "| `" + x.path + "` | " + x.type + " | " + x.default_text + " | " + x.range + " | " +
           x.unit + " | " + x.doc + " |\n";
  return out;
}

}  // namespace cgc::plumbing
