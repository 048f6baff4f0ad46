#pragma once
// Strict, declarative reading of YAML scenes. Each key is declared exactly once, where it
// is read, with its type, default (or "required"), unit, allowed range and a doc line.
// Errors are InputErrors naming the dotted path and the allowed range; keys nobody
// declared are errors with a "did you mean" suggestion. The declarations double as the
// scene reference (docs/SCENES.md is generated from them).
#include <yaml-cpp/yaml.h>

#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace cgc::plumbing {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A numeric key: [min, max] (an open end when the flag says so).
struct NumberSpec {
  const char* key;
  std::optional<double> def = std::nullopt;  ///< nullopt: required
  double min = -kInf;
  double max = kInf;
  bool min_open = false;                     ///< true: min itself is not allowed
  const char* unit = "";
  const char* doc = "";
};

struct IntegerSpec {
  const char* key;
  std::optional<long long> def = std::nullopt;
  long long min = std::numeric_limits<long long>::min();
  long long max = std::numeric_limits<long long>::max();
  const char* doc = "";
};

struct TextSpec {
  const char* key;
  std::optional<std::string> def = std::nullopt;
  std::vector<std::string> choices = {};  ///< empty: any text
  const char* doc = "";
};

struct BoolSpec {
  const char* key;
  std::optional<bool> def = std::nullopt;
  const char* doc = "";
};

/// A 3-vector; each component in [min, max].
struct Vec3Spec {
  const char* key;
  std::optional<Vec3> def = std::nullopt;
  double min = -kInf;
  double max = kInf;
  const char* unit = "";
  const char* doc = "";
};

/// A list of numbers, each in [min, max], with a length range.
struct NumbersSpec {
  const char* key;
  std::optional<std::vector<double>> def = std::nullopt;
  double min = -kInf;
  double max = kInf;
  std::size_t min_size = 0;
  std::size_t max_size = std::numeric_limits<std::size_t>::max();
  const char* unit = "";
  const char* doc = "";
};

/// A list of texts, each one of `choices`.
struct TextsSpec {
  const char* key;
  std::optional<std::vector<std::string>> def = std::nullopt;
  std::vector<std::string> choices = {};
  const char* doc = "";
};

/// A free-form mapping of scalar values, kept as text (options of a model that the scene
/// reader does not know; its service validates them).
struct TextMapSpec {
  const char* key;
  const char* doc = "";
};

/// One declared key, for the generated reference.
struct Declaration {
  std::string path, type, default_text, range, unit, doc;
};

class SceneReader {
 public:
  /// Reads `root`; `describe` = true reads nothing and only collects the declarations
  /// (required keys then return placeholder values).
  explicit SceneReader(YAML::Node root, bool describe = false);

  double number(const NumberSpec& s);
  /// A number in the spec's range, or the word `auto` (nullopt: the program chooses).
  /// `auto_default`: an absent key is `auto` (the spec's def is then ignored).
  std::optional<double> number_or_auto(const NumberSpec& s, bool auto_default);
  long long integer(const IntegerSpec& s);
  std::string text(const TextSpec& s);
  bool boolean(const BoolSpec& s);
  Vec3 vec3(const Vec3Spec& s);
  std::vector<double> numbers(const NumbersSpec& s);
  /// A list of texts, each one of the choices (at least one entry).
  std::vector<std::string> texts(const TextsSpec& s);
  /// Every entry of the mapping at `key` as text (empty when absent); a nested section or
  /// list as a value is refused.
  std::map<std::string, std::string> text_map(const TextMapSpec& s);

  /// True when only collecting declarations: skip checks between values.
  bool describing() const { return describe_; }

  /// Number of entries of the list at `key` (0 when absent or not a list).
  std::size_t count(const std::string& key) const;

  /// True when `key` is present (a section or a value).
  bool has(const std::string& key) const;

  /// Reads a list of records at `key`: `item` is called once per entry with a reader
  /// scoped to that entry (paths "key[3].field"). Returns the number of entries; throws
  /// when there are fewer than `min_items`.
  std::size_t records(const char* key, std::size_t min_items, const char* doc,
                      const std::function<void(SceneReader&, std::size_t)>& item);

  /// Throws InputError for the first key in the document that nobody declared.
  void reject_unknown() const;

  const std::vector<Declaration>& declarations() const { return *declared_; }

  /// The document's text form after `key=value` overrides (each value parsed as YAML),
  /// which replace or add keys; numeric path parts index lists ("particles.list.1.diameter").
  static YAML::Node with_overrides(YAML::Node root, const std::vector<std::string>& sets);

  /// The reference of all declarations as a Markdown table.
  static std::string markdown(const std::vector<Declaration>& d);

 private:
  SceneReader(YAML::Node root, std::string prefix, std::string generic_prefix, bool describe,
              std::shared_ptr<std::vector<Declaration>> declared,
              std::shared_ptr<std::set<std::string>> used);
  YAML::Node find(const std::string& key) const;
  std::string path(const std::string& key) const { return prefix_ + key; }
  void declare(const std::string& key, std::string type, std::string def, std::string range,
               std::string unit, std::string doc);

  YAML::Node root_;
  std::string prefix_, generic_prefix_;
  bool describe_;
  std::shared_ptr<std::vector<Declaration>> declared_;
  std::shared_ptr<std::set<std::string>> used_;  ///< full paths read
};

}  // namespace cgc::plumbing
