// SPDX-License-Identifier: GPL-3.0-or-later
#include "calibrate/laws.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <set>

#include "calibrate/json_io.hpp"
#include "calibrate/least_squares.hpp"
#include "calibrate/macro_torque.hpp"
#include "calibrate/replicas.hpp"
#include "calibrate/run_analysis.hpp"
#include "common/cli.hpp"
#include "common/error.hpp"
#include "common/h5.hpp"

namespace ws::calib {

using nlohmann::json;

namespace {

double get(const json& doc, const std::string& source, const std::string& pointer) {
  const json::json_pointer ptr(pointer);
  if (!doc.contains(ptr) || !doc.at(ptr).is_number())
    throw InputError(fmt::format("{}: missing number {} (is it a `wetshear-calibrate run` or `box` result?)", source,
                                 pointer));
  return doc.at(ptr).get<double>();
}

std::string key(double v) { return fmt::format("{:.6g}", v); }

/// Points of one law, the runs they came from, and the runs its selection left out.
struct Points {
  std::vector<double> x, y, sigma;
  std::vector<std::string> runs;
  std::vector<SharedError> shared;
  json left_out = json::array();  ///< {run, reason} of each run the selection refused
  std::vector<double> left_x, left_y;
  void add(double xi, double yi, double si, const std::string& run) {
    x.push_back(xi);
    y.push_back(yi);
    sigma.push_back(si);
    runs.push_back(run);
    for (auto& s : shared) s.sensitivity.push_back(0.0);
  }
  /// Add the point if the law's filter admits the run; otherwise record it as left out
  /// (with its coordinates, for the plots). Returns whether it was added.
  bool offer(const LawFilter& f, const RunSummary& r, double xi, double yi, double si) {
    return offer_as(f, r, r.vb_nl, xi, yi, si);
  }
  /// The same, judging the run as if its V_b were vb_nl (the dry run is the gamma* = 0 point
  /// of every V_b of E13).
  bool offer_as(const LawFilter& f, const RunSummary& r, double vb_nl, double xi, double yi, double si) {
    std::string why = f.refuses(r.family, r.gamma, vb_nl);
    if (why.empty() && !r.c_undefined.empty() && !(std::isfinite(yi) && std::isfinite(si))) why = r.c_undefined;
    if (why.empty()) {
      add(xi, yi, si, r.source);
      return true;
    }
    left_out.push_back({{"run", r.source}, {"reason", why}});
    left_x.push_back(xi);
    left_y.push_back(yi);
    return false;
  }
  void annotate(json& j) const {
    j["left_out"] = left_out;
    if (!left_x.empty()) j["left_out_data"] = {{"x", left_x}, {"y", left_y}};
  }
};

bool is_fitted(const json& j) { return j.value("status", "") == "fitted"; }

/// One law's outcome, typed: what later fits read from it (fitted(), value, se, reason) and what
/// LAWS.json shows of it (to_json, once, where the document is assembled). A law is a weighted
/// mean (E8's mu, c0*, ...), a fit (FitResult), or not fitted (no fit was possible or asked for), or not
/// defined for the runs' instrument (a law of the ring's torque on shear-box points).
struct Law {
  enum class Kind { none, mean, fit };
  enum class Status { fitted, not_fitted, not_selected, error, not_defined };
  std::string law, relation;
  Kind kind = Kind::none;
  Status status = Status::not_fitted;
  std::string reason;
  double value = NAN, se = NAN;  ///< a weighted mean's, or a one-parameter fit's
  FitResult fit;                 ///< Kind::fit and fitted
  WeightedMean mean;             ///< Kind::mean and fitted
  Points pts;
  json extra = json::object();   ///< fields of this law beside the common ones (vb_nl, P_avg, ...)
  bool fitted() const { return status == Status::fitted; }
};

Law not_fitted(const std::string& law, const std::string& reason) {
  Law l;
  l.law = law;
  l.reason = reason;
  return l;
}

/// The laws of the ring's torque and band on shear-box points: status "not defined", with why.
const char* const kNeedsTheRing =
    "not defined for shear-box runs: it needs the ring's net torque (E9) and its band (E37, E15), which a box has not";
Law not_defined(const std::string& law) {
  Law l = not_fitted(law, kNeedsTheRing);
  l.status = Law::Status::not_defined;
  return l;
}

void to_json(json& j, const Law& l) {
  using S = Law::Status;
  if (l.kind == Law::Kind::none) {
    j = {{"law", l.law}, {"status", l.status == S::not_defined ? "not defined" : "not fitted"}, {"reason", l.reason}};
  } else if (l.kind == Law::Kind::mean) {
    if (l.fitted())
      j = {{"law", l.law},          {"status", "fitted"},       {"method", "inverse-variance weighted mean"},
           {"value", l.mean.value}, {"stderr", number(l.mean.se)}, {"n_points", l.mean.n},
           {"chi2_red", number(l.mean.chi2_red)}, {"runs", l.pts.runs},
           {"data", {{"y", l.pts.y}, {"sigma", l.pts.sigma}}}};
    else
      j = {{"law", l.law}, {"status", "error"}, {"reason", l.reason}, {"runs", l.pts.runs}};
    j["left_out"] = l.pts.left_out;
    if (!l.pts.left_y.empty()) j["left_out_data"] = {{"y", l.pts.left_y}};
  } else {
    j = {{"law", l.law}, {"relation", l.relation}};
    if (l.status == S::fitted) {
      const FitResult& f = l.fit;
      j["status"] = "fitted";
      j["n_points"] = f.n_points;
      json params = json::object();
      for (const auto& p : f.params) params[p.name] = {{"value", number(p.value)}, {"stderr", number(p.se)}};
      j["parameters"] = params;
      if (f.params.size() == 1) {
        j["value"] = number(f.params[0].value);
        j["stderr"] = number(f.params[0].se);
      }
      j["residual"] = residual_json(f);
      std::vector<std::string> names;
      for (const auto& p : f.params) names.push_back(p.name);
      j["covariance"] = covariance_json(names, f.covariance);  // for propagating the law's error
      j["runs"] = l.pts.runs;
      j["data"] = {{"x", l.pts.x}, {"y", l.pts.y}, {"sigma", l.pts.sigma}};
    } else {
      j["status"] = l.status == S::not_selected ? "not selected" : "error";
      j["reason"] = l.reason;
      if (l.status == S::error) j["runs"] = l.pts.runs;
    }
    l.pts.annotate(j);
  }
  for (const auto& [k, v] : l.extra.items()) j[k] = v;
}

/// Fit, or report the fit's InputError (too few points, degenerate x) as status "error";
/// a group whose every run the selection left out is "not selected" (no fit was asked for).
Law attempt(const std::string& law, const std::string& relation, const Points& pts,
            const std::function<FitResult(const Points&)>& fit) {
  Law l;
  l.law = law;
  l.relation = relation;
  l.kind = Law::Kind::fit;
  l.pts = pts;
  if (pts.x.empty() && !pts.left_out.empty()) {
    l.status = Law::Status::not_selected;
    l.reason = "the selection leaves out every run of this group";
    return l;
  }
  // A law the data cannot fit (too few or degenerate points: InputError; a singular covariance, as
  // the reference sweep's yield-basis energy power law once had: NumericalError) is reported with its
  // reason; the other laws are still fitted.
  try {
    l.fit = fit(pts);
    l.status = Law::Status::fitted;
    if (l.fit.params.size() == 1) {
      l.value = l.fit.params[0].value;
      l.se = l.fit.params[0].se;
    }
  } catch (const InputError& e) {
    l.status = Law::Status::error;
    l.reason = e.what();
  } catch (const NumericalError& e) {
    l.status = Law::Status::error;
    l.reason = e.what();
  }
  return l;
}

/// A fit forced through the origin is also fitted with a free intercept (same points, same errors):
/// the intercept, its error, z = intercept / stderr and `differs` when |z| > 2 (docs/calibration-output.md).
json free_intercept(const std::string& law, const std::string& param, const Points& p) {
  try {
    const FitResult f = fit_line(law + " with a free intercept", param, "intercept", p.x, p.y, p.sigma, {}, p.shared);
    const Estimate& b = f["intercept"];
    const double z = std::isfinite(b.se) && b.se > 0.0 ? b.value / b.se : NAN;
    return {{"slope", {{"value", number(f[param].value)}, {"stderr", number(f[param].se)}}},
            {"intercept", {{"value", number(b.value)}, {"stderr", number(b.se)}}},
            {"z", number(z)},
            {"differs", std::isfinite(z) && std::abs(z) > 2.0},
            {"residual", residual_json(f)}};
  } catch (const InputError& e) {
    return {{"status", "error"}, {"reason", e.what()}};
  } catch (const NumericalError& e) {
    return {{"status", "error"}, {"reason", e.what()}};
  }
}

Law proportional(const std::string& law, const std::string& relation, const std::string& param, const Points& pts) {
  Law l = attempt(law, relation, pts, [&](const Points& p) {
    return fit_proportional(law + " " + relation, param, p.x, p.y, p.sigma, p.shared);
  });
  if (l.fitted()) l.extra["free_intercept"] = free_intercept(law, param, pts);
  return l;
}

Law line(const std::string& law, const std::string& relation, const std::string& slope, const std::string& icpt,
         const Points& pts) {
  return attempt(law, relation, pts, [&](const Points& p) {
    return fit_line(law + " " + relation, slope, icpt, p.x, p.y, p.sigma, {}, p.shared);
  });
}

/// The inverse-variance weighted mean of v over the runs the filter admits (errors s).
Law weighted(const std::string& law, const std::string& what, const std::vector<const RunSummary*>& rs,
             const std::function<double(const RunSummary&)>& v, const std::function<double(const RunSummary&)>& s,
             const LawFilter& filter = {}) {
  Law l;
  l.law = law;
  l.kind = Law::Kind::mean;
  for (const auto* r : rs) l.pts.offer(filter, *r, 0.0, v(*r), s(*r));
  try {
    l.mean = weighted_mean(what, l.pts.y, l.pts.sigma);
    l.status = Law::Status::fitted;
    l.value = l.mean.value;
    l.se = l.mean.se;
  } catch (const InputError& e) {
    l.status = Law::Status::error;
    l.reason = e.what();
  }
  return l;
}

/// Plain mean over runs with the standard error of the mean (NaN for one run): the bulk solid
/// fraction, and the study's one P_avg* of E16/E17 (the mean of a family's band pressures).
struct SampleMean {
  double value = NAN, se = NAN;
  std::size_t n = 0;
};

template <class Runs, class Value>
SampleMean sample_mean(const Runs& runs, Value value) {
  SampleMean m;
  m.n = runs.size();
  if (runs.empty()) return m;
  double s = 0.0, s2 = 0.0;
  for (const auto& r : runs) s += value(r);
  m.value = s / static_cast<double>(m.n);
  for (const auto& r : runs) s2 += (value(r) - m.value) * (value(r) - m.value);
  if (m.n > 1) m.se = std::sqrt(s2 / static_cast<double>(m.n - 1) / static_cast<double>(m.n));
  return m;
}

/// One variant of E17: its c_eq*, its c_eq0* per surface tension, its points.
struct E17Variant {
  P_avg which;
  std::function<double(const RunSummary&)> c_eq;
  std::map<std::string, Law> ceq0;
  Points pts;
};

/// E13 with one t for every bridge volume (the reference study's form: t is the torque at gamma* = 0,
/// one number): T_z* = l(V_b) gamma* + t, fitted jointly with a column of l per V_b and the dry runs
/// in t alone. A dry run is admitted when the filter admits it as one of the fitted volumes.
json e13_shared_t(const std::map<std::string, std::vector<const RunSummary*>>& by_sc,
                  const std::vector<const RunSummary*>& dry, const LawFilter& f) {
  constexpr std::size_t kDry = static_cast<std::size_t>(-1);
  Points pts;
  std::vector<std::string> names;
  std::vector<double> vbs;
  std::vector<std::size_t> group_of;  // column of l of each point (kDry: t alone)
  for (const auto& [s, rs] : by_sc) {
    const std::size_t before = pts.x.size();
    for (const auto* r : rs)
      if (pts.offer(f, *r, r->gamma_star, r->torque, r->torque_se)) group_of.push_back(names.size());
    if (pts.x.size() == before) continue;
    names.push_back(fmt::format("l(V_b={:g} nl)", rs.front()->vb_nl));
    vbs.push_back(rs.front()->vb_nl);
  }
  for (const auto* r : dry) {
    std::string why = "no volume of E13 is fitted";
    for (double vb : vbs)
      if ((why = f.refuses(r->family, r->gamma, vb)).empty()) break;
    if (!why.empty()) {
      pts.left_out.push_back({{"run", r->source}, {"reason", why}});
      continue;
    }
    pts.add(0.0, r->torque, r->torque_se, r->source);
    group_of.push_back(kDry);
  }
  names.push_back("t");
  const std::size_t p = names.size();
  std::vector<double> X(pts.x.size() * p, 0.0), vb_of;
  for (std::size_t i = 0; i < pts.x.size(); ++i) {
    if (group_of[i] != kDry) X[i * p + group_of[i]] = pts.x[i];
    X[i * p + p - 1] = 1.0;
    vb_of.push_back(group_of[i] == kDry ? 0.0 : vbs[group_of[i]]);
  }
  json j = attempt("E13", "T_z* = l(V_b) gamma* + t, one t for every V_b", pts, [&](const Points& q) {
    return fit_linear("E13 with one t", names, X, q.y, q.sigma);
  });
  j["vb_nl"] = vbs;
  if (j.contains("data")) j["data"]["vb_nl"] = vb_of;
  return j;
}

/// The laws of one adhesive family (liquid, linear, linear:<kind>), in four steps that share the
/// family's runs grouped by surface tension and by bridge volume, its c0* per surface tension and
/// its two E17 variants: per surface tension (c0*, E10, c = qE + r), per bridge volume (E11, E13),
/// c0/gamma* across surface tensions, and the laws over all surface tensions (E12, E18, E17, the
/// energy scaling). Each step adds its laws to `fam`.
struct FamilyLaws {
  const std::string& family;
  const std::vector<const RunSummary*>& runs;
  const std::vector<const RunSummary*>& dry;
  double mu_macro;
  const LawsOptions& opt;
  const Selection& sel = opt.selection;
  const bool box = !runs.empty() && runs.front()->box;  ///< shear-box points: no torque, no E13, E16, E17
  std::map<std::string, std::vector<const RunSummary*>> by_gamma, by_sc;
  std::map<std::string, double> gamma_star_of;
  std::map<std::string, Law> c0;
  std::vector<std::string> missing_c0;
  // E16 with the run's own M (its bed height) and the macroscopic mu. E17 in two variants: one
  // P_avg* for every run of the family (the study's definition, the mean of the runs' band
  // pressures) and each run's own P_avg*. With one P_avg, c_eq - c_eq0 is (T - T0) / M whatever mu;
  // with the run's own, the scatter of P_avg between runs enters times mu.
  SampleMean one_p = sample_mean(runs, [](const RunSummary* r) { return r->p_avg; });
  std::function<double(const RunSummary&)> c_eq_se = [](const RunSummary& r) { return r.torque_se / r.M_star; };
  std::array<E17Variant, 2> e17{
      E17Variant{P_avg::one, [this](const RunSummary& r) { return equivalent_cohesion(r.torque, r.M_star, mu_macro, one_p.value); }, {}, {}},
      E17Variant{P_avg::per_run, [this](const RunSummary& r) { return equivalent_cohesion(r.torque, r.M_star, mu_macro, r.p_avg); }, {}, {}}};
  json fam;

