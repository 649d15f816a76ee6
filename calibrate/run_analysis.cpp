// SPDX-License-Identifier: GPL-3.0-or-later
#include "calibrate/run_analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "calibrate/band.hpp"
#include "calibrate/band_profile.hpp"
#include "calibrate/block_average.hpp"
#include "calibrate/json_io.hpp"
#include "calibrate/macro_torque.hpp"
#include "calibrate/yield_fit.hpp"
#include "common/cli.hpp"
#include "common/error.hpp"

namespace ws::calib {

namespace {

/// Median and range of the inertial number over the band (how far from quasi-static).
nlohmann::json inertial_number_stats(const std::vector<double>& gammadot, const std::vector<double>& pressure,
                                     const Scales& sc) {
  std::vector<double> I = inertial_numbers(gammadot, pressure, sc.d_p, sc.rho);
  if (I.empty()) return {{"n_points", 0}};
  std::sort(I.begin(), I.end());
  const std::size_t n = I.size();
  const double median = n % 2 ? I[n / 2] : 0.5 * (I[n / 2 - 1] + I[n / 2]);
  return {{"definition", "gammadot d_p / sqrt(P / rho)"}, {"median", median}, {"min", I.front()},
          {"max", I.back()}, {"n_points", n}};
}

/// Mean solid fraction in the bulk: margin d_p away from both cylinders, the bottom and the bed height.
std::pair<double, std::size_t> bulk_solid_fraction(const RunData& run, double margin) {
  const auto& g = run.par.geometry;
  const double m = margin * run.par.scales.d_p;
  const GridField& f = run.solid_fraction;
  double s = 0.0;
  std::size_t n = 0;
  for (std::size_t ir = 0; ir < f.r.size(); ++ir)
    for (std::size_t iz = 0; iz < f.z.size(); ++iz) {
      const double r = f.r[ir], z = f.z[iz];
      if (r < g.R_i + m || r > g.R_o - m || z < m || z > run.par.H_bed - m) continue;
      s += f.at(ir, iz);
      ++n;
    }
  if (n == 0)
    throw InputError(fmt::format("{}: no field point in the bulk region ({:g} d_p from the walls, bottom and bed height)",
                                 run.path.string(), margin));
  return {s / static_cast<double>(n), n};
}

/// A block-averaged steady-state mean of one torque series (E9) over the fields' window.
nlohmann::json torque_estimate(const RunData& run, const std::vector<double>& series, double t0, const Scales& sc) {
  std::vector<double> T;
  for (std::size_t i = 0; i < run.t.size(); ++i)
    if (run.t[i] >= t0 && run.t[i] <= run.t_end) T.push_back(series[i]);
  const BlockAverage ba = block_average(T);
  return {{"mean_N_m", ba.mean}, {"stderr_N_m", ba.se}, {"mean_star", ba.mean / sc.torque()},
          {"stderr_star", ba.se / sc.torque()}};
}

/// The tau of E8 on the grid: sqrt(J2) as written by the DEM, or sqrt(sigma_rphi^2 + sigma_phiz^2).
GridField shear_stress(const RunData& run, RunOptions::Stress which) {
  if (which == RunOptions::Stress::sqrt_j2) return run.shear_stress;
  if (run.stress_rphi.v.size() != run.shear_stress.v.size() || run.stress_phiz.v.size() != run.shear_stress.v.size())
    throw InputError(fmt::format("{}: --stress shear needs fields/stress_rphi and fields/stress_phiz", run.path.string()));
  GridField t = run.stress_rphi;
  for (std::size_t i = 0; i < t.v.size(); ++i) t.v[i] = std::hypot(run.stress_rphi.v[i], run.stress_phiz.v[i]);
  return t;
}

}  // namespace

nlohmann::json scales_json(const Scales& s) {
  return {{"d_p_m", s.d_p},          {"rho_kg_m3", s.rho},
          {"g_m_s2", s.g},           {"f_g_N", s.force()},
          {"stress_Pa", s.stress()}, {"surface_tension_N_m", s.surface_tension()},
          {"torque_N_m", s.torque()}};
}

nlohmann::json model_json(const RunParameters& p) {
  const Scales& sc = p.scales;
  return {{"contact_model", p.model},
          {"family", p.family},
          {"equivalence", p.equivalence},
          {"gamma_N_m", p.liquid.gamma},
          {"gamma_star", p.liquid.gamma / sc.surface_tension()},  // docs/physics.md §2: gamma / (f_g / d_p)
          {"vb_nl", p.vb_nl},
          {"theta_rad", p.liquid.theta},
          // JSON has no inf: an infinite k_c (no adhesion, V_b = 0) is null, flagged beside it
          {"kc_N_m", std::isinf(p.kc) ? nlohmann::json(nullptr) : nlohmann::json(p.kc)},
          {"kc_infinite", std::isinf(p.kc)},
          {"f_max_N", p.f_max},
          {"S_c_m", p.s_c},
          {"S_c_star", p.s_c / sc.length()},  // §2
          {"energy_J", p.energy},
          {"energy_star", p.energy / sc.energy()}};  // §2: E / (f_g d_p)
}

namespace {

/// The cell, with E15 at the measured filling height (the settled bed), not the nominal H.
nlohmann::json geometry_json(const RunParameters& p, double M) {
  const auto& g = p.geometry;
  const double d = p.scales.d_p;
  return {{"R_o_m", g.R_o},
          {"R_i_m", g.R_i},
          {"R_s_m", g.R_s},
          {"H_m", g.H},
          {"H_bed_m", p.H_bed},
          {"Phi_rad", g.Phi},
          {"M_m3", M},
          {"M_star", M / (d * d * d)},
          {"M_nominal_H_m3", geometry_factor(g).M},
          {"M_definition", "E15 with H = H_bed, the settled bed height of the run's packing"}};
}

/// Each band height with its erf fit of the angular velocity profile.
nlohmann::json band_heights_json(const RunData& run, const Band& band, const Scales& sc) {
  const auto profiles = fit_band_profiles(run.omega, band);
  nlohmann::json heights = nlohmann::json::array();
  for (std::size_t k = 0; k < band.heights.size(); ++k) {
    const auto& h = band.heights[k];
    const auto& bp = profiles[k];
    nlohmann::json erf = {{"fitted", bp.fitted}};
    if (bp.fitted) {
      erf["centre_m"] = estimate_json(bp.centre, bp.centre_se);
      erf["width_m"] = estimate_json(bp.width, bp.width_se);
      erf["amplitude_rad_s"] = estimate_json(bp.amplitude, bp.amplitude_se);
      erf["rms_rad_s"] = bp.rms;
    } else {
      erf["reason"] = bp.reason;
    }
    heights.push_back({{"z_m", h.z},
                       {"z_star", h.z / sc.length()},
                       {"gammadot_max_1_s", h.gammadot_max},
                       {"n_points", h.n_points},
                       {"r_min_m", h.r_min},
                       {"r_max_m", h.r_max},
                       {"erf", erf}});
  }
  return heights;
}

nlohmann::json yield_json(const YieldFit& y, const RunOptions& opt, const Scales& sc) {
  return {{"law", "E8"},
          {"relation", "tau* = mu P* + c*"},
          {"P_min_star", opt.p_min},
          {"stress_measure", opt.stress == RunOptions::Stress::shear ? "sqrt(sigma_rphi^2 + sigma_phiz^2)" : "sqrt(J2)"},
          {"loss", y.fit.loss},
          {"n_points", y.fit.n_points},
          {"mu", estimate_json(y.mu, y.mu_se)},
          {"c_star", estimate_json(y.c, y.c_se)},
          {"c_Pa", estimate_json(y.c * sc.stress(), y.c_se * sc.stress())},
          {"covariance", yield_covariance_json(y.fit)},  // for the error of tau* = mu P* + c* at any P*
          {"residual", {{"rss", y.fit.rss}, {"rms", y.fit.rms}, {"dof", y.fit.dof}}}};
}

/// Steady-state torques (E9) with block-averaged standard errors: net = outer - inner, each
/// wall group's torque on the material, and the balance outer + inner (~0 in steady state);
/// E14 and E16 with this run's E8 fit.
nlohmann::json torque_json(const RunData& run, const RunOptions& opt, double M_star, const YieldFit& y, double p_avg) {
  const Scales& sc = run.par.scales;
  const double t0 = opt.t_steady.value_or(run.t_start);
  std::size_t n_steady = 0;
  for (double t : run.t) n_steady += t >= t0 && t <= run.t_end;
  if (n_steady < 8)
    throw InputError(fmt::format("{}: {} torque samples at t >= {:g} s (steady state), need at least 8", run.path.string(),
                                 n_steady, t0));
  std::vector<double> T, balance(run.t.size());
  for (std::size_t i = 0; i < run.t.size(); ++i) {
    if (run.t[i] >= t0 && run.t[i] <= run.t_end) T.push_back(run.torque_net[i]);  // the fields' window
    balance[i] = run.torque_outer[i] + run.torque_inner[i];
  }
  const BlockAverage ba = block_average(T);
  const double T_star = ba.mean / sc.torque(), T_se_star = ba.se / sc.torque();  // §2: T / (f_g d_p)
  nlohmann::json bal = torque_estimate(run, balance, t0, sc);
  const nlohmann::json outer = torque_estimate(run, run.torque_outer, t0, sc);
  bal["relative_to_outer"] = number(bal["mean_N_m"].get<double>() / outer["mean_N_m"].get<double>());
  bal["definition"] = "torque_outer + torque_inner: zero in steady state (the smooth walls carry no z torque)";
  return {{"t_steady_s", t0},
          {"n_samples", ba.n},
          {"mean_N_m", ba.mean},
          {"stderr_N_m", ba.se},
          {"stderr_uncorrelated_N_m", ba.se_uncorrelated},
          {"n_effective", ba.n_effective},
          {"block_size", ba.levels[ba.plateau_level].block_size},
          {"plateau_found", ba.plateau_found},
          {"mean_star", T_star},
          {"stderr_star", T_se_star},
          {"definition", "mean_N_m, stderr_N_m: the net torque of E9, torque_outer - torque_inner"},
          {"outer", outer},
          {"inner", torque_estimate(run, run.torque_inner, t0, sc)},
          {"balance", bal},
          {"macro_star", macro_torque(M_star, y.mu, p_avg, y.c)},              // E14 (net footing)
          {"c_eq_star", equivalent_cohesion(T_star, M_star, y.mu, p_avg)}};  // E16 (this run's mu)
}

}  // namespace

nlohmann::json analyse_run(const RunData& run, const RunOptions& opt) {
  const RunParameters& p = run.par;
  const Scales& sc = p.scales;
  nlohmann::json doc;
  doc["schema"] = "wetshear-calibrate/run/1";
  doc["version"] = cli::version_string("wetshear-calibrate");
  doc["run_file"] = run.path.string();
  doc["model"] = model_json(p);
  doc["scales"] = scales_json(sc);
  const auto& g = p.geometry;
  const double M = geometry_factor(g.at_height(p.H_bed)).M;  // E15 at the settled bed
  const double M_star = M / (sc.d_p * sc.d_p * sc.d_p);
  doc["geometry"] = geometry_json(p, M);

  const auto [phi, n_phi] = bulk_solid_fraction(run, opt.wall_margin);
  doc["solid_fraction"] = {{"value", phi},
                           {"n_points", n_phi},
                           {"region", fmt::format("{:g} d_p from the cylinders, the bottom and H_bed", opt.wall_margin)}};

  // Shear band (§7.1), restricted to the heights inside the bulk, and its (P*, tau*) points.
  Band band = detect_band(run.gammadot, opt.band_fraction);
  const BulkCriterion bulk = restrict_to_bulk(band, run.solid_fraction, phi, opt.bulk_fraction);
  std::vector<double> P = band.sample(run.pressure), tau = band.sample(shear_stress(run, opt.stress));
  const auto inertial = inertial_number_stats(band.sample(run.gammadot), P, sc);  // P in Pa, before scaling
  for (auto& v : P) v /= sc.stress();  // §2: P* = P / (f_g / d_p^2)
  for (auto& v : tau) v /= sc.stress();
  double p_avg = 0.0;
  for (double v : P) p_avg += v;
  p_avg /= static_cast<double>(P.size());
  doc["band"] = {{"fraction", band.fraction},
                 {"n_points", P.size()},
                 {"P_avg_star", p_avg},
                 {"P_avg_Pa", p_avg * sc.stress()},
                 {"P_avg_definition", "mean pressure over the band points inside the bulk"},
                 {"bulk_criterion", {{"solid_fraction_over_bulk_min", bulk.fraction},
                                     {"bulk_solid_fraction", bulk.phi_bulk},
                                     {"z_excluded_m", bulk.z_excluded},
                                     {"solid_fraction_excluded", bulk.phi_excluded}}},
                 {"inertial_number", inertial},
                 {"heights", band_heights_json(run, band, sc)},
                 // The band's points, for plots of tau* against P* (the fit uses P* > P*_min).
                 {"points", {{"P_star", P}, {"tau_star", tau}}}};

  // E8: tau* = mu P* + c*
  const YieldFit y = fit_yield(P, tau, opt.p_min, opt.loss);
  doc["yield"] = yield_json(y, opt, sc);
  doc["torque"] = torque_json(run, opt, M_star, y, p_avg);
  return doc;
}

}  // namespace ws::calib
