// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

#include "common/error.hpp"

namespace ws::config {
namespace {

std::string number_text(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return fmt::format("{:g}", x);
}

const char* type_name(const Key& k) {
  switch (k.type) {
    case Type::Real: return "real";
    case Type::Integer: return "integer";
    case Type::Boolean: return "boolean";
    case Type::String: return "string";
    case Type::Choice: return "choice";
  }
  return "?";
}

std::string expected(const Key& k) {
  switch (k.type) {
    case Type::Real: {
      std::string s = "a real number";
      if (!k.unit.empty() && k.unit != "1") s += " in " + k.unit;
      if (k.allow_inf) s += " (or inf)";
      if (k.allow_auto) s += " (or \"auto\")";
      return s;
    }
    case Type::Integer: return "an integer";
    case Type::Boolean: return "true or false";
    case Type::String: return "a string";
    case Type::Choice: {
      std::string s = "one of";
      for (const auto& c : k.choices) s += " \"" + c + "\"";
      return s;
    }
  }
  return "?";
}

std::string range_text(const Key& k) {
  std::string s = k.range.to_string();
  if (!k.unit.empty() && k.unit != "1") s += " " + k.unit;
  if (!k.range.why.empty()) s += " (" + k.range.why + ")";
  return s;
}

/// Check a numeric value against the key's rules; returns an error or "".
std::string check_number(const Key& k, double x) {
  if (std::isnan(x)) return "NaN is not allowed";
  if (std::isinf(x)) {
    if (k.allow_inf && x > 0) return "";
    return fmt::format("{} is not allowed (allowed {})", number_text(x), range_text(k));
  }
  if (!k.range.contains(x)) return fmt::format("out of range, allowed {}", range_text(k));
  return "";
}

/// Convert override text to a value of the key's type. Returns error text or "".
std::string parse_text(const Key& k, const std::string& text, Value& out) {
  auto trim = [](std::string s) {
    const auto b = s.find_first_not_of(" \t\"'");
    const auto e = s.find_last_not_of(" \t\"'");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  };
  const std::string t = trim(text);
  switch (k.type) {
    case Type::Real: {
      if (k.allow_auto && t == "auto") {
        out.value = std::nan("");
        out.is_auto = true;
        return "";
      }
      char* end = nullptr;
      const double x = std::strtod(t.c_str(), &end);
      if (t.empty() || end != t.c_str() + t.size()) return "expected " + expected(k) + ", got \"" + t + "\"";
      out.value = x;
      return check_number(k, x);
    }
    case Type::Integer: {
      char* end = nullptr;
      const long long n = std::strtoll(t.c_str(), &end, 10);
      if (t.empty() || end != t.c_str() + t.size()) return "expected " + expected(k) + ", got \"" + t + "\"";
      out.value = n;
      return check_number(k, static_cast<double>(n));
    }
    case Type::Boolean:
      if (t == "true" || t == "1") { out.value = true; return ""; }
      if (t == "false" || t == "0") { out.value = false; return ""; }
      return "expected true or false, got \"" + t + "\"";
    case Type::String: out.value = t; return "";
    case Type::Choice:
      if (std::find(k.choices.begin(), k.choices.end(), t) == k.choices.end())
        return "expected " + expected(k) + ", got \"" + t + "\"";
      out.value = t;
      return "";
  }
  return "unsupported type";
}

/// A TOML leaf as written (for messages).
std::string node_text(const toml::node& node) {
  if (node.is_string()) return "\"" + node.as_string()->get() + "\"";
  if (node.is_integer()) return std::to_string(node.as_integer()->get());
  if (node.is_floating_point()) return number_text(node.as_floating_point()->get());
  if (node.is_boolean()) return node.as_boolean()->get() ? "true" : "false";
  if (node.is_array()) return "[...]";
  return "?";
}

/// Convert a TOML node to a value of the key's type. Returns error text or "".
std::string parse_node(const Key& k, const toml::node& node, Value& out) {
  const auto got = [&]() -> std::string {
    if (node.is_string()) return "string \"" + node.as_string()->get() + "\"";
    if (node.is_integer()) return "integer " + std::to_string(node.as_integer()->get());
    if (node.is_floating_point()) return "real " + number_text(node.as_floating_point()->get());
    if (node.is_boolean()) return node.as_boolean()->get() ? "true" : "false";
    if (node.is_array()) return "an array";
    return "a value of another type";
  };
  switch (k.type) {
    case Type::Real:
      if (node.is_floating_point() || node.is_integer()) {
        const double x = node.is_integer() ? static_cast<double>(node.as_integer()->get())
                                           : node.as_floating_point()->get();
        out.value = x;
        return check_number(k, x);
      }
      if (k.allow_auto && node.is_string() && node.as_string()->get() == "auto") {
        out.value = std::nan("");
        out.is_auto = true;
        return "";
      }
      return "expected " + expected(k) + ", got " + got();
    case Type::Integer:
      if (node.is_integer()) {
        out.value = static_cast<long long>(node.as_integer()->get());
        return check_number(k, static_cast<double>(node.as_integer()->get()));
      }
      return "expected " + expected(k) + ", got " + got();
    case Type::Boolean:
      if (node.is_boolean()) { out.value = node.as_boolean()->get(); return ""; }
      return "expected " + expected(k) + ", got " + got();
    case Type::String:
    case Type::Choice:
      if (node.is_string()) return parse_text(k, node.as_string()->get(), out);
      return "expected " + expected(k) + ", got " + got();
  }
  return "unsupported type";
}

struct Problem {
  std::size_t line;
  std::string text;
};

void walk(const toml::table& table, const std::string& prefix, const Schema& schema, const std::string& file,
          std::map<std::string, Value>& values, std::vector<Problem>& problems) {
  for (const auto& [k, node] : table) {
    const std::string name = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    const std::size_t line = node.source().begin.line;
    if (const auto* sub = node.as_table()) {
      walk(*sub, name, schema, file, values, problems);
      continue;
    }
    const Key* key = schema.find(name);
    if (!key) {
      std::string msg = fmt::format("{}:{}: unknown key '{}'", file, line, name);
      const std::string s = schema.suggest(name);
      if (!s.empty()) msg += fmt::format(" (did you mean '{}'?)", s);
      problems.push_back({line, msg});
      continue;
    }
    Value v;
    v.origin = fmt::format("{}:{}", file, line);
    const std::string err = parse_node(*key, node, v);
    if (!err.empty()) {
      problems.push_back({line, fmt::format("{}:{}: {} = {}: {}", file, line, name, node_text(node), err)});
      continue;
    }
    values[name] = std::move(v);
  }
}

}  // namespace

bool Range::contains(double x) const {
  const bool above = lo_inclusive ? x >= lo : x > lo;
  const bool below = hi_inclusive ? x <= hi : x < hi;
  return above && below;
}

std::string Range::to_string() const {
  return fmt::format("{}{}, {}{}", lo_inclusive && std::isfinite(lo) ? '[' : '(', number_text(lo), number_text(hi),
                     hi_inclusive && std::isfinite(hi) ? ']' : ')');
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

Schema& Schema::add(Key key) {
  if (index_.count(key.name)) throw std::logic_error("duplicate schema key " + key.name);
  // The default must itself be valid: validate it now so a bad table fails at start-up.
  Value v;
  const std::string err = parse_text(key, key.default_text, v);
  if (!err.empty()) throw std::logic_error("schema default of " + key.name + " invalid: " + err);
  index_[key.name] = keys_.size();
  keys_.push_back(std::move(key));
  return *this;
}

namespace {
/// The fields every key has; the builders below add their type's own.
Key make_key(std::string name, Type type, std::string default_text, std::string description) {
  Key k;
  k.name = std::move(name);
  k.type = type;
  k.default_text = std::move(default_text);
  k.description = std::move(description);
  return k;
}
}  // namespace

Schema& Schema::real(std::string name, std::string unit, std::string default_text, Range range,
                     std::string description, RealOptions options) {
  Key k = make_key(std::move(name), Type::Real, std::move(default_text), std::move(description));
  k.unit = std::move(unit);
  k.range = range;
  k.allow_inf = options.allow_inf;
  k.allow_auto = options.allow_auto;
  return add(std::move(k));
}

Schema& Schema::integer(std::string name, std::string default_text, Range range, std::string description) {
  Key k = make_key(std::move(name), Type::Integer, std::move(default_text), std::move(description));
  k.unit = "1";
  k.range = range;
  return add(std::move(k));
}

Schema& Schema::plain(Type type, std::string name, std::string default_text, std::string description) {
  if (type != Type::Boolean && type != Type::String)
    throw std::logic_error("Schema::plain is for boolean and string keys: " + name);
  return add(make_key(std::move(name), type, std::move(default_text), std::move(description)));
}

Schema& Schema::choice(std::string name, std::vector<std::string> choices, std::string default_text,
                       std::string description) {
  Key k = make_key(std::move(name), Type::Choice, std::move(default_text), std::move(description));
  k.choices = std::move(choices);
  return add(std::move(k));
}

const Key* Schema::find(const std::string& name) const {
  const auto it = index_.find(name);
  return it == index_.end() ? nullptr : &keys_[it->second];
}

std::string Schema::suggest(const std::string& unknown) const {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  std::size_t best_score = best_d;
  const auto leaf = [](const std::string& s) {
    const auto p = s.rfind('.');
    return p == std::string::npos ? s : s.substr(p + 1);
  };
  for (const auto& k : keys_) {
    // Compare full names, and leaf names (a key placed in the wrong table).
    // Scores are doubled so that, at equal distance, a key that extends what was typed wins.
    const std::size_t d = std::min(edit_distance(unknown, k.name), edit_distance(leaf(unknown), leaf(k.name)) + 1);
    const std::size_t score = 2 * d + (k.name.starts_with(unknown) ? 0 : 1);
    if (score < best_score) {
      best_score = score;
      best_d = d;
      best = k.name;
    }
  }
  const std::size_t limit = std::max<std::size_t>(2, leaf(unknown).size() / 3);
  return best_d <= limit ? best : std::string();
}

Config Schema::load(const std::optional<std::filesystem::path>& file, const std::vector<std::string>& overrides) const {
  if (!file) return load_string("", "<defaults>", overrides);
  std::ifstream in(*file);
  if (!in) throw InputError(fmt::format("cannot read configuration file '{}'", file->string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return load_string(ss.str(), file->string(), overrides);
}

Config Schema::load_string(const std::string& toml_text, const std::string& name,
                           const std::vector<std::string>& overrides) const {
  std::vector<Problem> problems;
  Config cfg;
  for (const auto& k : keys_) {
    Value v;
    parse_text(k, k.default_text, v);  // validated in add()
    v.origin = "default";
    cfg.values_[k.name] = std::move(v);
  }
  if (!toml_text.empty()) {
    try {
      const toml::table table = toml::parse(toml_text, name);
      walk(table, "", *this, name, cfg.values_, problems);
    } catch (const toml::parse_error& e) {
      problems.push_back({e.source().begin.line, fmt::format("{}:{}: TOML syntax error: {}", name,
                                                              e.source().begin.line, e.description())});
    }
  }
  std::sort(problems.begin(), problems.end(), [](const Problem& a, const Problem& b) { return a.line < b.line; });
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos) {
      problems.push_back({0, fmt::format("--set {}: expected key=value", o)});
      continue;
    }
    const std::string kname = o.substr(0, eq);
    const Key* key = find(kname);
    if (!key) {
      std::string msg = fmt::format("--set: unknown key '{}'", kname);
      const std::string s = suggest(kname);
      if (!s.empty()) msg += fmt::format(" (did you mean '{}'?)", s);
      problems.push_back({0, msg});
      continue;
    }
    Value v;
    v.origin = "--set";
    const std::string err = parse_text(*key, o.substr(eq + 1), v);
    if (!err.empty()) {
      problems.push_back({0, fmt::format("--set {}: {}", o, err)});
      continue;
    }
    cfg.values_[kname] = std::move(v);
  }
  if (!problems.empty()) {
    std::vector<std::string> msgs;
    for (auto& p : problems) msgs.push_back(std::move(p.text));
    throw InputError(std::move(msgs));
  }
  return cfg;
}

std::string Schema::help() const {
  std::string s = title_ + " keys (TOML tables use the part before the dot; override with --set key=value):\n";
  std::size_t w = 0;
  for (const auto& k : keys_) w = std::max(w, k.name.size());
  for (const auto& k : keys_) {
    std::string detail;
    if (k.type == Type::Real || k.type == Type::Integer) {
      detail = fmt::format("[{}] default {} range {}", k.unit.empty() ? "1" : k.unit, k.default_text, k.range.to_string());
    } else if (k.type == Type::Choice) {
      std::string c;
      for (const auto& x : k.choices) c += (c.empty() ? "" : "|") + x;
      detail = fmt::format("{{{}}} default {}", c, k.default_text);
    } else {
      detail = fmt::format("<{}> default {}", type_name(k), k.default_text.empty() ? "\"\"" : k.default_text);
    }
    s += fmt::format("  {:<{}}  {}\n  {:<{}}  {}\n", k.name, w, k.description, "", w, detail);
  }
  return s;
}

std::string Schema::markdown() const {
  std::string s = "| key | type | unit | default | allowed | description |\n| --- | --- | --- | --- | --- | --- |\n";
  for (const auto& k : keys_) {
    std::string allowed;
    if (k.type == Type::Real || k.type == Type::Integer) {
      allowed = k.range.to_string();
      if (k.allow_inf) allowed += ", inf";
      if (k.allow_auto) allowed += ", \"auto\"";
    } else if (k.type == Type::Choice) {
      for (const auto& x : k.choices) allowed += (allowed.empty() ? "" : ", ") + ("`" + x + "`");
    } else if (k.type == Type::Boolean) {
      allowed = "true, false";
    }
    s += fmt::format("| `{}` | {} | {} | `{}` | {} | {} |\n", k.name, type_name(k), k.unit.empty() ? "–" : k.unit,
                     k.default_text, allowed, k.description);
  }
  return s;
}

// ---- Config ----

const Value& Config::value(const std::string& key) const {
  const auto it = values_.find(key);
  if (it == values_.end()) throw std::logic_error("configuration key not in schema: " + key);
  return it->second;
}

double Config::real(const std::string& key) const {
  const Value& v = value(key);
  if (const auto* d = std::get_if<double>(&v.value)) return *d;
  if (const auto* i = std::get_if<long long>(&v.value)) return static_cast<double>(*i);
  throw std::logic_error("configuration key is not numeric: " + key);
}

long long Config::integer(const std::string& key) const {
  const Value& v = value(key);
  if (const auto* i = std::get_if<long long>(&v.value)) return *i;
  throw std::logic_error("configuration key is not an integer: " + key);
}

bool Config::boolean(const std::string& key) const {
  const Value& v = value(key);
  if (const auto* b = std::get_if<bool>(&v.value)) return *b;
  throw std::logic_error("configuration key is not boolean: " + key);
}

const std::string& Config::str(const std::string& key) const {
  const Value& v = value(key);
  if (const auto* s = std::get_if<std::string>(&v.value)) return *s;
  throw std::logic_error("configuration key is not a string: " + key);
}

bool Config::is_auto(const std::string& key) const { return value(key).is_auto; }

std::string Config::text(const std::string& key) const {
  const Value& v = value(key);
  if (v.is_auto) return "auto";
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, double>) {
          if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
          return fmt::format("{:.17g}", x);
        } else if constexpr (std::is_same_v<T, long long>) {
          return std::to_string(x);
        } else if constexpr (std::is_same_v<T, bool>) {
          return x ? "true" : "false";
        } else {
          return x;
        }
      },
      v.value);
}

void Config::set(const Schema& schema, const std::string& key, const std::string& text) {
  const Key* k = schema.find(key);
  if (!k) throw std::logic_error("configuration key not in schema: " + key);
  Value v;
  v.origin = "program";
  const std::string err = parse_text(*k, text, v);
  if (!err.empty()) throw InputError(key + " = " + text + ": " + err);
  values_[key] = std::move(v);
}

}  // namespace ws::config