  FamilyLaws(const std::string& f, const std::vector<const RunSummary*>& rs, const std::vector<const RunSummary*>& d,
             double mu, const LawsOptions& o)
      : family(f), runs(rs), dry(d), mu_macro(mu), opt(o) {
    for (const auto* r : runs) {
      by_gamma[key(r->gamma)].push_back(r);
      gamma_star_of[key(r->gamma)] = r->gamma_star;
      by_sc[key(r->sc_star)].push_back(r);
    }
    fam["mu"] = weighted("E8", family + " mu", runs, [](const RunSummary& r) { return r.mu; },
                         [](const RunSummary& r) { return r.mu_se; });
  }
  FamilyLaws(const FamilyLaws&) = delete;  // the E17 variants capture this
  FamilyLaws& operator=(const FamilyLaws&) = delete;

  /// c0* per gamma: runs with S_c = 0 (V_b = 0 or k_c = inf): bridge only while touching; c_eq0*
  /// likewise from the torque (E16 with the macroscopic mu). E10 (docs/physics.md): c* - c0* =
  /// a S_c*, and the adhesive energy's c* = q E* + r, per surface tension.
  void per_surface_tension(json& c_vs_e) {
    json c0_json = json::object(), e10 = json::object();
    for (const auto& [g, rs] : by_gamma) {
      std::vector<const RunSummary*> zero, wet;
      for (const auto* r : rs) (r->sc_star == 0.0 ? zero : wet).push_back(r);
      const std::string gl = "gamma=" + g;
      if (zero.empty()) {
        c0[g] = not_fitted("c0", fmt::format("no V_b = 0 (S_c = 0) run for gamma = {} N/m ({}): c0* needs one", g, family));
        for (auto& v : e17) v.ceq0[g] = c0[g];
        missing_c0.push_back(c0[g].reason);
      } else {
        c0[g] = weighted("c0", "c0*", zero, [](const RunSummary& r) { return r.c; },
                         [](const RunSummary& r) { return r.c_se; }, sel["c0"]);
        for (auto& v : e17)
          v.ceq0[g] = box ? not_defined("c_eq0") : weighted("c_eq0", "c_eq0*", zero, v.c_eq, c_eq_se, sel["c0"]);
      }
      json c0g = c0[g];
      c0g["gamma_N_m"] = rs.front()->gamma;
      c0g["gamma_star"] = rs.front()->gamma_star;
      c0_json[gl] = c0g;
      if (!c0[g].fitted()) {
        e10[gl] = not_fitted("E10", c0[g].reason);
      } else {
        Points pts;
        pts.shared.push_back({{}, c0[g].se});
        for (const auto* r : wet)
          if (pts.offer(sel["E10"], *r, r->sc_star, r->c - c0[g].value, r->c_se)) pts.shared[0].sensitivity.back() = -1.0;
        e10[gl] = proportional("E10", "c* - c0* = a S_c*", "a", pts);
      }
      Points pe;
      for (const auto* r : rs) pe.offer(sel["energy"], *r, r->energy_star, r->c, r->c_se);
      c_vs_e[gl] = line("energy", "c* = q E* + r", "q", "r", pe);
    }
    fam["c0"] = c0_json;
    fam["E10"] = e10;
  }

