// SPDX-License-Identifier: GPL-3.0-or-later
// wetshear-calibrate: fits of the macroscopic laws (docs/physics.md §7).
//   run RUN.h5...            per-run analysis -> RUN.calib.json (or --out for one run)
//   laws RUNS.calib.json...  across-run laws -> LAWS.json and LAWS.h5
//   equivalence              linear-model stiffness equivalent to a liquid bridge (§5.4), CSV
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cmath>
#include <iostream>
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

}  // namespace

int main(int argc, char** argv) {
  return ws::cli::guarded_main("wetshear-calibrate", [&]() -> int {
    CLI::App app{"wetshear-calibrate: fit the yield law and the cohesion and torque laws from DEM run files"};
    ws::cli::Verbosity verb;
    ws::cli::add_program_options(app, "wetshear-calibrate", verb);

    // run
    auto* run = app.add_subcommand("run", "analyse DEM run files: shear band, yield law (E8), torque, band shape");
    std::vector<std::string> run_files;
    std::string run_out, loss_text = "none";
    ws::calib::RunOptions ropt;
    double t_steady = -1.0;
    std::string stress_text = "sqrt-j2";
    run->add_option("RUN.h5", run_files, "DEM run files (docs/run-file.md)")->required()->check(CLI::ExistingFile);
    run->add_option("--out", run_out, "output JSON (one run only; default RUN.calib.json beside each run file)");
    run->add_option("--band-fraction", ropt.band_fraction, "band: gammadot >= this fraction of the height's maximum")
        ->capture_default_str();
    run->add_option("--p-min", ropt.p_min, "yield fit (E8) uses band points with P* > this")->capture_default_str();
    run->add_option("--loss", loss_text, "yield-fit loss: none, huber[:SCALE], cauchy[:SCALE] (SCALE in units of tau*)")
        ->capture_default_str();
    run->add_option("--t-steady", t_steady, "start of the steady state for the torque [s] (default: fields t_start)");
    run->add_option("--stress", stress_text,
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

    // laws
    auto* laws = app.add_subcommand("laws", "fit the across-run laws (E10-E18, energy scaling) to per-run results");
    std::vector<std::string> calib_files;
    std::string laws_out;
    ws::calib::LawsOptions lopt;
    laws->add_option("RUNS.calib.json", calib_files, "per-run results of `wetshear-calibrate run`")
        ->required()
        ->check(CLI::ExistingFile);
    laws->add_option("--out", laws_out, "output LAWS.json (arrays also in LAWS.h5 beside it)")->required();
    std::string select_file, basis_text = "yield", e17_text = "one", torque_mu_text = "dry";
    laws->add_option("--basis", basis_text,
                     "cohesion the laws are fitted on: yield (E8's c*) or torque (c_T* from `wetshear-continuum "
                     "invert`, E52; the inputs must then be RUN.ct.json)")
        ->capture_default_str();
    laws->add_option("--torque-mu", torque_mu_text,
                     "torque basis: the friction every c_T* is moved to and the contract's mu: dry (mu_T, at which "
                     "the band model gives the dry runs' torque with c = 0, E58; E8's mu without a dry run) or "
                     "macro (E8's macroscopic mu)")
        ->capture_default_str();
    laws->add_option("--e17-p-avg", e17_text,
                     "band pressure in E16 for E17: one (the mean over the family's runs, the study's) or per-run "
                     "(each run's own); the other variant is written beside it")
        ->capture_default_str();
    laws->add_option("--select", select_file,
                     "TOML file whose [laws] table says which runs feed each law (a sweep file; default: the "
                     "reference study's selection, docs/calibration-output.md)")
        ->check(CLI::ExistingFile);
    ws::cli::add_accept_edited_json_flag(*laws, lopt.inputs.accept_edited);
    laws->add_flag("--allow-partial", lopt.allow_partial,
                   "write the document even if a law the continuum stage needs (mu, cohesion.p, "
                   "cohesion.c0_over_gamma, density) could not be fitted");

    // equivalence
    auto* eq = app.add_subcommand("equivalence", "k_c of the linear model equivalent to a liquid bridge (§5.4), CSV");
    double gamma = 0.0, diameter = 2.2e-3, density = 2000.0, theta_deg = 20.0;
    std::string vb_nl_text;
    eq->add_option("--gamma", gamma, "surface tension [N/m]")->required();
    eq->add_option("--vb-nl", vb_nl_text, "bridge volumes [nl], comma separated")->required();
    eq->add_option("--diameter", diameter, "particle diameter d_p [m]")->capture_default_str();
    eq->add_option("--density", density, "particle density [kg/m^3]")->capture_default_str();
    eq->add_option("--theta-deg", theta_deg, "contact angle [deg]")->capture_default_str();

    // box
    auto* box = app.add_subcommand(
        "box", "fit the yield law (E8) to the steady (P*, tau*) of shear-box runs, one point per run (docs/shear-box.md)");
    std::vector<std::string> box_files;
    std::string box_out;
    box->add_option("RUN.h5", box_files, "shear-box run files, one per prescribed pressure")->required()->check(
        CLI::ExistingFile);
    box->add_option("--out", box_out, "output JSON (schema wetshear-calibrate/box/1: a point of `laws`)")->required();

    if (const int rc = ws::cli::parse<CLI::ParseError>("wetshear-calibrate", app, argc, argv); rc >= 0) return rc;

    if (box->parsed()) {
      const ws::OutputLock lock("--out", box_out, {box_files.begin(), box_files.end()});
      std::vector<ws::calib::BoxPoint> points;
      for (const auto& f : box_files) points.push_back(ws::calib::read_box_point(f));
      const auto y = ws::calib::fit_box_yield(std::move(points));
      ws::write_json_atomic(box_out, ws::calib::box_document(y, box_out));
      if (!verb.quiet)
        std::cerr << fmt::format("box yield law: mu = {:.4g} +- {:.2g}, c* = {:.4g} +- {:.2g} ({} runs); wrote {}\n", y.mu,
                                 y.mu_se, y.c, y.c_se, y.fit.n_points, box_out);
      return 0;
    }
    if (run->parsed()) {
      ropt.loss = ws::calib::LossSpec::parse(loss_text);
      std::vector<std::string> errors;
      if (!(ropt.band_fraction > 0.0 && ropt.band_fraction <= 1.0))
        errors.push_back(fmt::format("--band-fraction {}: allowed (0, 1]", ropt.band_fraction));
      if (!std::isfinite(ropt.p_min)) errors.push_back(fmt::format("--p-min {}: must be a finite number", ropt.p_min));
      if (!(std::isfinite(ropt.wall_margin) && ropt.wall_margin >= 0.0))
        errors.push_back(fmt::format("--wall-margin {}: allowed a finite number >= 0 (d_p)", ropt.wall_margin));
      if (!std::isfinite(t_steady)) errors.push_back(fmt::format("--t-steady {}: must be a finite time in s", t_steady));
      if (!run_out.empty() && run_files.size() != 1)
        errors.push_back(fmt::format("--out names one file but {} run files were given", run_files.size()));
      if (!errors.empty()) throw ws::InputError(errors);
      if (stress_text == "sqrt-j2") ropt.stress = ws::calib::RunOptions::Stress::sqrt_j2;
      else if (stress_text == "shear") ropt.stress = ws::calib::RunOptions::Stress::shear;
      else errors.push_back(fmt::format("--stress {}: allowed sqrt-j2 or shear", stress_text));
      if (!errors.empty()) throw ws::InputError(errors);
      if (t_steady >= 0.0) ropt.t_steady = t_steady;
      const std::vector<std::filesystem::path> inputs(run_files.begin(), run_files.end());
      std::vector<ws::OutputLock> locks;  // every output checked before the first analysis
      for (const auto& f : run_files)
        locks.emplace_back("--out", run_out.empty() ? default_calib_path(f) : std::filesystem::path(run_out), inputs);
      // All runs analysed and their documents staged first, then committed together: a damaged
      // run file or a full standard output leaves no new file.
      ws::FileGroup outputs;
      for (const auto& f : run_files) {
        auto doc = ws::calib::analyse_run(ws::calib::read_run(f), ropt);
        const std::filesystem::path out = run_out.empty() ? default_calib_path(f) : std::filesystem::path(run_out);
        doc["run_file"] = ws::path_in_document(f, out);  // relative to the document's folder
        outputs.add_text(out, ws::json_text(doc));
        if (!verb.quiet) std::cout << out.string() << '\n';
        if (verb.verbose)
          std::cerr << fmt::format("{}: mu = {:.4g} +- {:.2g}, c* = {:.4g} +- {:.2g}\n", f,
                                   doc["yield"]["mu"].value("value", NAN), doc["yield"]["mu"].value("stderr", NAN),
                                   doc["yield"]["c_star"].value("value", NAN),
                                   doc["yield"]["c_star"].value("stderr", NAN));
      }
      ws::check_stdout();
      outputs.commit();
    } else if (laws->parsed()) {
      std::vector<std::filesystem::path> files(calib_files.begin(), calib_files.end());
      if (!select_file.empty()) lopt.selection = ws::calib::Selection::from_toml(select_file);
      lopt.basis = ws::calib::parse_basis(basis_text);
      lopt.e17_p_avg = ws::calib::parse_p_avg(e17_text);
      lopt.torque_mu = ws::calib::parse_torque_mu(torque_mu_text);
      std::filesystem::path laws_h5 = laws_out;
      laws_h5.replace_extension(".h5");
      std::vector<std::filesystem::path> inputs = files;
      if (!select_file.empty()) inputs.emplace_back(select_file);
      ws::check_distinct_outputs({{"--out", laws_out}, {"--out (its .h5)", laws_h5}});
      const ws::OutputLock lock_json("--out", laws_out, inputs), lock_h5("--out (its .h5)", laws_h5, inputs);
      ws::calib::run_laws(files, laws_out, lopt);
      if (verb.verbose) std::cerr << fmt::format("wrote {} from {} runs\n", laws_out, files.size());
    } else if (eq->parsed()) {
      if (!(theta_deg >= 0.0 && theta_deg < 90.0))
        throw ws::InputError(fmt::format("--theta-deg {:g}: must be in [0, 90)", theta_deg));
      if (!(density > 0.0 && std::isfinite(density)))
        throw ws::InputError(fmt::format("--density {:g}: must be > 0 kg/m^3", density));
      if (!(gamma >= 0.0 && std::isfinite(gamma))) throw ws::InputError(fmt::format("--gamma {:g}: must be >= 0 N/m", gamma));
      if (!(diameter > 0.0 && std::isfinite(diameter)))
        throw ws::InputError(fmt::format("--diameter {:g}: must be > 0 m", diameter));
      const std::vector<double> vb_nl = parse_volumes(vb_nl_text);
      ws::Scales sc;
      sc.d_p = diameter;
      sc.rho = density;
      std::cout << ws::calib::equivalence_csv(gamma, theta_deg * std::numbers::pi / 180.0, vb_nl, sc);
    }
    return 0;
  });
}
