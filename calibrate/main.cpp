// SPDX-License-Identifier: GPL-3.0-or-later
// wetshear-calibrate: fits of the macroscopic laws (docs/physics.md §7).
//   run RUN.h5...            per-run analysis -> RUN.calib.json (or --out for one run)
//   laws RUNS.calib.json...  across-run laws -> LAWS.json and LAWS.h5
//   equivalence              linear-model stiffness equivalent to a liquid bridge (§5.4), CSV
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>

#include "calibrate/box_fit.hpp"
#include "calibrate/equivalence.hpp"
#include "calibrate/json_io.hpp"
#include "calibrate/laws.hpp"
#include "calibrate/run_analysis.hpp"
#include "common/cli.hpp"
#include "common/error.hpp"
#include "common/files.hpp"

namespace {

std::filesystem::path default_calib_path(const std::filesystem::path& run) {
  std::filesystem::path p = run;
  p.replace_extension(".calib.json");
  return p;
}

/// "1,2.5,14": bridge volumes in nl, each a finite number >= 0 (no empty items).
std::vector<double> parse_volumes(const std::string& text) {
  std::vector<double> v;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(x) || x < 0.0)
      throw ws::InputError(fmt::format("--vb-nl {}: item \"{}\" is not a volume; expected numbers >= 0 in nl, comma "
                                       "separated", text, item));
    v.push_back(x);
    if (comma == std::string::npos) return v;
    start = comma + 1;
  }
}

using Command = ws::cli::Subcommand<CLI::App>;

struct RunArgs {
  std::vector<std::string> files;
  std::string out, loss = "none", stress = "sqrt-j2";
  ws::calib::RunOptions options;
  double t_steady = -1.0;
};

/// run's options as RunOptions: every problem named at once.
ws::calib::RunOptions run_options(const RunArgs& a) {
  ws::calib::RunOptions ropt = a.options;
  ropt.loss = ws::calib::LossSpec::parse(a.loss);
  std::vector<std::string> errors;
  if (!(ropt.band_fraction > 0.0 && ropt.band_fraction <= 1.0))
    errors.push_back(fmt::format("--band-fraction {}: allowed (0, 1]", ropt.band_fraction));
  if (!std::isfinite(ropt.p_min)) errors.push_back(fmt::format("--p-min {}: must be a finite number", ropt.p_min));
  if (!(std::isfinite(ropt.wall_margin) && ropt.wall_margin >= 0.0))
    errors.push_back(fmt::format("--wall-margin {}: allowed a finite number >= 0 (d_p)", ropt.wall_margin));
  if (!std::isfinite(a.t_steady)) errors.push_back(fmt::format("--t-steady {}: must be a finite time in s", a.t_steady));
  if (!a.out.empty() && a.files.size() != 1)
    errors.push_back(fmt::format("--out names one file but {} run files were given", a.files.size()));
  if (!errors.empty()) throw ws::InputError(errors);
  if (a.stress == "sqrt-j2") ropt.stress = ws::calib::RunOptions::Stress::sqrt_j2;
  else if (a.stress == "shear") ropt.stress = ws::calib::RunOptions::Stress::shear;
  else errors.push_back(fmt::format("--stress {}: allowed sqrt-j2 or shear", a.stress));
  if (!errors.empty()) throw ws::InputError(errors);
  if (a.t_steady >= 0.0) ropt.t_steady = a.t_steady;
  return ropt;
}

int run_analyses(const RunArgs& a, const ws::cli::Verbosity& verb) {
  const ws::calib::RunOptions ropt = run_options(a);
  const auto out_of = [&](const std::string& f) {
    return a.out.empty() ? default_calib_path(f) : std::filesystem::path(a.out);
  };
  const std::vector<std::filesystem::path> inputs(a.files.begin(), a.files.end());
  std::vector<ws::OutputLock> locks;  // every output checked before the first analysis
  for (const auto& f : a.files) locks.emplace_back("--out", out_of(f), inputs);
  // All runs analysed and their documents staged first, then committed together: a damaged
  // run file or a full standard output leaves no new file.
  ws::FileGroup outputs;
  for (const auto& f : a.files) {
    auto doc = ws::calib::analyse_run(ws::calib::read_run(f), ropt);
    const std::filesystem::path out = out_of(f);
    doc["run_file"] = ws::path_in_document(f, out);  // relative to the document's folder
    outputs.add_text(out, ws::json_text(doc));
    if (!verb.quiet) std::cout << out.string() << '\n';
    if (verb.verbose)
      std::cerr << fmt::format("{}: mu = {:.4g} +- {:.2g}, c* = {:.4g} +- {:.2g}\n", f,
                               doc["yield"]["mu"].value("value", NAN), doc["yield"]["mu"].value("stderr", NAN),
                               doc["yield"]["c_star"].value("value", NAN), doc["yield"]["c_star"].value("stderr", NAN));
  }
  ws::check_stdout();
  outputs.commit();
  return 0;
}

