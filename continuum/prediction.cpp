// SPDX-License-Identifier: GPL-3.0-or-later
#include "continuum/prediction.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include "common/error.hpp"
#include "common/files.hpp"

namespace ws::continuum {

YieldProfile yield_profile(const Laws& laws, const PredictionCase& in, const Cohesion& c) {
  const double g = in.scales.g;
  if (in.density) return measured_yield_profile(in.density->column, in.geometry.H, g, laws.mu, c.c);
  const double rho_bulk = laws.solid_fraction * in.scales.rho;  // docs/physics.md §8: bulk density
  return YieldProfile::hydrostatic(rho_bulk, g, in.geometry.H, laws.mu, c.c);  // §8: P = rho_bulk g (H - z)
}

Prediction predict(const Laws& laws, const PredictionCase& in, const BandOptions& options) {
  validate(in.geometry);
  Prediction p;
  p.input = in;
  p.cohesion = cohesion(laws, in.liquid, in.scales);
  p.rho_bulk = laws.solid_fraction * in.scales.rho;
  const YieldProfile yield = yield_profile(laws, in, p.cohesion);
  p.P_avg = yield.pressure_mean();
  p.P_bottom = yield.pressure(0.0);
  p.geometry_factor = geometry_factor(in.geometry);
  p.torque_e14 = p.geometry_factor.M * (laws.mu * p.P_avg + p.cohesion.c);  // E14
  try {
    p.band = solve_band(yield, in.geometry, options);
    // E16 on the net-torque footing of M: the band's net torque 2 T_band.
    p.c_eq_band = p.band->net_torque() / p.geometry_factor.M - laws.mu * p.P_avg;
  } catch (const NumericalError& e) {
    p.band_error = e.what();
  }
  return p;
}

namespace {
nlohmann::json quantity(double v, const char* unit) { return {{"value", v}, {"unit", unit}}; }
}  // namespace

nlohmann::json to_json(const Prediction& p, const Laws& laws) {
  const auto& g = p.input.geometry;
  const auto& sc = p.input.scales;
  nlohmann::json j;
  j["geometry"] = {{"R_o_m", g.R_o}, {"R_i_m", g.R_i}, {"R_s_m", g.R_s}, {"H_m", g.H}};
  j["scales"] = {{"d_p_m", sc.d_p}, {"rho_kg_m3", sc.rho}, {"g_m_s2", sc.g}, {"f_g_N", sc.force()},
                 {"stress_Pa", sc.stress()}, {"torque_N_m", sc.torque()}};
  j["liquid"] = {{"vb_nl", p.input.liquid.vb / kNanolitre}, {"gamma_N_m", p.input.liquid.gamma},
                 {"theta_deg", p.input.liquid.theta * 180.0 / std::numbers::pi}};
  j["cohesion"] = {{"law", "E12: c* = gamma* (c0/gamma + p S_c*), S_c from E4"},
                   {"gamma_star", p.cohesion.gamma_star},
                   {"S_c_star", p.cohesion.sc_star},
                   {"c_star", p.cohesion.c_star},
                   {"c", quantity(p.cohesion.c, "Pa")}};
  j["pressure"] = {{"model", p.input.density ? "measured density profile" : "hydrostatic, rho_bulk g (H - z)"},
                   {"source", p.input.density ? p.input.density->source : ""},
                   {"rho_bulk", quantity(p.rho_bulk, "kg/m^3")},
                   {"P_avg", quantity(p.P_avg, "Pa")},
                   {"P_avg_star", p.P_avg / sc.stress()},
                   {"P_bottom", quantity(p.P_bottom, "Pa")},
                   {"P_avg_definition", "height average of P(z) over 0 <= z <= H"}};
  j["geometry_factor"] = {{"M_m3", p.geometry_factor.M},
                          {"outer_wall_m3", p.geometry_factor.outer_wall},
                          {"inner_wall_m3", p.geometry_factor.inner_wall},
                          {"rotating_bottom_m3", p.geometry_factor.rotating_bottom},
                          {"static_bottom_m3", p.geometry_factor.static_bottom}};
  j["torque_E14"] = {{"T", quantity(p.torque_e14, "N m")},
                     {"T_star", p.torque_e14 / sc.torque()},
                     {"T_stderr_from_mu", quantity(p.geometry_factor.M * laws.mu_stderr * p.P_avg, "N m")},
                     {"formula", "M (mu P_avg + c)"},
                     {"predicts", "E9's net torque (outer - inner): M counts rotating minus static parts"}};
  if (p.band) {
    const auto& b = *p.band;
    const double fvh = g.R_s * (1.0 - std::pow(g.H / g.R_s, 2.5));  // Fenistein & van Hecke (§8)
    j["band"] = {{"status", "solved"},
                 {"r_surface", quantity(b.r_surface, "m")},
                 {"r_surface_over_R_s", b.r_surface / g.R_s},
                 {"shift_over_R_s", 1.0 - b.r_surface / g.R_s},
                 {"fenistein_van_hecke_r", quantity(fvh, "m")},
                 {"torque", quantity(b.torque, "N m")},
                 {"torque_star", b.torque / sc.torque()},
                 {"torque_definition", "the torque across the band surface: predicts the outer wall's torque"},
                 {"torque_net", quantity(b.net_torque(), "N m")},
                 {"torque_net_star", b.net_torque() / sc.torque()},
                 {"torque_net_definition", "2 x torque: predicts E9's net torque (outer - inner), as E14 does"},
                 {"c_eq_E16", quantity(p.c_eq_band, "Pa")},
                 {"c_eq_E16_star", p.c_eq_band / sc.stress()},
                 {"n_stationary", b.n_stationary},
                 {"root", b.bisected ? "bisection to newton_tol (Newton stalled on a rough residual)" : "Newton"},
                 {"checks", {{"bc_residual", b.bc_residual},
                             {"first_integral_residual", b.integral_residual},
                             {"exact_solution_residual", b.exact_residual < 0 ? nlohmann::json(nullptr)
                                                                             : nlohmann::json(b.exact_residual)}}}};
  } else {
    j["band"] = {{"status", "no band"}, {"reason", p.band_error}};
  }
  return j;
}

std::string band_csv(const Prediction& p) {
  std::string s = "z_m,r_c_m,dr_c_dz,P_Pa,tau_y_Pa\n";
  if (!p.band) return s;
  for (const auto& q : p.band->profile) s += fmt::format("{:.9g},{:.12g},{:.9g},{:.9g},{:.9g}\n", q.z, q.r, q.drdz, q.P, q.tau);
  return s;
}

void write_file_atomic(const std::filesystem::path& path, const std::string& text) { ws::write_text_atomic(path, text); }

}  // namespace ws::continuum
