// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// One declarative configuration schema: each key has a type,
// unit, default, allowed range and a one-line description. The same table
// produces --help, the reference page docs/config-reference.md, and validation.
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace ws::config {

enum class Type { Real, Integer, Boolean, String, Choice };

/// Allowed interval for numeric keys.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_inclusive = true;
  bool hi_inclusive = true;
  std::string why;  ///< why the range ends where it does, appended to range errors ("" if obvious)

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), false, true, {}}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), true, true, {}}; }
  static Range closed(double a, double b) { return {a, b, true, true, {}}; }
  static Range open_closed(double a, double b) { return {a, b, false, true, {}}; }
  static Range closed_open(double a, double b) { return {a, b, true, false, {}}; }
  /// This range with a reason for its bounds (shown with every out-of-range error).
  Range because(std::string reason) const {
    Range r = *this;
    r.why = std::move(reason);
    return r;
  }
  bool contains(double x) const;
  std::string to_string() const;
};

struct Key {
  std::string name;          ///< dotted name, e.g. "contact.k" ([contact] k = ... in TOML)
  Type type = Type::Real;
  std::string unit;          ///< SI unit or "1" for dimensionless; empty for strings
  std::string default_text;  ///< default as it would be written in TOML ("auto" if derived)
  Range range;
  std::vector<std::string> choices;  ///< for Type::Choice
  std::string description;
  bool allow_inf = false;   ///< +inf is a meaningful value (e.g. k_c = inf)
  bool allow_auto = false;  ///< "auto": the program derives the value (described in description)
};

using Scalar = std::variant<double, long long, bool, std::string>;

struct Value {
  Scalar value;
  bool is_auto = false;
  std::string origin;  ///< "default", "FILE:LINE" or "--set"
};

class Schema;

/// What a real key accepts beyond the numbers of its range, named at the call:
/// `s.real(..., {.allow_inf = true})` (k_c = inf), `{.allow_auto = true}` (f_max = "auto").
struct RealOptions {
  bool allow_inf = false;   ///< Key::allow_inf
  bool allow_auto = false;  ///< Key::allow_auto
};

/// Validated values of every key of a schema (defaults filled in).
class Config {
 public:
  double real(const std::string& key) const;
  long long integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  const std::string& str(const std::string& key) const;  ///< String and Choice keys
  bool is_auto(const std::string& key) const;
  const Value& value(const std::string& key) const;
  const std::map<std::string, Value>& values() const { return values_; }
  /// The value as TOML text (for provenance attributes and checkpoints).
  std::string text(const std::string& key) const;
  /// Replace a value programmatically (validated against the schema).
  void set(const Schema& schema, const std::string& key, const std::string& text);

 private:
  friend class Schema;

/// What a real key accepts beyond the numbers of its range, named at the call:
/// `s.real(..., {.allow_inf = true})` (k_c = inf), `{.allow_auto = true}` (f_max = "auto").
struct RealOptions {
  bool allow_inf = false;   ///< Key::allow_inf
  bool allow_auto = false;  ///< Key::allow_auto
};
  std::map<std::string, Value> values_;
};

class Schema {
 public:
  explicit Schema(std::string title) : title_(std::move(title)) {}
  Schema& add(Key key);
  Schema& real(std::string name, std::string unit, std::string default_text, Range range,
               std::string description, RealOptions options = {});
  Schema& integer(std::string name, std::string default_text, Range range, std::string description);
  /// A key without unit or range: Type::Boolean or Type::String (boolean() and string() below).
  Schema& plain(Type type, std::string name, std::string default_text, std::string description);
  Schema& boolean(std::string name, std::string default_text, std::string description) {
    return plain(Type::Boolean, std::move(name), std::move(default_text), std::move(description));
  }
  Schema& string(std::string name, std::string default_text, std::string description) {
    return plain(Type::String, std::move(name), std::move(default_text), std::move(description));
  }
  Schema& choice(std::string name, std::vector<std::string> choices, std::string default_text,
                 std::string description);

  const Key* find(const std::string& name) const;
  const std::vector<Key>& keys() const { return keys_; }
  const std::string& title() const { return title_; }

  /// Parse an optional TOML file and key=value overrides; validate everything.
  /// Throws InputError listing *all* problems (file, line, key, value, range).
  Config load(const std::optional<std::filesystem::path>& file,
              const std::vector<std::string>& overrides = {}) const;
  /// Same from TOML text (name is used in messages).
  Config load_string(const std::string& toml_text, const std::string& name,
                     const std::vector<std::string>& overrides = {}) const;
  Config defaults() const { return load_string("", "<defaults>"); }

  /// Plain-text table for --help.
  std::string help() const;
  /// Markdown reference page.
  std::string markdown() const;
  /// The closest key name, for did-you-mean suggestions ("" if none is close).
  std::string suggest(const std::string& unknown) const;

 private:
  std::string title_;
  std::vector<Key> keys_;
  std::map<std::string, std::size_t> index_;
};

/// Levenshtein edit distance (exposed for tests).
std::size_t edit_distance(const std::string& a, const std::string& b);

}  // namespace ws::config
