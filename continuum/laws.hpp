// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The calibrated macroscopic laws the continuum model consumes (contract with
// wetshear-calibrate, docs/continuum.md): friction mu (E8), the cohesion law
// c*(V_b, gamma) = gamma* (c0/gamma + p S_c*) (E12), the bulk solid fraction.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "common/files.hpp"
#include "common/physics/liquid.hpp"
#include "common/physics/scaling.hpp"

namespace ws::continuum {

struct Laws {
  double mu = 0.0;             ///< macroscopic friction (E8) [1]
  double mu_stderr = 0.0;      ///< its standard error [1]
  double p = 0.0;              ///< E12 slope: (c* - c0*) / gamma* = p S_c* [1]
  double c0_over_gamma = 0.0;  ///< c0* / gamma* [1] (may be fitted slightly negative)
  double p_stderr = 0.0;       ///< standard errors of p and c0/gamma (0 if not given)
  double c0_over_gamma_stderr = 0.0;
  double solid_fraction = 0.0; ///< bulk solid fraction phi [1]
  Scales scales;               ///< the scales the laws were calibrated with (docs/physics.md §2)
  std::string source;          ///< file name, for messages
};

/// Parse the laws document; InputError listing every missing or invalid entry.
Laws parse_laws(const nlohmann::json& doc, const std::string& source);
Laws read_laws(const std::filesystem::path& path, const JsonTrust& trust = {});

/// Liquid-bridge parameters of a prediction (SI; common/physics/liquid.hpp).
using physics::Liquid;

struct Cohesion {
  double gamma_star = 0.0;  ///< gamma / (f_g / d_p) (§2)
  double sc_star = 0.0;     ///< S_c / d_p, S_c from E4
  double c_star = 0.0;      ///< E12: gamma* (c0/gamma + p S_c*)
  double c = 0.0;           ///< c* f_g / d_p^2 [Pa]
  double c_star_stderr = 0.0;  ///< propagated from the laws' standard errors (uncorrelated)
  std::string warning;      ///< set when a slightly negative fitted c* was taken as 0
};

/// E12 with E4, scaled with `scales` (the predicted cell's particles). A fitted law may
/// give c* < 0 where the cohesion is small: within 2 standard errors of 0 it is taken as 0
/// (with a warning in Cohesion::warning); beyond that the laws are unphysical there and an
/// InputError says so.
Cohesion cohesion(const Laws& laws, const Liquid& liquid, const Scales& scales);

/// A JSON document the programs wrote, its content checksum verified (ws::read_json):
/// InputError naming the file.
nlohmann::json read_json_file(const std::filesystem::path& path, const JsonTrust& trust = {});

}  // namespace ws::continuum