  /// E11: ln c* = alpha ln gamma* + k at fixed V_b (fixed S_c*), i.e. c* = b gamma*^alpha, b = exp(k);
  /// fitted as the power law in c* (see fit_power_law). E13: T_z* = l gamma* + t per bridge volume,
  /// with the dry run as its gamma* = 0 point (t is then the measured dry torque), and with one t.
  void per_bridge_volume() {
    json e11 = json::object(), e13 = json::object();
    for (const auto& [s, rs] : by_sc) {
      const std::string sl = "S_c_star=" + s;
      Points pl, pt;
      if (!box)
        for (const auto* r : dry) pt.offer_as(sel["E13"], *r, rs.front()->vb_nl, 0.0, r->torque, r->torque_se);
      for (const auto* r : rs) {
        pl.offer(sel["E11"], *r, r->gamma_star, r->c, r->c_se);
        if (!box) pt.offer(sel["E13"], *r, r->gamma_star, r->torque, r->torque_se);
      }
      const json where = {{"vb_nl", rs.front()->vb_nl}, {"S_c_star", rs.front()->sc_star}};
      Law l11 = attempt("E11", "ln c* = alpha ln gamma* + k (c* = b gamma*^alpha, b = exp(k))", pl, [](const Points& q) {
        return fit_power_law("E11 c* = b gamma*^alpha", q.x, q.y, q.sigma);
      });
      l11.extra = where;
      e11[sl] = l11;
      Law l13 = box ? not_defined("E13") : line("E13", "T_z* = l gamma* + t", "l", "t", pt);
      l13.extra = where;
      e13[sl] = l13;
    }
    fam["E11"] = e11;
    fam["E13"] = e13;
    fam["E13_shared_t"] = box ? json(not_defined("E13")) : e13_shared_t(by_sc, dry, sel["E13"]);
  }

