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

#include "calibrate/run_file.hpp"
#include "calibrate/selection.hpp"
#include "common/files.hpp"

namespace ws::calib {

/// What the laws need from one per-run document (all * quantities as in §2).
struct RunSummary {
  std::string source;  ///< the per-run JSON (or a label in tests)
  std::string family;  ///< dry, liquid, linear or linear:<equivalence>
  double gamma = 0, gamma_star = 0, sc_star = 0, vb_nl = 0, energy_star = 0, f_max = 0;
  double mu = 0, mu_se = 0, c = 0, c_se = 0;
  double torque = 0, torque_se = 0;  ///< steady-state T_z*
  double p_avg = 0;                  ///< P_avg* in the band
  double solid_fraction = 0;
  double M_star = 0;                 ///< E15 at this run's bed height, / d_p^3
  /// Torque basis only: dc_T*/dmu of the band model (E52) and c_T*'s error from the torque
  /// alone; the laws move every c_T* to the macroscopic mu with them (see fit_laws).
  double c_dmu = 0, c_se_torque = 0;
  /// E8's covariance (mu, c*) of the run's own fit, for E8's intercept at another fixed mu
  /// (c_star_at_mu); NaN where the per-run document has none.
  double cov_mu_mu = NAN, cov_mu_c = NAN, cov_c_c = NAN;
  /// E8 refitted with its slope fixed at mu0: c*(mu0) = c* + (mu - mu0) P_w*, with P_w* = -cov(mu, c*) /
  /// var(mu) the weighted mean P* of the band points (exact for the linear fit), and the conditional
  /// error sqrt(var(c*) - cov(mu, c*)^2 / var(mu)). Yield basis only (the torque basis moves c_T* itself).
  std::pair<double, double> c_star_at_mu(double mu0) const;
  bool torque_basis = false;
  RunGeometry geometry;
  Scales scales;
};

/// a and b equal to 1e-9 relative: runs of one geometry, scales or parameter point.
bool nearly_equal(double a, double b);

/// The cohesion the laws are fitted on: E8's intercept c* (`yield`) or the cohesion from the
/// torque through the band model, c_T* (`torque`, E52; the document needs the
/// torque_cohesion section of `wetshear-continuum invert`).
enum class CohesionBasis { yield, torque };
CohesionBasis parse_basis(const std::string& text);
const char* basis_name(CohesionBasis b);

/// Read the fields the laws use from a per-run document; InputError naming the file and key.
RunSummary summary_from_json(const nlohmann::json& doc, const std::string& source,
                             CohesionBasis basis = CohesionBasis::yield);

/// The band pressure in E16 for E17: one P_avg* for every run of a family (the reference study's;
/// the default) or each run's own.
enum class P_avg { one, per_run };
P_avg parse_p_avg(const std::string& text);

struct LawsOptions {
  bool allow_partial = false;                       ///< do not fail when a contract law is not fitted
  Selection selection = Selection::study_defaults();  ///< which runs feed each law
  CohesionBasis basis = CohesionBasis::yield;         ///< recorded in LAWS.json (the summaries carry it)
  P_avg e17_p_avg = P_avg::one;                       ///< which E17 variant is "E17" (the other is beside it)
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
