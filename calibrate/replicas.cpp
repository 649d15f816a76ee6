// SPDX-License-Identifier: GPL-3.0-or-later
#include "calibrate/replicas.hpp"

#include <cmath>
#include <functional>

#include "calibrate/json_io.hpp"

namespace ws::calib {

using nlohmann::json;

namespace {

bool same_point(const RunSummary& a, const RunSummary& b) {
  return a.family == b.family && nearly_equal(a.gamma, b.gamma) && nearly_equal(a.vb_nl, b.vb_nl) &&
         nearly_equal(a.f_max, b.f_max) && nearly_equal(a.sc_star, b.sc_star) &&
         nearly_equal(a.energy_star, b.energy_star);
}

double mean_of(const std::vector<RunSummary>& runs, const std::vector<std::size_t>& idx,
               const std::function<double(const RunSummary&)>& v) {
  double s = 0;
  for (auto i : idx) s += v(runs[i]);
  return s / static_cast<double>(idx.size());
}

/// E53: the pooled standard deviation of one quantity over every point with replicas
/// (sum of squared deviations from each point's mean over the summed degrees of freedom), over
/// the members `use` keeps (all; for the cohesion, those where it is defined).
double pooled_spread(const std::vector<RunSummary>& runs, const std::vector<std::vector<std::size_t>>& members,
                     const std::function<double(const RunSummary&)>& v) {
  double ss = 0;
  int dof = 0;
  for (const auto& idx : members) {
    if (idx.empty()) continue;
    const double mean = mean_of(runs, idx, v);
    for (auto i : idx) ss += (v(runs[i]) - mean) * (v(runs[i]) - mean);
    dof += static_cast<int>(idx.size()) - 1;
  }
  return dof > 0 ? std::sqrt(ss / dof) : NAN;
}

/// Each point's members whose cohesion is defined (the torque basis has none where the band
/// model has no solution: RunSummary::c_undefined).
std::vector<std::vector<std::size_t>> with_cohesion(const std::vector<RunSummary>& runs, const ReplicaMerge& m) {
  std::vector<std::vector<std::size_t>> out;
  for (const auto& idx : m.members) {
    out.emplace_back();
    for (auto i : idx)
      if (runs[i].c_undefined.empty()) out.back().push_back(i);
  }
  return out;
}

/// E53: the error of the mean of n replicas: max(rms fit error, single-run spread) / sqrt(n).
double point_error(const std::vector<RunSummary>& runs, const std::vector<std::size_t>& idx,
                   const std::function<double(const RunSummary&)>& se, double spread) {
  const double n = static_cast<double>(idx.size());
  const double rms = std::sqrt(mean_of(runs, idx, [&](const RunSummary& r) { return se(r) * se(r); }));
  return (std::isfinite(spread) ? std::max(rms, spread) : rms) / std::sqrt(n);
}

}  // namespace

ReplicaMerge merge_replicas(const std::vector<RunSummary>& runs) {
  ReplicaMerge m;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    std::size_t k = 0;
    while (k < m.points.size() && !same_point(m.points[k], runs[i])) ++k;
    if (k == m.points.size()) {
      m.points.push_back(runs[i]);
      m.members.emplace_back();
    }
    m.members[k].push_back(i);
  }
  for (const auto& idx : m.members) m.dof += static_cast<int>(idx.size()) - 1;
  m.spread_mu = pooled_spread(runs, m.members, [](const RunSummary& r) { return r.mu; });
  m.spread_torque = pooled_spread(runs, m.members, [](const RunSummary& r) { return r.torque; });
  for (std::size_t k = 0; k < m.points.size(); ++k) {
    const auto& idx = m.members[k];
    RunSummary& p = m.points[k];
    if (idx.size() > 1) {
      std::string src;
      for (auto i : idx) src += (src.empty() ? "" : " + ") + runs[i].source;
      p.source = src;
    }
    const auto avg = [&](double RunSummary::*f) {
      p.*f = mean_of(runs, idx, [f](const RunSummary& r) { return r.*f; });
    };
    for (auto f : {&RunSummary::mu, &RunSummary::torque, &RunSummary::p_avg, &RunSummary::solid_fraction,
                   &RunSummary::M_star, &RunSummary::cov_mu_mu, &RunSummary::cov_mu_c, &RunSummary::cov_c_c})
      avg(f);
    p.H_bed = mean_of(runs, idx, [](const RunSummary& r) { return r.H_bed; });
    p.mu_se = point_error(runs, idx, [](const RunSummary& r) { return r.mu_se; }, m.spread_mu);
    p.torque_se = point_error(runs, idx, [](const RunSummary& r) { return r.torque_se; }, m.spread_torque);
  }
  remerge_cohesion(m, runs);
  return m;
}

void remerge_cohesion(ReplicaMerge& m, const std::vector<RunSummary>& runs) {
  // Over the members with a defined cohesion; a point with none keeps NaN and the first member's
  // reason (every law leaves it out).
  const auto members = with_cohesion(runs, m);
  m.spread_c = pooled_spread(runs, members, [](const RunSummary& r) { return r.c; });
  for (std::size_t k = 0; k < m.points.size(); ++k) {
    const auto& idx = members[k];
    RunSummary& p = m.points[k];
    if (idx.empty()) {
      p.c = p.c_se = p.c_se_torque = p.c_dmu = NAN;
      p.c_undefined = runs[m.members[k].front()].c_undefined;
      continue;
    }
    p.c_undefined.clear();
    p.c = mean_of(runs, idx, [](const RunSummary& r) { return r.c; });
    p.c_dmu = mean_of(runs, idx, [](const RunSummary& r) { return r.c_dmu; });
    p.c_se = point_error(runs, idx, [](const RunSummary& r) { return r.c_se; }, m.spread_c);
    p.c_se_torque = point_error(runs, idx, [](const RunSummary& r) { return r.c_se_torque; }, m.spread_c);
  }
}

json replicas_json(const ReplicaMerge& m, const std::vector<RunSummary>& runs) {
  json pts = json::array();
  for (std::size_t k = 0; k < m.points.size(); ++k) {
    const auto& idx = m.members[k];
    if (idx.size() < 2) continue;
    json members = json::array();
    for (auto i : idx)
      members.push_back({{"run", runs[i].source}, {"mu", runs[i].mu}, {"mu_stderr", runs[i].mu_se},
                         {"c_star", runs[i].c}, {"c_stderr", runs[i].c_se}, {"torque_star", runs[i].torque},
                         {"torque_stderr", runs[i].torque_se}});
    const auto& p = m.points[k];
    pts.push_back({{"family", p.family}, {"gamma_N_m", p.gamma}, {"vb_nl", p.vb_nl}, {"n", idx.size()},
                   {"members", members},
                   {"mean", {{"mu", p.mu}, {"c_star", p.c}, {"torque_star", p.torque}}},
                   {"stderr", {{"mu", p.mu_se}, {"c_star", p.c_se}, {"torque_star", p.torque_se}}}});
  }
  return {{"rule", "E53: each parameter point once, the mean of its replicas; its error max(rms fit error, "
                   "pooled single-run spread) / sqrt(n), for mu, the cohesion of the basis and the torque; "
                   "points without replicas get max(fit error, spread)"},
          {"dof", m.dof},
          {"spread", {{"mu", number(m.spread_mu)}, {"c_star", number(m.spread_c)}, {"torque_star", number(m.spread_torque)}}},
          {"points", pts}};
}

}  // namespace ws::calib