  /// c0*/gamma*: line through the origin of c0* against gamma*.
  void c0_over_gamma() {
    Points p;
    std::string reason;
    for (const auto& [g, l] : c0)
      if (l.fitted()) p.add(gamma_star_of[g], l.value, l.se, fmt::format("c0 at gamma = {} N/m", g));
      else reason = l.reason;
    Law j = p.x.empty() ? not_fitted("c0_over_gamma", reason)
                        : proportional("c0_over_gamma", "c0* = (c0/gamma) gamma*", "c0_over_gamma", p);
    if (!reason.empty()) j.extra["warning"] = reason;
    fam["c0_over_gamma"] = j;
  }

  /// E12 / E18 / E17 and the energy scaling: all surface tensions together, each c0* (c_eq0*) a
  /// shared error of its surface tension's points.
  void across_surface_tensions(json& energy) {
    Points p12, p18, pline, ppow;
    for (const auto& [g, rs] : by_gamma) {
      if (!c0[g].fitted()) continue;
      const double c0v = c0[g].value, c0s = c0[g].se;
      for (Points* q : {&p12, &p18, &ppow}) q->shared.push_back({std::vector<double>(q->x.size(), 0.0), c0s});
      for (auto& v : e17) v.pts.shared.push_back({std::vector<double>(v.pts.x.size(), 0.0), v.ceq0[g].se});
      for (const auto* r : rs) {
        const double gs = r->gamma_star;
        pline.offer(sel["energy"], *r, r->energy_star / gs, r->c / gs, r->c_se / gs);
        if (r->sc_star == 0.0) continue;
        // E12: (c* - c0*) / gamma* = p S_c*; E18 (g S_c* + h) on its own selection.
        if (p12.offer(sel["E12"], *r, r->sc_star, (r->c - c0v) / gs, r->c_se / gs))
          p12.shared.back().sensitivity.back() = -1.0 / gs;
        if (p18.offer(sel["E18"], *r, r->sc_star, (r->c - c0v) / gs, r->c_se / gs))
          p18.shared.back().sensitivity.back() = -1.0 / gs;
        // E17: (c_eq* - c_eq0*) / gamma* = e S_c*
        for (auto& v : e17)
          if (!box && v.ceq0[g].fitted() &&
              v.pts.offer(sel["E17"], *r, r->sc_star, (v.c_eq(*r) - v.ceq0[g].value) / gs, c_eq_se(*r) / gs))
            v.pts.shared.back().sensitivity.back() = -1.0 / gs;
        if (r->energy_star > 0.0 && ppow.offer(sel["energy"], *r, r->energy_star / gs, (r->c - c0v) / gs, r->c_se / gs))
          ppow.shared.back().sensitivity.back() = -1.0 / gs;
      }
    }
    const std::string no_c0 = missing_c0.empty() ? "no run with S_c > 0 and a c0*" : missing_c0.front();
    fam["E12"] = p12.x.empty() ? not_fitted("E12", no_c0) : proportional("E12", "(c* - c0*) / gamma* = p S_c*", "p", p12);
    fam["E18"] = p18.x.empty() ? not_fitted("E18", no_c0) : line("E18", "(c* - c0*) / gamma* = g S_c* + h", "g", "h", p18);
    // The variant the options choose is "E17"; the other is reported beside it.
    for (const auto& v : e17) {
      Law j = box ? not_defined("E17")
              : v.pts.x.empty() ? not_fitted("E17", no_c0)
                                : proportional("E17", "(c_eq* - c_eq0*) / gamma* = e S_c*", "e", v.pts);
      if (!box)
        j.extra["P_avg"] = v.which == P_avg::one
                             ? json{{"value", number(one_p.value)}, {"stderr", number(one_p.se)}, {"n_points", one_p.n},
                                    {"definition", "one P_avg* for every run: the mean over the family's runs of the "
                                                   "band's mean pressure"}}
                             : json{{"definition", "each run's own P_avg* (E16)"}};
      fam[v.which == opt.e17_p_avg ? "E17" : (v.which == P_avg::one ? "E17_one_P_avg" : "E17_per_run_P_avg")] = j;
    }
    energy["scaling_line"] = line("energy", "c*/gamma* = u (E*/gamma*) + v", "u", "v", pline);
    energy["scaling_power"] =
        ppow.x.empty() ? not_fitted("energy", "no run with E* > 0")
                       : attempt("energy", "(c* - c0*)/gamma* = A (E*/gamma*)^beta, A = exp(lnA)", ppow, [](const Points& q) {
                           return fit_power_law("energy scaling (c* - c0*)/gamma* = A (E*/gamma*)^beta", q.x, q.y,
                                                q.sigma, {"beta", "lnA", "A"}, q.shared);
                         });
  }
};

json family_laws(const std::string& family, const std::vector<const RunSummary*>& runs,
                 const std::vector<const RunSummary*>& dry, double mu_macro, const LawsOptions& opt,
                 std::vector<std::string>& missing_c0) {
  FamilyLaws f(family, runs, dry, mu_macro, opt);
  json energy;
  energy["c_vs_E"] = json::object();
  f.per_surface_tension(energy["c_vs_E"]);
  f.per_bridge_volume();
  f.c0_over_gamma();
  f.across_surface_tensions(energy);
  f.fam["energy"] = energy;
  missing_c0 = f.missing_c0;
  return f.fam;
}

}  // namespace

bool nearly_equal(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); }

std::pair<double, double> RunSummary::c_star_at_mu(double mu0) const {
  if (!(cov_mu_mu > 0.0) || !std::isfinite(cov_mu_c) || !std::isfinite(mu0)) return {NAN, NAN};
  const double p_w = -cov_mu_c / cov_mu_mu;  // the band points' weighted mean P*
  const double var = cov_c_c - cov_mu_c * cov_mu_c / cov_mu_mu;
  return {c + (mu - mu0) * p_w, var > 0.0 ? std::sqrt(var) : NAN};
}

