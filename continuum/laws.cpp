// SPDX-License-Identifier: GPL-3.0-or-later
#include "continuum/laws.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <vector>

#include "common/error.hpp"
#include "common/files.hpp"
#include "common/physics/contact.hpp"

namespace ws::continuum {

nlohmann::json read_json_file(const std::filesystem::path& path, const JsonTrust& trust) {
  return ws::read_json(path, trust);
}

Laws parse_laws(const nlohmann::json& doc, const std::string& source) {
  std::vector<std::string> errors;
  const auto get = [&](const char* pointer, double lo, bool lo_inclusive) {
    const nlohmann::json::json_pointer ptr(pointer);
    if (!doc.contains(ptr) || !doc.at(ptr).is_number()) {
      errors.push_back(fmt::format("{}: missing number {}", source, pointer));
      return 0.0;
    }
    const double v = doc.at(ptr).get<double>();
    if (!std::isfinite(v) || (lo_inclusive ? v < lo : v <= lo))
      errors.push_back(fmt::format("{}: {} = {} must be {} {}", source, pointer, v, lo_inclusive ? ">=" : ">", lo));
    return v;
  };
  Laws laws;
  laws.source = source;
  laws.mu = get("/mu/value", 0.0, false);
  laws.mu_stderr = get("/mu/stderr", 0.0, true);
  const double any = -std::numeric_limits<double>::infinity();
  // Fitted coefficients may come out slightly negative where the cohesion is small: they
  // are checked where they are used (cohesion()), against their standard errors.
  laws.p = get("/cohesion/p/value", any, false);
  laws.c0_over_gamma = get("/cohesion/c0_over_gamma/value", any, false);
  const auto stderr_of = [&](const char* pointer) {
    const nlohmann::json::json_pointer ptr(pointer);
    return doc.contains(ptr) && doc.at(ptr).is_number() ? std::abs(doc.at(ptr).get<double>()) : 0.0;
  };
  laws.p_stderr = stderr_of("/cohesion/p/stderr");
  laws.c0_over_gamma_stderr = stderr_of("/cohesion/c0_over_gamma/stderr");
  laws.solid_fraction = get("/density/solid_fraction/value", 0.0, false);
  laws.scales.d_p = get("/scales/d_p_m", 0.0, false);
  laws.scales.rho = get("/scales/rho_kg_m3", 0.0, false);
  laws.scales.g = get("/scales/g_m_s2", 0.0, false);
  const double f_g = get("/scales/f_g_N", 0.0, false);
  const double stress = get("/scales/stress_Pa", 0.0, false);
  if (laws.solid_fraction > 1.0)
    errors.push_back(fmt::format("{}: /density/solid_fraction/value = {} exceeds 1", source, laws.solid_fraction));
  if (errors.empty()) {
    // The stored units must be those of docs/physics.md §2 for the stored d_p, rho, g.
    if (std::abs(f_g - laws.scales.force()) > 1e-6 * f_g)
      errors.push_back(fmt::format("{}: /scales/f_g_N = {} differs from rho g (pi/6) d_p^3 = {}", source, f_g,
                                   laws.scales.force()));
    if (std::abs(stress - laws.scales.stress()) > 1e-6 * stress)
      errors.push_back(fmt::format("{}: /scales/stress_Pa = {} differs from f_g / d_p^2 = {}", source, stress,
                                   laws.scales.stress()));
  }
  if (!errors.empty()) throw InputError(errors);
  return laws;
}

Laws read_laws(const std::filesystem::path& path, const JsonTrust& trust) {
  return parse_laws(read_json_file(path, trust), path.string());
}

Cohesion cohesion(const Laws& laws, const Liquid& liquid, const Scales& scales) {
  if (!(liquid.vb >= 0.0) || !(liquid.gamma >= 0.0))
    throw InputError(fmt::format("liquid: V_b = {} m^3 and gamma = {} N/m must be >= 0", liquid.vb, liquid.gamma));
  Cohesion c;
  c.gamma_star = liquid.gamma / scales.surface_tension();                            // §2
  c.sc_star = physics::rupture_distance(liquid.vb, liquid.theta) / scales.length();     // E4, §2
  c.c_star = c.gamma_star * (laws.c0_over_gamma + laws.p * c.sc_star);               // E12
  c.c_star_stderr = c.gamma_star * std::hypot(laws.c0_over_gamma_stderr, laws.p_stderr * c.sc_star);
  if (c.c_star < 0.0) {
    if (-c.c_star > 2.0 * c.c_star_stderr)
      throw InputError(fmt::format(
          "{}: the cohesion law gives c* = {:.4g} +- {:.2g} < 0 at V_b = {:.4g} nl, gamma = {:.4g} N/m, more than 2 "
          "standard errors below 0: the calibration is unphysical here",
          laws.source, c.c_star, c.c_star_stderr, liquid.vb / kNanolitre, liquid.gamma));
    c.warning = fmt::format("the cohesion law gives c* = {:.3g} +- {:.2g}, consistent with 0 within 2 standard errors; "
                            "c* = 0 is used",
                            c.c_star, c.c_star_stderr);
    c.c_star = 0.0;
  }
  c.c = c.c_star * scales.stress();                                                  // §2
  return c;
}

}  // namespace ws::continuum
