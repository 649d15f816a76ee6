// SPDX-License-Identifier: GPL-3.0-or-later
#include "calibrate/box_fit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "calibrate/json_io.hpp"
#include "calibrate/run_analysis.hpp"
#include "calibrate/run_summary.hpp"
#include "common/cli.hpp"
#include "common/error.hpp"
#include "common/files.hpp"
#include "common/h5.hpp"

namespace ws::calib {

BoxPoint read_box_point(const std::filesystem::path& run) {
  const h5::Reader r(run);
  const auto& root = r.root();
  if (!root.has_attr("scene") || root.attr_string("scene") != "shear-box")
    throw InputError(fmt::format("{}: not a shear-box run file (root attribute scene != \"shear-box\")", run.string()));
  for (const char* g : {"parameters", "steady"})
    if (!root.has(g)) throw InputError(fmt::format("{}: missing group /{}", run.string(), g));
  const auto par = root.open_group("parameters"), st = root.open_group("steady");
  BoxPoint b;
  b.run = run.string();
  b.par = read_contact_parameters(run, par, true);  // the box has no gravity: g of its unit f_g
  const auto R = [&](const h5::Group& g, const std::string& group, const std::string& name) {
    try {
      const double v = g.attr_real(name);
      if (!std::isfinite(v)) throw InputError(fmt::format("{}: {}/{} is not finite", run.string(), group, name));
      return v;
    } catch (const h5::Error&) {
      throw InputError(fmt::format("{}: missing numeric attribute {}/{}", run.string(), group, name));
    }
  };
  const auto S = [&](const std::string& name) { return R(st, "steady", name); };
  const double unit = R(par, "parameters", "stress_unit");
  if (!(unit > 0.0)) throw InputError(fmt::format("{}: parameters/stress_unit must be > 0", run.string()));
  b.p_star = S("P") / unit;
  b.p_star_se = S("P_error") / unit;
  b.tau_star = S("tau") / unit;
  b.tau_star_se = S("tau_error") / unit;
  b.inertial_number = S("inertial_number");
  b.mu_eff = S("mu_eff");
  b.mu_eff_se = S("mu_eff_error");
  // What the report shows beside the stress (older box files lack them: NaN, written as null).
  const auto optional = [&](const std::string& name) { return st.has_attr(name) ? S(name) : NAN; };
  b.solid_fraction = optional("solid_fraction");
  b.solid_fraction_se = optional("solid_fraction_error");
  b.coordination = optional("coordination");
  b.n_bridges = optional("n_bridges");
  return b;
}

namespace {

bool same(double a, double b) { return a == b || nearly_equal(a, b); }  // k_c may be inf in both

/// InputError naming every point whose contact parameters or scales differ from the first's.
void check_one_parameter_point(const std::vector<BoxPoint>& points) {
  std::vector<std::string> errors;
  const RunParameters& a = points.front().par;
  for (const auto& pt : points) {
    const RunParameters& b = pt.par;
    if (b.family != a.family || !same(b.liquid.gamma, a.liquid.gamma) || !same(b.vb_nl, a.vb_nl) ||
        !same(b.liquid.theta, a.liquid.theta) || !same(b.f_max, a.f_max) || !same(b.s_c, a.s_c) || !same(b.kc, a.kc))
      errors.push_back(fmt::format("{}: contact parameters ({}, gamma {:g} N/m, V_b {:g} nl, f_max {:g} N, k_c {:g} N/m) "
                                   "differ from {}'s ({}, {:g}, {:g}, {:g}, {:g}): one box fit is one parameter point, "
                                   "its runs differ only in box.pressure", pt.run, b.family, b.liquid.gamma, b.vb_nl,
                                   b.f_max, b.kc, points.front().run, a.family, a.liquid.gamma, a.vb_nl, a.f_max, a.kc));
    if (!same(b.scales.d_p, a.scales.d_p) || !same(b.scales.rho, a.scales.rho) || !same(b.scales.g, a.scales.g))
      errors.push_back(fmt::format("{}: different d_p, rho or g from {}; their scaled (*) values are not comparable",
                                   pt.run, points.front().run));
  }
  if (!errors.empty()) throw InputError(errors);
}

}  // namespace

BoxYield fit_box_yield(std::vector<BoxPoint> points) {
  const std::size_t n = points.size();
  if (n > 0) check_one_parameter_point(points);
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

nlohmann::json box_document(const BoxYield& y, const std::filesystem::path& out) {
  using nlohmann::json;
  const RunParameters& par = y.points.front().par;
  const Scales& sc = par.scales;
  json doc;
  doc["schema"] = "wetshear-calibrate/box/1";
  doc["version"] = cli::version_string("wetshear-calibrate");
  doc["instrument"] = "shear-box";
  doc["model"] = model_json(par);
  doc["scales"] = scales_json(sc);
  doc["yield"] = {{"law", "E8"},
                  {"relation", "tau* = mu P* + c*"},
                  {"source", "the steady (P*, tau*) of shear-box runs, one point per run (docs/shear-box.md)"},
                  {"weights", "1 / (se_tau*^2 + mu^2 se_P*^2), the block-averaged errors (E41)"},
                  {"n_points", y.fit.n_points},
                  {"mu", estimate_json(y.mu, y.mu_se)},
                  {"c_star", estimate_json(y.c, y.c_se)},
                  {"c_Pa", estimate_json(y.c * sc.stress(), y.c_se * sc.stress())},
                  {"covariance", yield_covariance_json(y.fit)},
                  {"residual", residual_json(y.fit)}};
  // The box's steady solid fraction rises with P*: its mean over the pressures, with the range.
  double phi = 0.0, lo = INFINITY, hi = -INFINITY, i_lo = INFINITY, i_hi = -INFINITY;
  for (const auto& p : y.points) {
    phi += p.solid_fraction / static_cast<double>(y.points.size());
    lo = std::min(lo, p.solid_fraction);
    hi = std::max(hi, p.solid_fraction);
    i_lo = std::min(i_lo, p.inertial_number);
    i_hi = std::max(i_hi, p.inertial_number);
  }
  doc["solid_fraction"] = {{"value", number(phi)}, {"min", number(lo)}, {"max", number(hi)},
                           {"n_points", y.points.size()},
                           {"region", "the whole box: the mean over its pressures of the steady solid fraction"}};
  doc["inertial_number"] = {{"min", i_lo}, {"max", i_hi}, {"definition", "E57, of each run's mean stress tensor"}};
  json pts = json::array();
  for (const auto& p : y.points)
    pts.push_back({{"run", path_in_document(p.run, out)},
                   {"P_star", p.p_star},
                   {"P_star_se", p.p_star_se},
                   {"tau_star", p.tau_star},
                   {"tau_star_se", p.tau_star_se},
                   {"inertial_number", p.inertial_number},
                   {"mu_eff", p.mu_eff},
                   {"mu_eff_se", p.mu_eff_se},
                   {"solid_fraction", number(p.solid_fraction)},
                   {"solid_fraction_se", number(p.solid_fraction_se)},
                   {"coordination", number(p.coordination)},
                   {"n_bridges", number(p.n_bridges)}});
  doc["points"] = pts;
  return doc;
}

}  // namespace ws::calib