CohesionBasis parse_basis(const std::string& text) {
  if (text == "yield") return CohesionBasis::yield;
  if (text == "torque") return CohesionBasis::torque;
  throw InputError(fmt::format("--basis {}: expected yield (E8's c*) or torque (c_T*, E52)", text));
}

P_avg parse_p_avg(const std::string& text) {
  if (text == "one") return P_avg::one;
  if (text == "per-run") return P_avg::per_run;
  throw InputError(fmt::format("--e17-p-avg {}: expected one (one P_avg* for every run) or per-run", text));
}

TorqueMu parse_torque_mu(const std::string& text) {
  if (text == "dry") return TorqueMu::dry;
  if (text == "macro") return TorqueMu::macro;
  throw InputError(fmt::format("--torque-mu {}: expected dry (mu_T of the dry runs' torque, E58) or macro (E8's "
                               "macroscopic mu)", text));
}

const char* basis_name(CohesionBasis b) { return b == CohesionBasis::yield ? "yield" : "torque"; }

RunSummary summary_from_json(const json& doc, const std::string& source, CohesionBasis basis) {
  const std::string schema = doc.value("schema", "");
  const bool box = schema == "wetshear-calibrate/box/1";
  if (!box && schema != "wetshear-calibrate/run/1")
    throw InputError(fmt::format("{}: not a per-run result (schema '{}', expected wetshear-calibrate/run/1, or "
                                 "wetshear-calibrate/box/1 of `wetshear-calibrate box`)", source, schema));
  if (box && basis == CohesionBasis::torque)
    throw InputError(fmt::format("{}: a shear-box document (wetshear-calibrate/box/1) has no torque: the torque basis "
                                 "(c_T*, E52) is not defined for box runs; fit them on --basis yield", source));
  RunSummary r;
  r.source = source;
  r.box = box;
  r.family = doc.at("model").value("family", "");
  if (r.family.empty())  // the laws are fitted per family; LAWS.h5 names a group after it
    throw InputError(fmt::format("{}: /model/family is missing or empty (expected dry, liquid or linear/...)", source));
  const auto G = [&](const std::string& p) { return get(doc, source, p); };
  r.gamma = G("/model/gamma_N_m");
  r.gamma_star = G("/model/gamma_star");
  r.sc_star = G("/model/S_c_star");
  r.vb_nl = G("/model/vb_nl");
  r.energy_star = G("/model/energy_star");
  r.f_max = G("/model/f_max_N");
  r.scales.d_p = G("/scales/d_p_m");
  r.scales.rho = G("/scales/rho_kg_m3");
  r.scales.g = G("/scales/g_m_s2");
  r.mu = G("/yield/mu/value");
  r.mu_se = G("/yield/mu/stderr");
  if (basis == CohesionBasis::yield) {
    r.c = G("/yield/c_star/value");
    r.c_se = G("/yield/c_star/stderr");
  } else {
    if (!doc.contains("torque_cohesion"))
      throw InputError(fmt::format("{}: no torque_cohesion section: the torque basis needs `wetshear-continuum invert` "
                                   "output (RUN.ct.json)", source));
    r.torque_basis = true;
    if (doc["torque_cohesion"].value("status", "") == "no band solution") {
      // E52 not defined (wetshear-continuum invert says why): every law leaves the run out.
      r.c = r.c_se = r.c_dmu = r.c_se_torque = NAN;
      r.c_undefined = doc["torque_cohesion"].value("warning", "c_T is not defined for this run (no band solution)");
    } else {
      r.c = G("/torque_cohesion/c_T_star/value");  // E52
      r.c_se = G("/torque_cohesion/c_T_star/stderr");
      r.c_dmu = G("/torque_cohesion/sensitivity/dc_dmu_Pa") / G("/scales/stress_Pa");
      r.c_se_torque = G("/torque_cohesion/c_T_star/stderr_from_torque");
    }
  }
  if (doc.contains(json::json_pointer("/yield/covariance/mu_mu"))) {
    const auto N = [&](const char* p) {
      const json& v = doc.at(json::json_pointer(p));
      return v.is_number() ? v.get<double>() : NAN;
    };
    r.cov_mu_mu = N("/yield/covariance/mu_mu");
    r.cov_mu_c = N("/yield/covariance/mu_c_star");
    r.cov_c_c = N("/yield/covariance/c_star_c_star");
  }
  r.solid_fraction = G("/solid_fraction/value");
  if (box) {  // no torque, no band, no cell (docs/shear-box.md): the laws of those are not defined
    r.torque = r.torque_se = r.p_avg = r.M_star = r.H_bed = NAN;
    return r;
  }
  r.torque = G("/torque/mean_star");
  r.torque_se = G("/torque/stderr_star");
  r.p_avg = G("/band/P_avg_star");
  r.geometry = {G("/geometry/R_o_m"), G("/geometry/R_i_m"), G("/geometry/R_s_m"), G("/geometry/H_m"),
                G("/geometry/Phi_rad")};
  r.H_bed = G("/geometry/H_bed_m");
  r.M_star = G("/geometry/M_star");
  return r;
}