Command run_command(CLI::App& app, const ws::cli::Verbosity& verb) {
  auto a = std::make_shared<RunArgs>();
  auto* run = app.add_subcommand("run", "analyse DEM run files: shear band, yield law (E8), torque, band shape");
  ws::calib::RunOptions& ropt = a->options;
  run->add_option("RUN.h5", a->files, "DEM run files (docs/run-file.md)")->required()->check(CLI::ExistingFile);
  run->add_option("--out", a->out, "output JSON (one run only; default RUN.calib.json beside each run file)");
  run->add_option("--band-fraction", ropt.band_fraction, "band: gammadot >= this fraction of the height's maximum")
      ->capture_default_str();
  run->add_option("--p-min", ropt.p_min, "yield fit (E8) uses band points with P* > this")->capture_default_str();
  run->add_option("--loss", a->loss, "yield-fit loss: none, huber[:SCALE], cauchy[:SCALE] (SCALE in units of tau*)")
      ->capture_default_str();
  run->add_option("--t-steady", a->t_steady, "start of the steady state for the torque [s] (default: fields t_start)");
  run->add_option("--stress", a->stress,
                  "tau of the yield fit: sqrt-j2 (sqrt(J2) of the deviatoric stress, docs/physics.md §6) or shear "
                  "(sqrt(sigma_rphi^2 + sigma_phiz^2), the components the split-bottom flow carries)")
      ->capture_default_str();
  run->add_option("--wall-margin", ropt.wall_margin, "bulk solid fraction: distance from walls, bottom and H [d_p]")
      ->capture_default_str();
  run->add_option("--bulk-fraction", ropt.bulk_fraction,
                  "band heights need a mean solid fraction >= this x the bulk's (excludes the wall layer and the "
                  "free surface)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  return {run, [a, &verb] { return run_analyses(*a, verb); }};
}

Command laws_command(CLI::App& app, const ws::cli::Verbosity& verb) {
  struct Args {
    std::vector<std::string> files;
    std::string out, select, basis = "yield", e17 = "one", torque_mu = "dry";
    ws::calib::LawsOptions options;
  };
  auto a = std::make_shared<Args>();
  auto* laws = app.add_subcommand("laws", "fit the across-run laws (E10-E18, energy scaling) to per-run results");
  laws->add_option("RUNS.calib.json", a->files, "per-run results of `wetshear-calibrate run`")
      ->required()
      ->check(CLI::ExistingFile);
  laws->add_option("--out", a->out, "output LAWS.json (arrays also in LAWS.h5 beside it)")->required();
  laws->add_option("--basis", a->basis,
                   "cohesion the laws are fitted on: yield (E8's c*) or torque (c_T* from `wetshear-continuum "
                   "invert`, E52; the inputs must then be RUN.ct.json)")
      ->capture_default_str();
  laws->add_option("--torque-mu", a->torque_mu,
                   "torque basis: the friction every c_T* is moved to and the contract's mu: dry (mu_T, at which "
                   "the band model gives the dry runs' torque with c = 0, E58; E8's mu without a dry run) or "
                   "macro (E8's macroscopic mu)")
      ->capture_default_str();
  laws->add_option("--e17-p-avg", a->e17,
                   "band pressure in E16 for E17: one (the mean over the family's runs, the study's) or per-run "
                   "(each run's own); the other variant is written beside it")
      ->capture_default_str();
  laws->add_option("--select", a->select,
                   "TOML file whose [laws] table says which runs feed each law (a sweep file; default: the "
                   "reference study's selection, docs/calibration-output.md)")
      ->check(CLI::ExistingFile);
  ws::cli::add_accept_edited_json_flag(*laws, a->options.inputs.accept_edited);
  laws->add_flag("--allow-partial", a->options.allow_partial,
                 "write the document even if a law the continuum stage needs (mu, cohesion.p, "
                 "cohesion.c0_over_gamma, density) could not be fitted");
  return {laws, [a, &verb] {
            ws::calib::LawsOptions& lopt = a->options;
            std::vector<std::filesystem::path> files(a->files.begin(), a->files.end());
            if (!a->select.empty()) lopt.selection = ws::calib::Selection::from_toml(a->select);
            lopt.basis = ws::calib::parse_basis(a->basis);
            lopt.e17_p_avg = ws::calib::parse_p_avg(a->e17);
            lopt.torque_mu = ws::calib::parse_torque_mu(a->torque_mu);
            std::filesystem::path laws_h5 = a->out;
            laws_h5.replace_extension(".h5");
            std::vector<std::filesystem::path> inputs = files;
            if (!a->select.empty()) inputs.emplace_back(a->select);
            ws::check_distinct_outputs({{"--out", a->out}, {"--out (its .h5)", laws_h5}});
            const ws::OutputLock lock_json("--out", a->out, inputs), lock_h5("--out (its .h5)", laws_h5, inputs);
            ws::calib::run_laws(files, a->out, lopt);
            if (verb.verbose) std::cerr << fmt::format("wrote {} from {} runs\n", a->out, files.size());
            return 0;
          }};
}

Command equivalence_command(CLI::App& app) {
  struct Args {
    double gamma = 0.0, diameter = 2.2e-3, density = 2000.0, theta_deg = 20.0;
    std::string vb_nl;
  };
  auto a = std::make_shared<Args>();
  auto* eq = app.add_subcommand("equivalence", "k_c of the linear model equivalent to a liquid bridge (§5.4), CSV");
  eq->add_option("--gamma", a->gamma, "surface tension [N/m]")->required();
  eq->add_option("--vb-nl", a->vb_nl, "bridge volumes [nl], comma separated")->required();
  eq->add_option("--diameter", a->diameter, "particle diameter d_p [m]")->capture_default_str();
  eq->add_option("--density", a->density, "particle density [kg/m^3]")->capture_default_str();
  eq->add_option("--theta-deg", a->theta_deg, "contact angle [deg]")->capture_default_str();
  return {eq, [a] {
            if (!(a->theta_deg >= 0.0 && a->theta_deg < 90.0))
              throw ws::InputError(fmt::format("--theta-deg {:g}: must be in [0, 90)", a->theta_deg));
            if (!(a->density > 0.0 && std::isfinite(a->density)))
              throw ws::InputError(fmt::format("--density {:g}: must be > 0 kg/m^3", a->density));
            if (!(a->gamma >= 0.0 && std::isfinite(a->gamma)))
              throw ws::InputError(fmt::format("--gamma {:g}: must be >= 0 N/m", a->gamma));
            if (!(a->diameter > 0.0 && std::isfinite(a->diameter)))
              throw ws::InputError(fmt::format("--diameter {:g}: must be > 0 m", a->diameter));
            const std::vector<double> vb_nl = parse_volumes(a->vb_nl);
            ws::Scales sc;
            sc.d_p = a->diameter;
            sc.rho = a->density;
            std::cout << ws::calib::equivalence_csv(a->gamma, a->theta_deg * std::numbers::pi / 180.0, vb_nl, sc);
            return 0;
          }};
}

Command box_command(CLI::App& app, const ws::cli::Verbosity& verb) {
  struct Args {
    std::vector<std::string> files;
    std::string out;
  };
  auto a = std::make_shared<Args>();
  auto* box = app.add_subcommand(
      "box", "fit the yield law (E8) to the steady (P*, tau*) of shear-box runs, one point per run (docs/shear-box.md)");
  box->add_option("RUN.h5", a->files, "shear-box run files, one per prescribed pressure")->required()->check(
      CLI::ExistingFile);
  box->add_option("--out", a->out, "output JSON (schema wetshear-calibrate/box/1: a point of `laws`)")->required();
  return {box, [a, &verb] {
            const ws::OutputLock lock("--out", a->out, {a->files.begin(), a->files.end()});
            std::vector<ws::calib::BoxPoint> points;
            for (const auto& f : a->files) points.push_back(ws::calib::read_box_point(f));
            const auto y = ws::calib::fit_box_yield(std::move(points));
            ws::write_json_atomic(a->out, ws::calib::box_document(y, a->out));
            if (!verb.quiet)
              std::cerr << fmt::format("box yield law: mu = {:.4g} +- {:.2g}, c* = {:.4g} +- {:.2g} ({} runs); wrote {}\n",
                                       y.mu, y.mu_se, y.c, y.c_se, y.fit.n_points, a->out);
            return 0;
          }};
}

}  // namespace

int main(int argc, char** argv) {
  return ws::cli::program_main<CLI::App, CLI::ParseError>(
      "wetshear-calibrate", "wetshear-calibrate: fit the yield law and the cohesion and torque laws from DEM run files",
      argc, argv, [](CLI::App& app, const ws::cli::Verbosity& verb) {
        return std::vector<Command>{run_command(app, verb), laws_command(app, verb), equivalence_command(app),
                                    box_command(app, verb)};
      });
}
