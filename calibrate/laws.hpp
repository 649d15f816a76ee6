// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// `wetshear-calibrate laws`: the across-run laws of docs/physics.md §7.2 from per-run
// results, grouped by model family and surface tension.
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibrate/run_summary.hpp"
#include "calibrate/selection.hpp"
#include "common/files.hpp"

namespace ws::calib {

/// The band pressure in E16 for E17: one P_avg* for every run of a family (the reference study's;
/// the default) or each run's own.
enum class P_avg { one, per_run };

/// The reference friction of the torque basis (E58): every c_T* is moved to it and it is the
/// contract's mu. `dry`: mu_T, the friction at which the band model gives the dry runs' torque
/// with c = 0 (the default; E8's mu where the runs hold no dry run); `macro`: E8's macroscopic mu.
enum class TorqueMu { dry, macro };
TorqueMu parse_torque_mu(const std::string& text);
P_avg parse_p_avg(const std::string& text);

struct LawsOptions {
  bool allow_partial = false;                       ///< do not fail when a contract law is not fitted
  Selection selection = Selection::study_defaults();  ///< which runs feed each law
  CohesionBasis basis = CohesionBasis::yield;         ///< recorded in LAWS.json (the summaries carry it)
  P_avg e17_p_avg = P_avg::one;                       ///< which E17 variant is "E17" (the other is beside it)
  TorqueMu torque_mu = TorqueMu::dry;                 ///< the torque basis's reference friction (E58)
  JsonTrust inputs{"wetshear-calibrate"};              ///< run_laws(): --accept-edited-json
};

/// The LAWS.json document (schema "wetshear-calibrate/laws/1"). Throws InputError
/// for runs of different geometry or scales, and (unless allow_partial) when mu,
/// cohesion.p, cohesion.c0_over_gamma or density cannot be fitted.
nlohmann::json fit_laws(const std::vector<RunSummary>& runs, const LawsOptions& opt = {});

/// Write the arrays ("data" of every fitted law) and parameters into an HDF5 file.
void write_laws_h5(const nlohmann::json& laws, const std::filesystem::path& path);

/// Read the per-run files, fit, write LAWS.json and LAWS.h5 beside it.
void run_laws(const std::vector<std::filesystem::path>& calib_files, const std::filesystem::path& out,
              const LawsOptions& opt = {});

}  // namespace ws::calib