namespace {

/// One geometry and one set of scales for every fit (InputError naming each run that differs).
void check_one_cell(const std::vector<RunSummary>& runs) {
  const RunSummary& r0 = runs.front();
  std::vector<std::string> errors;
  for (const auto& r : runs) {
    if (r.box != r0.box)  // one instrument per call: their laws are compared, never pooled
      errors.push_back(fmt::format("{} is a {} document and {} a {} one: the shear box and the ring are fitted in "
                                   "separate `laws` calls (their laws are compared, not pooled)", r.source,
                                   r.box ? "shear-box" : "ring", r0.source, r0.box ? "shear-box" : "ring"));
    const auto& a = r0.geometry;
    const auto& b = r.geometry;
    const bool same_cell = nearly_equal(a.R_o, b.R_o) && nearly_equal(a.R_i, b.R_i) && nearly_equal(a.R_s, b.R_s) &&
                           nearly_equal(a.H, b.H) && nearly_equal(a.Phi, b.Phi);
    if (!r.box && !r0.box && !same_cell)  // a box has no cell
      errors.push_back(fmt::format(
          "{}: different geometry from {} (R_o, R_i, R_s, H, Phi = {:g}, {:g}, {:g}, {:g}, {:g} vs {:g}, {:g}, {:g}, "
          "{:g}, {:g}); runs with different geometry cannot be fitted together",
          r.source, r0.source, b.R_o, b.R_i, b.R_s, b.H, b.Phi, a.R_o, a.R_i, a.R_s, a.H, a.Phi));
    if (!nearly_equal(r.scales.d_p, r0.scales.d_p) || !nearly_equal(r.scales.rho, r0.scales.rho) || !nearly_equal(r.scales.g, r0.scales.g))
      errors.push_back(fmt::format("{}: different d_p, rho or g from {}; their scaled (*) values are not comparable",
                                   r.source, r0.source));
  }
  if (!errors.empty()) throw InputError(errors);
}

/// The cell of the laws: E15 at the mean bed height of the runs (each run's own M enters its E16;
/// the nominal H must agree, the settled bed heights of different packings may differ).
json cell_json(const std::vector<RunSummary>& runs) {
  const Scales& sc = runs.front().scales;
  const auto& g = runs.front().geometry;
  double H_bed = 0.0;
  for (const auto& r : runs) H_bed += r.H_bed / static_cast<double>(runs.size());
  const double M = geometry_factor(g.at_height(H_bed)).M;
  const double M_star = M / (sc.d_p * sc.d_p * sc.d_p);
  return {{"R_o_m", g.R_o},   {"R_i_m", g.R_i},   {"R_s_m", g.R_s}, {"H_m", g.H},
          {"H_bed_m", H_bed}, {"Phi_rad", g.Phi}, {"M_m3", M},      {"M_star", M_star},
          {"M_definition", "E15 at H_bed, the mean settled bed height of the runs"}};
}

/// The document's head: schema, version, the instrument, inputs, scales, the cell (none for the
/// shear box, and the laws it cannot define), the selection and the cohesion basis.
json document_head(const std::vector<RunSummary>& runs, const LawsOptions& opt) {
  const Scales& sc = runs.front().scales;
  const bool box = runs.front().box;
  json doc;
  doc["schema"] = "wetshear-calibrate/laws/1";
  doc["version"] = cli::version_string("wetshear-calibrate");
  doc["instrument"] = box ? "shear-box" : "split-bottom";
  std::vector<std::string> sources;
  for (const auto& r : runs) sources.push_back(r.source);
  doc["inputs"] = sources;
  doc["scales"] = scales_json(sc);
  if (box) {
    doc["geometry"] = {{"status", "not defined"}, {"reason", "shear-box runs: a periodic box, no cell (no E15)"}};
    doc["not_defined"] = {
        {"laws", {"E13", "E13_shared_t", "E14", "E16", "E17", "the torque basis (E52, E58)"}},
        {"reason", kNeedsTheRing}};
  } else {
    doc["geometry"] = cell_json(runs);
  }
  doc["selection"] = opt.selection.to_json();
  doc["cohesion_basis"] = {
      {"basis", basis_name(opt.basis)},
      {"definition", opt.basis == CohesionBasis::yield
                         ? "c*: the intercept of E8 fitted to the band's (P*, tau*) points"
                         : "c_T*: the cohesion at which the band model's net torque equals the measured one (E52), "
                           "moved to the reference mu (reference_mu) to first order, with the torque's error"},
      {"laws", "c0, E10, E11, E12, E18, c0_over_gamma, energy (and the contract's cohesion); E13 uses T_z*, E17 c_eq* "
               "(E16), whatever the basis"}};
  // Bulk solid fraction: plain mean over runs, standard error of the mean.
  const SampleMean phi = sample_mean(runs, [](const RunSummary& r) { return r.solid_fraction; });
  doc["density"] = {
      {"solid_fraction", {{"value", phi.value}, {"stderr", number(phi.se)}, {"n_points", runs.size()}, {"runs", sources},
                          {"method", box ? "mean over the box points of their steady solid fraction (each the mean over "
                                           "its pressures)"
                                         : "mean over runs of the bulk solid fraction"}}},
      {"density_kg_m3", {{"value", phi.value * sc.rho}, {"stderr", number(phi.se * sc.rho)}}}};
  return doc;
}

/// The contract's mu: the friction the basis's cohesions belong to. E8's on the yield basis; on the
/// torque basis the reference mu every c_T* is moved to (E58): mu_T of the dry runs by default (the
/// band model then gives the dry torque with c = 0, where E8's mu depends on the coarse-graining
/// width and misses it), E8's with --torque-mu macro or without a dry run.
struct ReferenceMu {
  Law law;
  double value = NAN;
  std::string why;
};

ReferenceMu reference_mu(const std::vector<RunSummary>& runs, const Law& mu_e8, const LawsOptions& opt) {
  ReferenceMu ref{mu_e8, mu_e8.fitted() ? mu_e8.value : NAN,
                  opt.basis == CohesionBasis::yield   ? "yield basis: E8's macroscopic mu"
                  : opt.torque_mu == TorqueMu::macro ? "--torque-mu macro: E8's macroscopic mu"
                                                     : "no dry run (gamma = 0) among the runs: E8's macroscopic mu"};
  if (opt.basis != CohesionBasis::torque || opt.torque_mu != TorqueMu::dry) return ref;
  std::vector<const RunSummary*> dry_runs;
  for (const auto& r : runs)
    if (r.gamma == 0.0) dry_runs.push_back(&r);
  if (dry_runs.empty()) return ref;
  // E58: each dry run's c_T*(mu) = c_T* + dc_T*/dmu (mu - mu_run) vanishes at mu_T; its error
  // is the torque's alone (sigma_c_T from the torque / |dc_T*/dmu|). Replicas (different
  // packings) enter as runs of the weighted mean, whose Birge factor covers their scatter.
  Law mt = weighted("E58", "mu_T", dry_runs, [](const RunSummary& r) { return r.mu - r.c / r.c_dmu; },
                    [](const RunSummary& r) { return std::abs(r.c_se_torque / r.c_dmu); });
  mt.extra["definition"] = "mu_T: the friction at which the band model's net torque with c = 0 equals the dry "
                           "runs' measured one (E58; weighted mean over the dry runs)";
  if (!mt.fitted()) {
    ref.why = "mu_T of the dry runs could not be formed (" + mt.reason + "): E8's macroscopic mu";
    return ref;
  }
  return {mt, mt.value, "the default (--torque-mu dry): mu_T of the dry runs (E58)"};
}

/// Every run's (point's) mu, for the plots of mu against gamma* and V_b; on the yield basis also its
/// free c* and, for the estimator question (docs/calibration-output.md: E8's free (mu, c*) trade mu
/// against c* at nearly fixed torque), its intercept at the macroscopic mu.
json mu_by_run(const std::vector<RunSummary>& points, double mu_macro) {
  json rows = json::array();
  for (const auto& r : points) {
    json row = {{"run", r.source}, {"family", r.family}, {"gamma_N_m", r.gamma},  {"gamma_star", r.gamma_star},
                {"vb_nl", r.vb_nl},  {"mu", r.mu},         {"mu_stderr", r.mu_se}};
    if (!r.torque_basis) {
      const auto [c, se] = r.c_star_at_mu(mu_macro);
      row["c_star"] = number(r.c);
      row["c_star_stderr"] = number(r.c_se);
      row["c_star_at_mu_macro"] = {{"value", number(c)}, {"stderr", number(se)}};
    }
    rows.push_back(row);
  }
  return rows;
}

/// Torque basis (E52): each run's c_T* was found with its own mu, whose scatter between runs
/// (far above the yield fit's stated error) would swamp the torque's information. The laws
/// take every c_T* at the one reference mu instead (E58), to first order in the difference
/// (c_T*(mu_ref) = c_T* + dc_T*/dmu (mu_ref - mu)), with the torque's error alone; the
/// reference mu's own error is common to all points (it cancels in c - c0).
/// With replicas each run is moved with its own mu before the points are merged again, so
/// that the cohesion's spread is measured on the moved values.
void move_to_reference_mu(ReplicaMerge& merged, const std::vector<RunSummary>& runs, double mu_ref) {
  std::vector<RunSummary> each(runs);
  for (auto& r : each) {
    r.c += r.c_dmu * (mu_ref - r.mu);
    r.c_se = r.c_se_torque;
  }
  remerge_cohesion(merged, each);
}

/// The dry family: no adhesion, no cohesion laws; its mu, its cohesion (zero for a cohesionless bed
/// within its error, or the offset the report names) and, on the yield basis, E8's intercept with
/// the slope fixed at the macroscopic mu (the torque basis's c_T* is already at its reference mu).
json dry_family(const std::vector<const RunSummary*>& rs, double mu_macro, CohesionBasis basis) {
  return {{"mu", weighted("E8", "dry mu", rs, [](const RunSummary& r) { return r.mu; },
                          [](const RunSummary& r) { return r.mu_se; })},
          {"c_star", weighted("E8", "dry c*", rs, [](const RunSummary& r) { return r.c; },
                              [](const RunSummary& r) { return r.c_se; })},
          {"c_star_at_mu_macro",
           basis == CohesionBasis::torque
               ? json{{"status", "not applicable"},
                      {"reason", "the torque basis's c_T* is at its reference mu (cohesion_basis.reference_mu)"}}
               : json(weighted("E8", "dry c* at the macroscopic mu", rs,
                               [&](const RunSummary& r) { return r.c_star_at_mu(mu_macro).first; },
                               [&](const RunSummary& r) { return r.c_star_at_mu(mu_macro).second; }))},
          {"note", "dry model: no adhesion, the cohesion laws E10-E18 do not apply"}};
}

/// Contract with the continuum stage: c*(V_b, gamma) = gamma* (c0_over_gamma + p S_c*(V_b)).
json contract_cohesion(const json& families) {
  json cohesion;
  if (families.contains("liquid")) {
    cohesion["p"] = families["liquid"]["E12"];
    cohesion["c0_over_gamma"] = families["liquid"]["c0_over_gamma"];
  } else {
    cohesion["p"] = not_fitted("E12", "no liquid-bridge runs");
    cohesion["c0_over_gamma"] = not_fitted("c0_over_gamma", "no liquid-bridge runs");
  }
  cohesion["family"] = "liquid";
  cohesion["relation"] = "c*(V_b, gamma) = gamma* (c0_over_gamma + p S_c*(V_b))";
  return cohesion;
}

/// The laws the continuum stage needs, or InputError listing each that is missing.
void require_contract(const json& doc, const std::vector<std::string>& missing_liquid_c0) {
  std::vector<std::string> fail;
  const auto need = [&](const std::string& name, const json& j) {
    if (!is_fitted(j)) fail.push_back(fmt::format("{}: {}: {}", name, j.value("status", "?"), j.value("reason", "")));
  };
  need("mu", doc["mu"]);
  need("cohesion.p (E12)", doc["cohesion"]["p"]);
  need("cohesion.c0_over_gamma", doc["cohesion"]["c0_over_gamma"]);
  for (const auto& m : missing_liquid_c0) fail.push_back("cohesion (E12, c0*): " + m);
  if (!fail.empty()) {
    fail.push_back("(the continuum stage needs these; --allow-partial writes the document anyway)");
    throw InputError(fail);
  }
}

}  // namespace

