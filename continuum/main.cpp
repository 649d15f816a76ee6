// SPDX-License-Identifier: GPL-3.0-or-later
// wetshear-continuum: the shear-band model that predicts the torque (docs/physics.md §8).
//   geometry-factor  M of E15 and its boundary parts (JSON on stdout)
//   predict          pressure, cohesion, E14 torque, minimum-torque band, runs side by side
//   invert           cohesion from a run's measured torque through the band model (E52)
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "common/error.hpp"
#include "common/files.hpp"
#include "continuum/geometry.hpp"
#include "continuum/prediction.hpp"
#include "continuum/run_comparison.hpp"
#include "continuum/torque_cohesion.hpp"
#include "common/scene_schema.hpp"

namespace wc = ws::continuum;

namespace {

nlohmann::json geometry_factor_json(const wc::CellGeometry& g) {
  const wc::GeometryFactor m = wc::geometry_factor(g);
  return {{"M_m3", m.M},
          {"formula", "E15: M = 2 pi H (R_o^2 - R_i^2) + (2/3) pi (R_o^3 + R_i^3 - 2 R_s^3)"},
          {"parts_m3",
           {{"outer_wall", m.outer_wall},
            {"inner_wall", m.inner_wall},
            {"rotating_bottom", m.rotating_bottom},
            {"static_bottom", m.static_bottom}}},
          {"parts_definition",
           "outer wall +2 pi H R_o^2, inner wall -2 pi H R_i^2, rotating bottom +(2/3) pi (R_o^3 - R_s^3), "
           "static bottom -(2/3) pi (R_s^3 - R_i^3); rotating parts +, static parts -, sum = M"},
          {"walls_m3", m.outer_wall + m.inner_wall},
          {"bottom_m3", m.rotating_bottom + m.static_bottom},
          {"geometry_m", {{"R_o", g.R_o}, {"R_i", g.R_i}, {"R_s", g.R_s}, {"H", g.H}}}};
}

struct PredictArgs {
  std::string laws, config, out, csv, density_from;
  std::vector<std::string> runs;
  std::optional<double> vb_nl, gamma;
  ws::cli::Verbosity verbosity;
  ws::JsonTrust json_inputs{"wetshear-continuum"};  // --accept-edited-json
};

/// A JSON input read by `read`, with library errors reported as bad input naming the file
/// and the key.
template <class F>
auto read_document(const std::string& path, F&& read) {
  try {
    return read();
  } catch (const nlohmann::json::exception& e) {
    throw ws::InputError(ws::json_error_message(path, e));
  }
}

int run_predict(const PredictArgs& a) {
  // Every output checked and claimed before any compute; none may be an input.
  std::vector<std::filesystem::path> inputs{a.laws, a.config};
  if (!a.density_from.empty()) inputs.emplace_back(a.density_from);
  inputs.insert(inputs.end(), a.runs.begin(), a.runs.end());
  std::optional<ws::OutputLock> lock_out, lock_csv;
  if (!a.out.empty() && !a.csv.empty()) ws::check_distinct_outputs({{"--out", a.out}, {"--csv", a.csv + ".band.csv"}});
  if (!a.out.empty()) lock_out.emplace("--out", a.out, inputs);
  if (!a.csv.empty()) lock_csv.emplace("--csv", a.csv + ".band.csv", inputs);
  const wc::Laws laws = read_document(a.laws, [&] { return wc::read_laws(a.laws, a.json_inputs); });
  const auto scene = ws::scene_schema().load(a.config);
  wc::PredictionCase in;
  in.geometry = wc::geometry_from_scene(scene);
  in.scales.d_p = scene.real("particles.d_mean");
  in.scales.rho = scene.real("particles.density");
  in.scales.g = laws.scales.g;
  const bool dry = scene.str("contact.model") == "dry";
  in.liquid = ws::physics::Liquid::from_keys(a.vb_nl.value_or(scene.real("liquid.vb_nl")),
                                             dry && !a.gamma ? 0.0 : a.gamma.value_or(scene.real("liquid.gamma")),
                                             scene.real("liquid.theta_deg"));
  if (!a.density_from.empty()) {
    in.density = wc::MeasuredDensity{wc::read_density_column(a.density_from), a.density_from};
  }
  const wc::Prediction p = wc::predict(laws, in);
  nlohmann::json doc;
  doc["schema"] = "wetshear-continuum/prediction/1";
  doc["version"] = ws::cli::version_string("wetshear-continuum");
  doc["inputs"] = {{"laws", ws::path_in_document(a.laws, a.out)},  // relative to the document's folder
                   {"config", ws::path_in_document(a.config, a.out)},
                   {"contact_model", scene.str("contact.model")}};
  doc["laws"] = {{"mu", laws.mu}, {"mu_stderr", laws.mu_stderr}, {"p", laws.p},
                 {"c0_over_gamma", laws.c0_over_gamma}, {"solid_fraction", laws.solid_fraction}};
  std::vector<std::string> warnings;
  if (std::abs(laws.scales.d_p - in.scales.d_p) > 1e-9 * in.scales.d_p ||
      std::abs(laws.scales.rho - in.scales.rho) > 1e-9 * in.scales.rho)
    warnings.push_back("the scene's particles differ from those the laws were calibrated with; the dimensionless "
                       "laws are applied with the scene's scales");
  doc["prediction"] = wc::to_json(p, laws);
  if (!p.band) warnings.push_back("no band: " + p.band_error);
  if (!p.cohesion.warning.empty()) warnings.push_back(p.cohesion.warning);
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& path : a.runs) {
    const auto run =
        read_document(path, [&] { return wc::parse_run_calibration(wc::read_json_file(path, a.json_inputs), path); });
    runs.push_back(wc::compare_with_run(laws, run, {}, in.density));
    // the run file as the per-run document recorded it, now relative to this document's folder
    runs.back()["run"] = ws::path_in_document(ws::path_from_document(runs.back()["run"], path), a.out);
    if (runs.back()["predicted"]["band"]["status"] != "solved")
      warnings.push_back(path + ": no band: " + runs.back()["predicted"]["band"]["reason"].get<std::string>());
  }
  if (!a.runs.empty()) doc["runs"] = runs;
  doc["warnings"] = warnings;
  const std::string text = ws::json_text(doc);
  ws::FileGroup files;  // the JSON and the CSV together or neither
  if (a.out.empty()) {
    std::cout << text;
  } else {
    files.add_text(a.out, text);
  }
  if (!a.csv.empty()) files.add_text(a.csv + ".band.csv", wc::band_csv(p));
  ws::check_stdout();  // the JSON on a full standard output: no CSV either
  files.commit();
  if (!a.verbosity.quiet)  // the warnings are in the JSON too
    for (const auto& w : warnings) std::cerr << "wetshear-continuum: warning: " << w << '\n';
  if (a.verbosity.verbose)
    std::cerr << fmt::format("wetshear-continuum: wrote {}{}\n", a.out.empty() ? "the JSON to stdout" : a.out,
                             a.csv.empty() ? "" : " and " + a.csv + ".band.csv");
  return 0;
}

