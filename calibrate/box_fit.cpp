// SPDX-License-Identifier: GPL-3.0-or-later
#include "calibrate/box_fit.hpp"

#include <fmt/format.h>

#include <cmath>

#include "common/error.hpp"
#include "common/h5.hpp"

namespace ws::calib {

BoxPoint read_box_point(const std::filesystem::path& run) {
  const h5::Reader r(run);
  const auto& root = r.root();
  if (!root.has_attr("scene") || root.attr_string("scene") != "shear-box")
    throw InputError(fmt::format("{}: not a shear-box run file (root attribute scene != \"shear-box\")", run.string()));
  const auto par = root.open_group("parameters"), st = root.open_group("steady");
  const double unit = par.attr_real("stress_unit");
  BoxPoint b;
  b.run = run.string();
  b.model = par.attr_string("contact.model");
  b.p_star = st.attr_real("P") / unit;
  b.p_star_se = st.attr_real("P_error") / unit;
  b.tau_star = st.attr_real("tau") / unit;
  b.tau_star_se = st.attr_real("tau_error") / unit;
  b.inertial_number = st.attr_real("inertial_number");
  b.mu_eff = st.attr_real("mu_eff");
  b.mu_eff_se = st.attr_real("mu_eff_error");
  return b;
}

BoxYield fit_box_yield(std::vector<BoxPoint> points) {
  const std::size_t n = points.size();
  std::vector<double> X(2 * n), y(n), sigma(n);
  for (std::size_t i = 0; i < n; ++i) {
    X[2 * i] = points[i].p_star;
    X[2 * i + 1] = 1.0;
    y[i] = points[i].tau_star;
  }
  const FitResult first = fit_linear("box yield law (E8)", {"mu", "c"}, X, y);
  const double mu0 = first["mu"].value;
  for (std::size_t i = 0; i < n; ++i) {
    sigma[i] = std::hypot(points[i].tau_star_se, mu0 * points[i].p_star_se);
    if (!(sigma[i] > 0))
      throw InputError(fmt::format("{}: the steady tau* and P* have no error (a series too short or constant)",
                                   points[i].run));
  }
  BoxYield r;
  r.fit = fit_linear("box yield law (E8)", {"mu", "c"}, X, y, sigma);
  r.mu = r.fit["mu"].value;
  r.mu_se = r.fit["mu"].se;
  r.c = r.fit["c"].value;
  r.c_se = r.fit["c"].se;
  r.points = std::move(points);
  return r;
}

nlohmann::json to_json(const BoxYield& y) {
  nlohmann::json j;
  j["law"] = "tau* = mu P* + c* (E8) from shear-box runs";
  j["mu"] = y.mu;
  j["mu_se"] = y.mu_se;
  j["c"] = y.c;
  j["c_se"] = y.c_se;
  j["n_points"] = y.fit.n_points;
  j["dof"] = y.fit.dof;
  j["chi2"] = y.fit.rss;
  for (const auto& p : y.points)
    j["points"].push_back({{"run", p.run},
                           {"model", p.model},
                           {"P_star", p.p_star},
                           {"P_star_se", p.p_star_se},
                           {"tau_star", p.tau_star},
                           {"tau_star_se", p.tau_star_se},
                           {"inertial_number", p.inertial_number},
                           {"mu_eff", p.mu_eff},
                           {"mu_eff_se", p.mu_eff_se}});
  return j;
}

}  // namespace ws::calib
