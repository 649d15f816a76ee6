// SPDX-License-Identifier: GPL-3.0-or-later
#include "continuum/run_comparison.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <vector>

#include "common/error.hpp"

namespace ws::continuum {

MeasuredRun parse_run_calibration(const nlohmann::json& doc, const std::string& source) {
  std::vector<std::string> errors;
  const auto num = [&](const char* pointer) {
    const nlohmann::json::json_pointer ptr(pointer);
    if (doc.contains(ptr) && doc.at(ptr).is_number()) return doc.at(ptr).get<double>();
    errors.push_back(fmt::format("{}: missing number {} (is it a `wetshear-calibrate run` result?)", source, pointer));
    return 0.0;
  };
  MeasuredRun run;
  run.name = doc.value("run_file", source);
  // E15 and the pressure profile at the settled bed height, the nominal H reported beside it.
  run.geometry = {num("/geometry/R_o_m"), num("/geometry/R_i_m"), num("/geometry/R_s_m"), num("/geometry/H_bed_m")};
  run.H_nominal = num("/geometry/H_m");
  run.scales.d_p = num("/scales/d_p_m");
  run.scales.rho = num("/scales/rho_kg_m3");
  run.scales.g = num("/scales/g_m_s2");
  run.liquid = {num("/model/vb_nl") * kNanolitre, num("/model/gamma_N_m"), num("/model/theta_rad")};
  run.torque = num("/torque/mean_N_m");
  const nlohmann::json::json_pointer se("/torque/stderr_N_m");
  run.torque_stderr = doc.contains(se) && doc.at(se).is_number() ? doc.at(se).get<double>() : 0.0;
  const auto optional_number = [&](const char* pointer) -> std::optional<double> {
    const nlohmann::json::json_pointer ptr(pointer);
    if (doc.contains(ptr) && doc.at(ptr).is_number()) return doc.at(ptr).get<double>();
    return std::nullopt;
  };
  run.torque_outer = optional_number("/torque/outer/mean_N_m");
  run.torque_outer_stderr = optional_number("/torque/outer/stderr_N_m");
  run.torque_inner = optional_number("/torque/inner/mean_N_m");
  run.torque_inner_stderr = optional_number("/torque/inner/stderr_N_m");
  const nlohmann::json::json_pointer pavg("/band/P_avg_Pa");
  if (doc.contains(pavg) && doc.at(pavg).is_number()) run.P_avg = doc.at(pavg).get<double>();
  const nlohmann::json::json_pointer heights("/band/heights");
  if (doc.contains(heights) && doc.at(heights).is_array()) {
    for (const auto& h : doc.at(heights)) {
      const nlohmann::json::json_pointer centre("/erf/centre_m/value");
      if (!h.contains("z_m") || !h.contains(centre) || !h.at(centre).is_number()) continue;
      if (!h.value("/erf/fitted"_json_pointer, false)) continue;
      const double z = h["z_m"].get<double>();
      if (!run.band_centre_z || z > *run.band_centre_z) {
        run.band_centre_z = z;
        run.band_centre = h.at(centre).get<double>();
      }
    }
  }
  if (!errors.empty()) throw InputError(errors);
  validate(run.geometry);
  return run;
}

namespace {
nlohmann::json relative(double predicted, double measured) {
  if (measured == 0.0) return nullptr;
  return (predicted - measured) / measured;
}

/// r_c at height z by linear interpolation of the band profile.
double band_radius_at(const BandSolution& b, double z) {
  const auto& p = b.profile;
  const auto it = std::lower_bound(p.begin(), p.end(), z, [](const BandPoint& q, double v) { return q.z < v; });
  if (it == p.begin()) return p.front().r;
  if (it == p.end()) return p.back().r;
  const auto& hi = *it;
  const auto& lo = *(it - 1);
  return lo.r + (hi.r - lo.r) * (z - lo.z) / (hi.z - lo.z);
}
}  // namespace

nlohmann::json compare_with_run(const Laws& laws, const MeasuredRun& run, const BandOptions& options,
                                const std::optional<MeasuredDensity>& density) {
  PredictionCase in;
  in.geometry = run.geometry;
  in.scales = run.scales;
  in.liquid = run.liquid;
  in.density = density;  // §8: the measured profile where one is given, at the bed height
  const Prediction p = predict(laws, in, options);
  nlohmann::json j;
  j["run"] = run.name;
  j["fill_height"] = {{"H_bed_m", run.geometry.H}, {"H_nominal_m", run.H_nominal},
                      {"used", "H_bed, the settled bed height, for M (E15) and the pressure profile"}};
  nlohmann::json measured = {{"torque_net_N_m", run.torque}, {"torque_net_stderr_N_m", run.torque_stderr}};
  if (run.torque_outer) {
    measured["torque_outer_N_m"] = *run.torque_outer;
    measured["torque_outer_stderr_N_m"] = run.torque_outer_stderr.value_or(0.0);
  }
  if (run.torque_inner) {
    measured["torque_inner_N_m"] = *run.torque_inner;
    measured["torque_inner_stderr_N_m"] = run.torque_inner_stderr.value_or(0.0);
  }
  if (run.band_centre) {
    measured["band_centre_m"] = *run.band_centre;
    measured["band_centre_z_m"] = *run.band_centre_z;
  }
  if (run.P_avg) measured["P_avg_Pa"] = *run.P_avg;
  j["measured"] = measured;
  j["predicted"] = to_json(p, laws);
  // Like with like (§8): E14 (M counts rotating minus static parts) and twice the band integral
  // predict the net torque; the band integral alone predicts the outer wall's torque.
  nlohmann::json rel = {{"torque_net_E14", relative(p.torque_e14, run.torque)}};
  // E16 with the measured net torque and the calibrated mu (the band's measured P_avg when available).
  const double P_avg = run.P_avg.value_or(p.P_avg);
  j["c_eq_E16_from_measured_torque_Pa"] = run.torque / p.geometry_factor.M - laws.mu * P_avg;
  if (p.band) {
    rel["torque_net_band"] = relative(p.band->net_torque(), run.torque);
    if (run.torque_outer) rel["torque_outer_band"] = relative(p.band->torque, *run.torque_outer);
    if (run.band_centre) {
      const double r_model = band_radius_at(*p.band, *run.band_centre_z);
      j["predicted"]["band"]["r_at_measured_height_m"] = r_model;
      rel["band_centre"] = relative(r_model, *run.band_centre);
    }
  }
  j["relative_difference"] = rel;
  j["relative_difference_definition"] = "(predicted - measured) / measured";
  return j;
}

}  // namespace ws::continuum
