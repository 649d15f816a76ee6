// SPDX-License-Identifier: GPL-3.0-or-later
#include "calibrate/selection.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>

#include <cmath>
#include <vector>

#include "common/error.hpp"

namespace ws::calib {

namespace {

std::string range_text(double lo, double hi, const char* unit) {
  if (lo == hi) return fmt::format("= {:g} {}", lo, unit);
  if (std::isinf(hi)) return fmt::format(">= {:g} {}", lo, unit);
  return fmt::format("in [{:g}, {:g}] {}", lo, hi, unit);
}

/// The families a run can have (calibrate/run_file.cpp: the model, "linear:" + a stated equivalence).
const std::set<std::string>& model_families() {
  static const std::set<std::string> f{"dry", "liquid", "linear", "linear:equal-distance", "linear:equal-energy"};
  return f;
}

std::string toml_type_name(const toml::node& n) {
  if (n.is_integer() || n.is_floating_point()) return "number";
  if (n.is_string()) return "string";
  if (n.is_boolean()) return "boolean";
  if (n.is_array()) return "list";
  return "value of another type";
}

nlohmann::json range_json(double lo, double hi) {
  // JSON has no inf: an open upper end is null (docs/calibration-output.md, "selection")
  return nlohmann::json::array({lo, std::isinf(hi) ? nlohmann::json(nullptr) : nlohmann::json(hi)});
}

}  // namespace

std::string LawFilter::refuses(const std::string& family, double gamma, double vb_nl) const {
  // A relative tolerance, so that 0.04 N/m written in a sweep matches the run's 0.04.
  const auto in = [](double v, double lo, double hi) {
    const double tol = 1e-9 * std::max({std::abs(v), std::abs(lo), std::isinf(hi) ? 0.0 : std::abs(hi)});
    return v >= lo - tol && v <= hi + tol;
  };
  if (!families.empty() && !families.count(family))
    return fmt::format("model {} not among {}", family, fmt::join(families, ", "));
  if (!in(gamma, gamma_min, gamma_max))
    return fmt::format("gamma = {:g} N/m not {}", gamma, range_text(gamma_min, gamma_max, "N/m"));
  if (!in(vb_nl, vb_min, vb_max)) return fmt::format("V_b = {:g} nl not {}", vb_nl, range_text(vb_min, vb_max, "nl"));
  const auto listed = [&](double v, const std::set<double>& values) {
    if (values.empty()) return true;
    for (double w : values)
      if (in(v, w, w)) return true;
    return false;
  };
  if (!listed(gamma, gamma_values))
    return fmt::format("gamma = {:g} N/m not among {} N/m", gamma, fmt::join(gamma_values, ", "));
  if (!listed(vb_nl, vb_values)) return fmt::format("V_b = {:g} nl not among {} nl", vb_nl, fmt::join(vb_values, ", "));
  return "";
}

nlohmann::json LawFilter::to_json() const {
  nlohmann::json j = {{"models", families.empty() ? nlohmann::json("all") : nlohmann::json(families)},
                      {"gamma_N_m", range_json(gamma_min, gamma_max)},
                      {"vb_nl", range_json(vb_min, vb_max)}};
  if (!gamma_values.empty()) j["gamma_values_N_m"] = gamma_values;
  if (!vb_values.empty()) j["vb_nl_values"] = vb_values;
  return j;
}

Selection Selection::study_defaults() {
  Selection s;
  for (const auto& n : selectable_laws()) s.filters[n] = LawFilter{};
  s.filters["mu"].families = {"liquid"};
  s.filters["mu"].gamma_min = 0.02;
  s.filters["mu"].gamma_max = 0.04;
  s.filters["E10"].vb_max = 200.0;
  s.filters["E11"].gamma_max = 0.04;
  for (const char* n : {"E12", "E17", "energy"}) {
    s.filters[n].gamma_max = 0.04;
    s.filters[n].vb_max = 200.0;
  }
  s.filters["E13"].gamma_max = 0.06;
  s.filters["E18"].gamma_min = s.filters["E18"].gamma_max = 0.02;
  return s;
}

Selection Selection::everything() {
  Selection s;
  s.source = "every run (no selection)";
  for (const auto& n : selectable_laws()) s.filters[n] = LawFilter{};
  return s;
}

namespace {

/// One key of a [laws.NAME] table into f; problems go to errors, named as `where` (the file
/// and laws.NAME.KEY).
void read_filter_key(LawFilter& f, const std::string& key, const toml::node& v, const std::string& where,
                     std::vector<std::string>& errors) {
  if (key == "models") {
    const toml::array* a = v.as_array();
    f.families.clear();
    if (!a) {
      errors.push_back(fmt::format("{}: expected a list of model families (e.g. [\"liquid\"])", where));
      return;
    }
    if (a->empty())  // an empty list would read as every model: say so rather than guess
      errors.push_back(fmt::format("{}: an empty list; name at least one of {} (leave the key out for every model)",
                                   where, fmt::join(model_families(), ", ")));
    for (const auto& e : *a) {
      const auto m = e.value<std::string>();
      if (!m || !model_families().count(*m))
        errors.push_back(fmt::format("{}: {}: not a model family; allowed {}", where,
                                     m ? "\"" + *m + "\"" : std::string("a value that is not a string"),
                                     fmt::join(model_families(), ", ")));
      else f.families.insert(*m);
    }
  } else if (key == "gamma_values" || key == "vb_nl_values") {
    const toml::array* a = v.as_array();
    std::set<double>& values = key == "gamma_values" ? f.gamma_values : f.vb_values;
    values.clear();
    bool ok = a && !a->empty();
    if (a)
      for (const auto& e : *a) {
        const auto d = e.value<double>();
        if (!d || !(*d >= 0.0)) ok = false;
        else values.insert(*d);
      }
    if (!ok)
      errors.push_back(fmt::format("{}: expected a non-empty list of values >= 0 ({})", where,
                                   key == "gamma_values" ? "N/m" : "nl"));
  } else if (key == "gamma" || key == "vb_nl") {
    const toml::array* a = v.as_array();
    std::vector<double> r;
    if (a)
      for (const auto& e : *a)
        if (auto d = e.value<double>()) r.push_back(*d);
    if (!a || r.size() != 2 || a->size() != 2 || !(r[0] >= 0.0) || !(r[1] >= r[0])) {
      errors.push_back(fmt::format("{} = {}: expected [min, max] with 0 <= min <= max ({})", where,
                                   a ? fmt::format("{}", fmt::join(r, ", ")) : "not a list", key == "gamma" ? "N/m" : "nl"));
      return;
    }
    (key == "gamma" ? f.gamma_min : f.vb_min) = r[0];
    (key == "gamma" ? f.gamma_max : f.vb_max) = r[1];
  } else {
    errors.push_back(fmt::format("{}: unknown key; allowed models, gamma, vb_nl, gamma_values, vb_nl_values", where));
  }
}

}  // namespace

Selection Selection::from_toml(const std::filesystem::path& path) {
  Selection s = study_defaults();
  s.source = path.string();
  toml::table root;
  try {
    root = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}: {}", path.string(), e.description()));
  }
  const toml::table* laws = root["laws"].as_table();
  if (!laws && root.contains("laws"))
    throw InputError(fmt::format("{}: laws: expected a table ([laws] with [laws.NAME] tables), found a {}",
                                 path.string(), toml_type_name(*root.get("laws"))));
  if (!laws) {
    s.source += " (no [laws] table: the reference study's defaults)";
    return s;
  }
  std::vector<std::string> errors;
  const auto where = [&](const std::string& key) { return fmt::format("{}: laws.{}", path.string(), key); };
  for (const auto& [name_view, node] : *laws) {
    const std::string name(name_view.str());
    if (!selectable_laws().count(name)) {
      errors.push_back(fmt::format("{}: unknown law; allowed {}", where(name), fmt::join(selectable_laws(), ", ")));
      continue;
    }
    const toml::table* t = node.as_table();
    if (!t) {
      errors.push_back(fmt::format("{}: expected a table with models, gamma and/or vb_nl", where(name)));
      continue;
    }
    LawFilter& f = s.filters[name];
    for (const auto& [key_view, v] : *t) {
      const std::string key(key_view.str());
      read_filter_key(f, key, v, where(name + "." + key), errors);
    }
  }
  if (!errors.empty()) throw InputError(errors);
  return s;
}

nlohmann::json Selection::to_json() const {
  nlohmann::json j = {{"source", source}};
  for (const auto& [n, f] : filters) j["laws"][n] = f.to_json();
  return j;
}

}  // namespace ws::calib