using Command = ws::cli::Subcommand<CLI::App>;

Command geometry_factor_command(CLI::App& app, int argc, char** argv) {
  auto g = std::make_shared<wc::CellGeometry>();
  auto* gf = app.add_subcommand("geometry-factor", "print M of E15 and its boundary parts as JSON [m^3]");
  gf->add_option("--R-o,--R_o", g->R_o, "outer cylinder radius [m]")->required();
  gf->add_option("--R-i,--R_i", g->R_i, "inner cylinder radius [m]")->required();
  gf->add_option("--R-s,--R_s", g->R_s, "split radius [m]")->required();
  gf->add_option("--H", g->H, "fill height [m]")->required();
  return {gf, [g, argc, argv] {
            // the old spellings, still accepted (before the checks, as parsed)
            ws::cli::note_deprecated("wetshear-continuum", argc, argv,
                                     {{"--R_o", "--R-o"}, {"--R_i", "--R-i"}, {"--R_s", "--R-s"}});
            if (!(std::isfinite(g->R_o) && std::isfinite(g->H) && g->R_i >= 0.0 && g->R_i < g->R_s && g->R_s < g->R_o &&
                  g->H > 0.0))
              throw ws::InputError(fmt::format(
                  "--R_i {} --R_s {} --R_o {} --H {}: need finite 0 <= R_i < R_s < R_o and H > 0 (m)", g->R_i, g->R_s,
                  g->R_o, g->H));
            std::cout << ws::json_text(geometry_factor_json(*g));
            return 0;
          }};
}

Command predict_command(CLI::App& app, const ws::cli::Verbosity& verb) {
  auto pa = std::make_shared<PredictArgs>();
  auto* pr = app.add_subcommand("predict", "predict pressure, band and torque for a scene from calibrated laws");
  pr->add_option("--laws", pa->laws, "LAWS.json written by wetshear-calibrate")->required()->check(CLI::ExistingFile);
  pr->add_option("--config", pa->config, "scene TOML (geometry, particles, liquid)")
      ->required()
      ->check(CLI::ExistingFile);
  pr->add_option("--vb-nl", pa->vb_nl, "override liquid.vb_nl: bridge volume [nl]");
  pr->add_option("--gamma", pa->gamma, "override liquid.gamma: surface tension [N/m]");
  pr->add_option("--out", pa->out, "write the JSON here (atomically) instead of stdout");
  pr->add_option("--csv", pa->csv, "write PREFIX.band.csv: z, r_c(z), r_c'(z), P(z), tau_y(z)");
  pr->add_option("--density-from", pa->density_from,
                 "DEM run file (HDF5): pressure from its measured density profile /fields/density, "
                 "for the prediction and for each comparison with --runs (at that run's bed height)")
      ->check(CLI::ExistingFile);
  pr->add_option("--runs", pa->runs, "per-run calibration JSON (wetshear-calibrate run): compare side by side")
      ->check(CLI::ExistingFile);
  ws::cli::add_accept_edited_json_flag(*pr, pa->json_inputs.accept_edited);
  return {pr, [pa, &verb] {
            pa->verbosity = verb;
            if (pa->vb_nl && !(*pa->vb_nl >= 0.0 && std::isfinite(*pa->vb_nl)))
              throw ws::InputError(fmt::format("--vb-nl {}: must be a finite volume >= 0 nl", *pa->vb_nl));
            if (pa->gamma && !(*pa->gamma >= 0.0 && std::isfinite(*pa->gamma)))
              throw ws::InputError(fmt::format("--gamma {}: must be a finite surface tension >= 0 N/m", *pa->gamma));
            return run_predict(*pa);
          }};
}