json fit_laws(const std::vector<RunSummary>& runs, const LawsOptions& opt) {
  if (runs.empty()) throw InputError("laws: no runs given");
  check_one_cell(runs);
  json doc = document_head(runs, opt);

  // Replicas (E53, docs/physics.md §7.2): every parameter point once, the mean of its runs from
  // different packings, with the larger of fit error and measured spread.
  ReplicaMerge merged = merge_replicas(runs);
  std::vector<const RunSummary*> all;
  for (const auto& r : merged.points) all.push_back(&r);
  // Macroscopic friction: inverse-variance weighted mean of the per-run fits (E8) over the runs of
  // its selection (the study: 0.02 <= gamma <= 0.04 N/m, where mu is constant).
  const Law mu_e8 = weighted("E8", "mu", all, [](const RunSummary& r) { return r.mu; },
                             [](const RunSummary& r) { return r.mu_se; }, opt.selection["mu"]);
  const double mu_macro = mu_e8.fitted() ? mu_e8.value : NAN;
  const ReferenceMu ref = reference_mu(runs, mu_e8, opt);
  doc["mu_E8"] = mu_e8;
  doc["mu"] = ref.law;
  doc["cohesion_basis"]["reference_mu"] = {
      {"law", ref.law.law}, {"value", number(ref.value)}, {"why", ref.why}, {"mu_E8", number(mu_macro)}};
  doc["mu_by_run"] = mu_by_run(merged.points, mu_macro);
  if (opt.basis == CohesionBasis::torque && std::isfinite(ref.value)) move_to_reference_mu(merged, runs, ref.value);
  doc["replicas"] = replicas_json(merged, runs);

  std::map<std::string, std::vector<const RunSummary*>> fams;
  // §5.3: gamma = 0 is the plain dry model, whatever contact.model says.
  for (const auto& r : merged.points) fams[r.gamma == 0.0 ? std::string("dry") : r.family].push_back(&r);
  const std::vector<const RunSummary*> dry = fams.count("dry") ? fams.at("dry") : std::vector<const RunSummary*>{};
  json families = json::object();
  std::vector<std::string> missing_liquid_c0;
  for (const auto& [f, rs] : fams) {
    if (f == "dry") {
      families[f] = dry_family(rs, mu_macro, opt.basis);
      continue;
    }
    std::vector<std::string> missing;
    families[f] = family_laws(f, rs, dry, mu_macro, opt, missing);
    if (f == "liquid") missing_liquid_c0 = missing;
  }
  doc["families"] = families;
  doc["cohesion"] = contract_cohesion(families);
  if (!opt.allow_partial) require_contract(doc, missing_liquid_c0);
  return doc;
}

