#include "calibrate/replicas.hpp"

#include <fmt/format.h>

#include <cmath>
#include <functional>

#include "calibrate/json_io.hpp"

namespace ws::calib {

using nlohmann::json;

namespace {

bool same(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); }

bool same_point(const RunSummary& a, const RunSummary& b) {
  return a.family == b.family && same(a.gamma, b.gamma) && same(a.vb_nl, b.vb_nl) && same(a.f_max, b.f_max) &&
         same(a.sc_star, b.sc_star) && same(a.energy_star, b.energy_star);
}

using Field = std::function<double&(RunSummary&)>;

double mean_of(const std::vector<RunSummary>& runs, const std::vector<std::size_t>& idx,
               const std::function<double(const RunSummary&)>& v) {
  double s = 0;
  for (auto i : idx) s += v(runs[i]);
  return s / static_cast<double>(idx.size());
}

/// E53: the pooled standard deviation of one quantity over every point with replicas
/// (sum of squared deviations from each point's mean over the summed degrees of freedom).
double pooled_spread(const std::vector<RunSummary>& runs, const std::vector<std::vector<std::size_t>>& members,
                     const std::function<double(const RunSummary&)>& v, int& dof) {
  double ss = 0;
  dof = 0;
  for (const auto& idx : members) {
    if (idx.size() < 2) continue;
    const double m = mean_of(runs, idx, v);
    for (auto i : idx) ss += (v(runs[i]) - m) * (v(runs[i]) - m);
    dof += static_cast<int>(idx.size()) - 1;
  }
  return dof > 0 ? std::sqrt(ss / dof) : NAN;
}

/// E53: the error of the mean of n replicas: max(rms fit error, single-run spread) / sqrt(n).
double point_error(const std::vector<RunSummary>& runs, const std::vector<std::size_t>& idx,
                   const std::function<double(const RunSummary&)>& se, double spread) {
  const double n = static_cast<double>(idx.size());
  const double rms = std::sqrt(mean_of(runs, idx, [&](const RunSummary& r) { return se(r) * se(r); }));
  return (std::isfinite(spread) ? std::max(rms, spread) : rms) / std::sqrt(n);
}

void set_cohesion(ReplicaMerge& m, const std::vector<RunSummary>& runs) {
  int dof = 0;
  m.spread_c = pooled_spread(runs, m.members, [](const RunSummary& r) { return r.c; }, dof);
  for (std::size_t k = 0; k < m.points.size(); ++k) {
    const auto& idx = m.members[k];
    m.points[k].c = mean_of(runs, idx, [](const RunSummary& r) { return r.c; });
    m.points[k].c_se = point_error(runs, idx, [](const RunSummary& r) { return r.c_se; }, m.spread_c);
    m.points[k].c_se_torque =
        point_error(runs, idx, [](const RunSummary& r) { return r.c_se_torque; }, m.spread_c);
  }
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
  m.spread_mu = pooled_spread(runs, m.members, [](const RunSummary& r) { return r.mu; }, m.dof);
  m.spread_torque = pooled_spread(runs, m.members, [](const RunSummary& r) { return r.torque; }, m.dof);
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
                   &RunSummary::M_star, &RunSummary::c_dmu})
      avg(f);
    p.geometry.H_bed = mean_of(runs, idx, [](const RunSummary& r) { return r.geometry.H_bed; });
    p.mu_se = point_error(runs, idx, [](const RunSummary& r) { return r.mu_se; }, m.spread_mu);
    p.torque_se = point_error(runs, idx, [](const RunSummary& r) { return r.torque_se; }, m.spread_torque);
  }
  set_cohesion(m, runs);
  return m;
}

void remerge_cohesion(ReplicaMerge& m, const std::vector<RunSummary>& runs) { set_cohesion(m, runs); }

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
