// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Which runs feed each across-run law (docs/physics.md §7.2): data, not code. A sweep file's
// [laws] table (or the reference study's defaults) gives, per law, a filter on the model
// family, the surface tension and the bridge volume; `wetshear-calibrate laws --select FILE`
// applies it and LAWS.json records, per fit, the runs used and those left out, and why.
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

namespace ws::calib {

struct LawFilter {
  std::set<std::string> families;  ///< model families admitted (dry, liquid, linear, linear:<kind>); empty: all
  double gamma_min = 0.0, gamma_max = std::numeric_limits<double>::infinity();  ///< closed range [N/m]
  double vb_min = 0.0, vb_max = std::numeric_limits<double>::infinity();        ///< closed range [nl]
  std::set<double> gamma_values, vb_values;  ///< when not empty: only these values (within the range) [N/m], [nl]

  /// "" if a run of this family, gamma and V_b is admitted; else why not.
  std::string refuses(const std::string& family, double gamma, double vb_nl) const;
  nlohmann::json to_json() const;
};

/// The laws a selection can name, in the order LAWS.json reports them.
inline const std::set<std::string>& selectable_laws() {
  static const std::set<std::string> names{"mu", "c0", "E10", "E11", "E12", "E13", "E17", "E18", "energy"};
  return names;
}

struct Selection {
  std::map<std::string, LawFilter> filters;  ///< one per selectable law
  std::string source = "defaults of the reference study";

  const LawFilter& operator[](const std::string& law) const { return filters.at(law); }

  /// The reference study's choice: mu from 0.02 <= gamma <= 0.04 N/m (liquid); E10 over the
  /// pendular V_b <= 200 nl; E11 where c* is linear in gamma (<= 0.04 N/m); E12, E17 and the
  /// energy scaling within both ranges; E13 up to 0.06 N/m with the dry run as gamma* = 0;
  /// E18 at gamma = 0.02 N/m for every family; c0 from every V_b = 0 run.
  static Selection study_defaults();
  /// Every run feeds every law of its family (no filter at all).
  static Selection everything();
  /// The defaults overridden by the [laws] table of a TOML file (a sweep file). Tables
  /// `[laws.NAME]` with keys `models` (list of families), `gamma` and `vb_nl` ([min, max]).
  /// `gamma_values` and `vb_nl_values` (lists) admit only those values, e.g. two surface
  /// tensions without the one between them. Unknown laws or keys and bad ranges are
  /// InputErrors naming the file and key.
  static Selection from_toml(const std::filesystem::path& path);
  nlohmann::json to_json() const;
};

}  // namespace ws::calib