namespace {

// laws.h5 (issue 33): the run file's conventions. Every law group holds its estimates as
// attributes X with X_unit ("1": the * quantities are scaled, docs/physics.md §2) and X_stderr,
// its counts as integers, and its data x, y, sigma on the dimension scale `point` (the index of
// the point; attribute `runs` names each point's run(s), one line per point).
void write_h5_node(h5::Group& g, const json& j) {
  const auto real = [](const json& x) { return x.is_number() ? x.get<double>() : NAN; };  // null: NaN
  for (const auto& [k, v] : j.items()) {
    if (!v.is_object()) continue;
    if (v.value("status", "") == "fitted" && v.contains("data")) {
      h5::Group law = g.create_group(k);
      law.attr("law", v.value("law", "").c_str());
      if (v.contains("relation")) law.attr("relation", v["relation"].get<std::string>());
      law.attr("n_points", static_cast<long long>(v.value("n_points", 0)), "1");
      if (v.contains("parameters"))
        for (const auto& [pn, pv] : v["parameters"].items()) {
          law.attr(pn, real(pv["value"]), "1");
          law.attr(pn + "_stderr", real(pv["stderr"]), "1");
        }
      else {  // a weighted mean (E8's mu, c0*): its value and standard error
        law.attr("value", real(v["value"]), "1");
        law.attr("value_stderr", real(v.value("stderr", json())), "1");
      }
      if (v.contains("chi2_red") && v["chi2_red"].is_number()) law.attr("chi2_red", v["chi2_red"].get<double>(), "1");
      if (v.contains("residual"))
        for (const auto& [rn, rv] : v["residual"].items()) {
          if (rv.is_number_integer()) law.attr("residual_" + rn, rv.get<long long>(), "1");
          else if (rv.is_number()) law.attr("residual_" + rn, rv.get<double>(), "1");
        }
      std::size_t n = 0;
      for (const auto& [dn, dv] : v["data"].items()) {
        std::vector<double> a;
        for (const auto& e : dv) a.push_back(real(e));
        n = a.size();
        law.write(dn, a, "1", dn == "x" ? "abscissa of the law (its relation's right-hand variable), scaled"
                              : dn == "y" ? "ordinate of the law (its relation's left-hand side), scaled"
                                          : "standard error of y, the fit's weight 1/sigma^2");
      }
      std::vector<std::int64_t> idx(n);
      for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<std::int64_t>(i);
      law.write_int("point", idx, {n}, "index of the data point; the attribute runs names its run(s)");
      std::string runs;
      for (const auto& r : v.value("runs", json::array())) {
        if (!runs.empty()) runs += '\n';
        runs += r.get<std::string>();
      }
      law.attr("runs", runs);
      law.attach_scales({"point"});
    } else if (!v.contains("status")) {
      h5::Group sub = g.create_group(k);
      write_h5_node(sub, v);
    }
  }
}

}  // namespace

namespace {
// The units of laws.json's scales, for their X_unit attributes.
const std::map<std::string, std::string> kScaleUnits = {
    {"d_p_m", "m"},           {"f_g_N", "N"},     {"g_m_s2", "m/s^2"},
    {"rho_kg_m3", "kg/m^3"},  {"stress_Pa", "Pa"}, {"surface_tension_N_m", "N/m"},
    {"torque_N_m", "N m"}};

void fill_laws_h5(const json& laws, h5::Writer& w) {
  w.root().attr("schema", "wetshear-calibrate/laws/1");
  w.root().attr("version", laws.value("version", "").c_str());
  for (const auto& [k, v] : laws["scales"].items()) {
    const auto u = kScaleUnits.find(k);
    w.root().attr(k, v.get<double>(), u == kScaleUnits.end() ? "" : u->second);
  }
  json nodes{{"mu", laws["mu"]}, {"cohesion", laws["cohesion"]}, {"families", laws["families"]}};
  if (laws.contains("mu_E8")) nodes["mu_E8"] = laws["mu_E8"];
  write_h5_node(w.root(), nodes);
}
}  // namespace

namespace {
/// Replace every string of the document that names one of the paths (alone, or joined by " + ")
/// by its new name.
void relative_paths(json& j, const std::map<std::string, std::string>& rel) {
  if (j.is_object() || j.is_array()) {
    for (auto& v : j) relative_paths(v, rel);
  } else if (j.is_string()) {
    const std::string s = j.get<std::string>();
    std::string out;
    std::size_t start = 0;
    while (true) {
      const std::size_t plus = s.find(" + ", start);
      const std::string part = s.substr(start, plus == std::string::npos ? std::string::npos : plus - start);
      const auto it = rel.find(part);
      if (it == rel.end()) return;  // not (only) paths
      out += it->second;
      if (plus == std::string::npos) break;
      out += " + ";
      start = plus + 3;
    }
    j = out;
  }
}
}  // namespace

void write_laws_h5(const json& laws, const std::filesystem::path& path) {
  h5::Writer w(path);
  fill_laws_h5(laws, w);
  w.commit();
}

void run_laws(const std::vector<std::filesystem::path>& calib_files, const std::filesystem::path& out,
              const LawsOptions& opt) {
  std::vector<RunSummary> runs;
  for (const auto& f : calib_files) {
    const json doc = read_json(f, opt.inputs);
    try {
      runs.push_back(summary_from_json(doc, f.string(), opt.basis));
    } catch (const json::exception& e) {
      throw InputError(json_error_message(f, e));
    }
  }
  json doc = fit_laws(runs, opt);
  // Every path LAWS.json records (its inputs, the runs of each law, merged replicas "A + B", the
  // selection file) relative to LAWS.json's folder; the messages above name them as given.
  std::map<std::string, std::string> rel;
  for (const auto& f : calib_files) rel[f.string()] = path_in_document(f, out);
  if (std::filesystem::is_regular_file(opt.selection.source))  // a --select file, not a built-in selection's label
    rel[opt.selection.source] = path_in_document(opt.selection.source, out);
  relative_paths(doc, rel);
  std::filesystem::path h5 = out;
  h5.replace_extension(".h5");
  // LAWS.json and LAWS.h5 together or neither (common/files.hpp FileGroup).
  FileGroup group;
  group.add_text(out, json_text(doc));
  h5::Writer w(h5);
  fill_laws_h5(doc, w);
  w.stage();
  group.add_staged(w.temporary_path(), h5);
  group.commit();
}

}  // namespace ws::calib
