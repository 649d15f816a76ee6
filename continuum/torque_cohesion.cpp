// SPDX-License-Identifier: GPL-3.0-or-later
#include "continuum/torque_cohesion.hpp"

#include <fmt/format.h>

#include <cmath>

#include "common/cli.hpp"
#include "common/error.hpp"
#include "continuum/yield_profile.hpp"

namespace ws::continuum {

namespace {

struct Evaluation {
  double torque_net = 0.0;  ///< 2 T_band [N m]
  double dT_dc = 0.0;       ///< 2 A [m^3]
  double dT_dmu = 0.0;      ///< 2 B [N m]
  BandSolution band;
};

Evaluation evaluate(const TorqueCohesionInput& in, double c, const BandOptions& options) {
  const YieldProfile y = YieldProfile::hydrostatic(in.rho_bulk, in.g, in.geometry.H, in.mu, c);
  Evaluation e;
  e.band = solve_band(y, in.geometry, options);
  const BandMoments m = band_moments(e.band);
  e.torque_net = e.band.net_torque();  // docs/physics.md §8: the band's net torque
  e.dT_dc = 2.0 * m.area_moment;       // E52: envelope theorem
  e.dT_dmu = 2.0 * m.pressure_moment;
  return e;
}

}  // namespace

TorqueCohesion invert_torque(const TorqueCohesionInput& in, const BandOptions& options) {
  validate(in.geometry);
  std::vector<std::string> errors;
  if (!(in.torque_net > 0.0 && std::isfinite(in.torque_net)))
    errors.push_back(fmt::format("measured net torque {:g} N m: must be positive and finite", in.torque_net));
  if (!(in.rho_bulk > 0.0 && std::isfinite(in.rho_bulk)))
    errors.push_back(fmt::format("bulk density {:g} kg/m^3: must be positive and finite", in.rho_bulk));
  if (!(in.mu > 0.0 && std::isfinite(in.mu))) errors.push_back(fmt::format("mu = {:g}: must be positive and finite", in.mu));
  if (!(in.torque_se >= 0.0) || !(in.mu_se >= 0.0))
    errors.push_back(fmt::format("standard errors must be >= 0 (torque {:g} N m, mu {:g})", in.torque_se, in.mu_se));
  if (!errors.empty()) throw InputError(errors);

  TorqueCohesion out;
  Evaluation e = evaluate(in, 0.0, options);
  out.iterations = 1;
  out.torque_dry = e.torque_net;
  double c = 0.0;
  if (in.torque_net < e.torque_net) {
    // Below the cohesionless prediction: the band model has no c < 0 (the yield stress would be
    // negative at the surface); the first-order answer from the tangent at c = 0.
    out.extrapolated = true;
    c = (in.torque_net - e.torque_net) / e.dT_dc;
  } else {
    // Concave increasing T(c): Newton from below stays below the root and converges monotonically.
    const double tol = 1e-12 * in.torque_net;
    for (int k = 0; k < 50; ++k) {
      const double r = in.torque_net - e.torque_net;
      if (std::abs(r) <= tol) break;
      const double step = r / e.dT_dc;
      c += step;
      e = evaluate(in, c, options);
      ++out.iterations;
      if (std::abs(step) <= 1e-13 * std::max(std::abs(c), in.mu * in.rho_bulk * in.g * in.geometry.H)) break;
      if (k == 49) throw NumericalError(fmt::format("torque cohesion: no convergence after 50 Newton steps (c = {:g} Pa)", c));
    }
  }
  out.c = c;
  out.dc_dT = 1.0 / e.dT_dc;
  out.dc_dmu = -e.dT_dmu / e.dT_dc;
  out.se = std::hypot(out.dc_dT * in.torque_se, out.dc_dmu * in.mu_se);
  out.band = std::move(e.band);
  return out;
}

namespace {

double number_at(const nlohmann::json& doc, const std::string& source, const char* pointer) {
  const nlohmann::json::json_pointer p(pointer);
  if (!doc.contains(p) || !doc.at(p).is_number())
    throw InputError(fmt::format("{}: missing number {} (is it a `wetshear-calibrate run` result?)", source, pointer));
  return doc.at(p).get<double>();
}

}  // namespace

nlohmann::json add_torque_cohesion(const nlohmann::json& doc, const std::string& source, const BandOptions& options) {
  if (doc.value("schema", "") != "wetshear-calibrate/run/1")
    throw InputError(fmt::format("{}: not a per-run calibration (schema '{}', expected wetshear-calibrate/run/1)",
                                 source, doc.value("schema", "")));
  const auto N = [&](const char* p) { return number_at(doc, source, p); };
  TorqueCohesionInput in;
  in.geometry = {N("/geometry/R_o_m"), N("/geometry/R_i_m"), N("/geometry/R_s_m"), N("/geometry/H_bed_m")};
  in.rho_bulk = N("/solid_fraction/value") * N("/scales/rho_kg_m3");
  in.g = N("/scales/g_m_s2");
  in.mu = N("/yield/mu/value");
  in.mu_se = N("/yield/mu/stderr");
  in.torque_net = N("/torque/mean_N_m");
  in.torque_se = N("/torque/stderr_N_m");
  const double stress = N("/scales/stress_Pa");
  const double c_star = N("/yield/c_star/value"), c_star_se = N("/yield/c_star/stderr");
  const nlohmann::json::json_pointer cov_ptr("/yield/covariance/mu_c_star");
  const bool have_cov = doc.contains(cov_ptr) && doc.at(cov_ptr).is_number();
  const double cov_mu_c = have_cov ? doc.at(cov_ptr).get<double>() : 0.0;

  nlohmann::json out = doc;
  TorqueCohesion t;
  try {
    t = invert_torque(in, options);
  } catch (const NumericalError& e) {
    // No band surface at all (it closes below the free surface at high cohesion, or reaches the
    // surface inside the inner cylinder): E52 is not defined for this run. Recorded as such, so a
    // sweep goes on and the laws leave the run out with this reason; any other failure is an error.
    if (!dynamic_cast<const NoBandSurface*>(&e) && !dynamic_cast<const BandHitsInnerCylinder*>(&e)) throw;
    out["torque_cohesion"] = {
        {"law", "E52"},
        {"source", cli::version_string("wetshear-continuum")},
        {"c_T_Pa", {{"value", nullptr}, {"stderr", nullptr}}},
        {"c_T_star", {{"value", nullptr}, {"stderr", nullptr}, {"stderr_from_torque", nullptr}}},
        {"status", "no band solution"},
        {"warning", fmt::format("c_T is not defined for this run: the band model has no surface for its torque "
                                "({})", e.what())},
        {"inputs", {{"torque_net_N_m", in.torque_net}, {"torque_stderr_N_m", in.torque_se}, {"mu", in.mu},
                    {"mu_stderr", in.mu_se}, {"rho_bulk_kg_m3", in.rho_bulk}, {"H_bed_m", in.geometry.H}}}};
    return out;
  }
  const double cT = t.c / stress, cT_se = t.se / stress;
  // Difference c_T* - c*: both depend on mu (c_T through dc/dmu, c* through the fit's covariance).
  const double dcdmu_star = t.dc_dmu / stress;
  const double var_diff = cT_se * cT_se + c_star_se * c_star_se - 2.0 * dcdmu_star * cov_mu_c;
  const double diff = cT - c_star, diff_se = std::sqrt(std::max(var_diff, 0.0));
  const bool disagree = std::abs(diff) > 2.0 * diff_se;
  nlohmann::json j = {
      {"law", "E52"},
      {"definition", "c_T: the cohesion at which the band model's net torque 2 T_band(mu, c) equals the measured "
                     "net torque, for this run's mu, bulk density and bed height"},
      {"source", cli::version_string("wetshear-continuum")},
      {"c_T_Pa", {{"value", t.c}, {"stderr", t.se}}},
      {"c_T_star", {{"value", cT}, {"stderr", cT_se}, {"stderr_from_torque", std::abs(t.dc_dT) * in.torque_se / stress}}},
      {"status", t.extrapolated ? "extrapolated" : "solved"},
      {"sensitivity", {{"dc_dT_Pa_per_N_m", t.dc_dT}, {"dc_dmu_Pa", t.dc_dmu}}},
      {"torque_dry_prediction_N_m", t.torque_dry},
      {"band_solves", t.iterations},
      {"band_r_surface_m", t.band.r_surface},
      {"inputs", {{"torque_net_N_m", in.torque_net}, {"torque_stderr_N_m", in.torque_se}, {"mu", in.mu},
                  {"mu_stderr", in.mu_se}, {"rho_bulk_kg_m3", in.rho_bulk}, {"H_bed_m", in.geometry.H}}},
      {"compare",
       {{"c_star_E8", {{"value", c_star}, {"stderr", c_star_se}}},
        {"c_eq_star_E16", doc.value("/torque/c_eq_star"_json_pointer, nlohmann::json(nullptr))},
        {"c_T_minus_c_star", {{"value", diff}, {"stderr", diff_se}}},
        {"mu_c_covariance_used", have_cov},
        {"agree", !disagree},
        {"note", disagree ? fmt::format("c_T* and c* differ by {:.2f} combined standard errors: the band model with "
                                        "this mu does not reproduce both the band's yield law and the torque",
                                        std::abs(diff) / diff_se)
                          : "c_T* and c* agree within two combined standard errors"}}}};
  if (t.extrapolated)
    j["warning"] = fmt::format("the measured torque is {:.3g} % below the band model's cohesionless prediction: c_T < 0 "
                               "is the first-order value from the tangent at c = 0",
                               100.0 * (t.torque_dry - in.torque_net) / t.torque_dry);
  out["torque_cohesion"] = j;
  return out;
}

}  // namespace ws::continuum