/// RUN.ct.json beside RUN.calib.json (or beside any other input, its stem with .ct.json).
std::filesystem::path default_ct_path(const std::string& input) {
  std::filesystem::path out = input;
  const std::string name = out.filename().string();
  const std::string stem =
      name.size() > 11 && name.ends_with(".calib.json") ? name.substr(0, name.size() - 11) : out.stem().string();
  out.replace_filename(stem + ".ct.json");
  return out;
}

int run_invert(const std::vector<std::string>& inv_files, const std::string& inv_out, const ws::JsonTrust& inv_inputs) {
  if (!inv_out.empty() && inv_files.size() != 1)
    throw ws::InputError("--out names one file but " + std::to_string(inv_files.size()) + " inputs were given");
  // Every output checked and claimed first (none may be any of the inputs), all documents
  // staged, then committed together: a failure anywhere leaves no new file.
  const std::vector<std::filesystem::path> inputs(inv_files.begin(), inv_files.end());
  std::vector<std::filesystem::path> outs;
  std::vector<ws::OutputLock> locks;
  for (const auto& f : inv_files) {
    const std::filesystem::path out = inv_out.empty() ? default_ct_path(f) : std::filesystem::path(inv_out);
    locks.emplace_back("--out", out, inputs);
    outs.push_back(out);
  }
  ws::FileGroup files;
  for (std::size_t i = 0; i < inv_files.size(); ++i) {
    const std::string& f = inv_files[i];
    const std::filesystem::path& out = outs[i];
    auto doc = read_document(f, [&] { return wc::add_torque_cohesion(wc::read_json_file(f, inv_inputs), f); });
    if (doc.contains("run_file") && doc["run_file"].is_string())  // relative to this document's folder
      doc["run_file"] = ws::path_in_document(ws::path_from_document(doc["run_file"], f), out);
    files.add_text(out, ws::json_text(doc));
    if (doc["torque_cohesion"].contains("compare") && !doc["torque_cohesion"]["compare"]["agree"].get<bool>())
      std::cerr << "wetshear-continuum: note: " << f << ": "
                << doc["torque_cohesion"]["compare"]["note"].get<std::string>() << '\n';
    if (doc["torque_cohesion"].contains("warning"))
      std::cerr << "wetshear-continuum: warning: " << f << ": " << doc["torque_cohesion"]["warning"].get<std::string>()
                << '\n';
    std::cout << out.string() << '\n';
  }
  ws::check_stdout();
  files.commit();
  return 0;
}

Command invert_command(CLI::App& app) {
  struct Args {
    std::vector<std::string> files;
    std::string out;
    ws::JsonTrust inputs{"wetshear-continuum"};
  };
  auto a = std::make_shared<Args>();
  auto* inv = app.add_subcommand("invert",
                                 "cohesion c_T from each run's measured net torque through the band model (E52): "
                                 "writes RUN.ct.json, the per-run calibration with a torque_cohesion section");
  inv->add_option("RUN.calib.json", a->files, "per-run calibration JSON (wetshear-calibrate run)")
      ->required()
      ->check(CLI::ExistingFile);
  inv->add_option("--out", a->out, "output JSON (one run only; default RUN.ct.json beside each input)");
  ws::cli::add_accept_edited_json_flag(*inv, a->inputs.accept_edited);
  return {inv, [a] { return run_invert(a->files, a->out, a->inputs); }};
}

}  // namespace

int main(int argc, char** argv) {
  return ws::cli::program_main<CLI::App, CLI::ParseError>(
      "wetshear-continuum", "wetshear-continuum: predict the shear band and the torque from fitted laws", argc, argv,
      [&](CLI::App& app, const ws::cli::Verbosity& verb) {
        return std::vector<Command>{geometry_factor_command(app, argc, argv), predict_command(app, verb),
                                    invert_command(app)};
      });
}
