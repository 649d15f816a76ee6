// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Replicas: runs of the same parameters from different packings (docs/physics.md §7.2). Their
// spread is the run-to-run error of a single run, which a fit's own standard error understates;
// the laws take each parameter point once, as the replicas' mean, and give every point the
// larger of its fit error and the measured spread (E53).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibrate/run_summary.hpp"

namespace ws::calib {

/// The runs grouped by parameter point (family, gamma, V_b, f_max): one merged RunSummary per
/// point (values: the replicas' mean; source: their sources joined with " + "), in the order
/// of each point's first run, plus the member indices of every point.
struct ReplicaMerge {
  std::vector<RunSummary> points;
  std::vector<std::vector<std::size_t>> members;
  /// E53's pooled single-run standard deviation per quantity (NaN: no point has replicas).
  double spread_mu = 0, spread_c = 0, spread_torque = 0;
  int dof = 0;  ///< sum over points of (replicas - 1): the pooled spread's degrees of freedom
};

/// Group and merge; with spreads, every point's error becomes max(fit error, spread) / sqrt(n)
/// (E53), for mu, the cohesion of the chosen basis and the torque.
ReplicaMerge merge_replicas(const std::vector<RunSummary>& runs);

/// Re-merge the cohesion only (after the torque basis moved each run's c_T*): c, c_se and the
/// cohesion spread of m from the runs' current c and c_se.
void remerge_cohesion(ReplicaMerge& m, const std::vector<RunSummary>& runs);

/// The "replicas" section of LAWS.json: the pooled spreads, their degrees of freedom, the
/// points with replicas (members, mean, per-quantity spread) and the rule applied.
nlohmann::json replicas_json(const ReplicaMerge& m, const std::vector<RunSummary>& runs);

}  // namespace ws::calib
