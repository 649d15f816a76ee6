// wetshear-continuum: the shear-band model that predicts the torque (docs/physics.md §8).
//   geometry-factor  M of E15 and its boundary parts (JSON on stdout)
//   predict          pressure, cohesion, E14 torque, minimum-torque band, runs side by side
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "common/error.hpp"
#include "continuum/geometry.hpp"
#include "continuum/prediction.hpp"
#include "continuum/run_comparison.hpp"
#include "dem/scene_schema.hpp"

namespace wc = ws::continuum;

namespace {

nlohmann::json geometry_factor_json(const wc::CellGeometry& g) {
  const wc::GeometryFactor m = wc::geometry_factor(g);
  return {{"M_m3", m.total()},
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
};

int run_predict(const PredictArgs& a) {
  const wc::Laws laws = wc::read_laws(a.laws);
  const auto scene = ws::dem::scene_schema().load(a.config);
  wc::PredictionCase in;
  in.geometry = wc::geometry_from_scene(scene);
  in.scales.d_p = scene.real("particles.d_mean");
  in.scales.rho = scene.real("particles.density");
  in.scales.g = laws.scales.g;
  const bool dry = scene.str("contact.model") == "dry";
  in.liquid.vb = a.vb_nl.value_or(scene.real("liquid.vb_nl")) * ws::kNanolitre;
  in.liquid.gamma = dry && !a.gamma ? 0.0 : a.gamma.value_or(scene.real("liquid.gamma"));
  in.liquid.theta = scene.real("liquid.theta_deg") * std::numbers::pi / 180.0;
  if (!a.density_from.empty()) {
    in.density = wc::read_density_column(a.density_from);
    in.density_source = a.density_from;
  }
  const wc::Prediction p = wc::predict(laws, in);
  nlohmann::json doc;
  doc["schema"] = "wetshear-continuum/prediction/1";
  doc["version"] = ws::cli::version_string("wetshear-continuum");
  doc["inputs"] = {{"laws", a.laws}, {"config", a.config}, {"contact_model", scene.str("contact.model")}};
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
    const auto run = wc::parse_run_calibration(wc::read_json_file(path), path);
    runs.push_back(wc::compare_with_run(laws, run));
    if (runs.back()["predicted"]["band"]["status"] != "solved")
      warnings.push_back(path + ": no band: " + runs.back()["predicted"]["band"]["reason"].get<std::string>());
  }
  if (!a.runs.empty()) doc["runs"] = runs;
  doc["warnings"] = warnings;
  const std::string text = doc.dump(2) + "\n";
  if (a.out.empty()) {
    std::cout << text;
  } else {
    wc::write_file_atomic(a.out, text);
  }
  if (!a.csv.empty()) wc::write_file_atomic(a.csv + ".band.csv", wc::band_csv(p));
  if (!a.verbosity.quiet)  // the warnings are in the JSON too
    for (const auto& w : warnings) std::cerr << "wetshear-continuum: warning: " << w << '\n';
  if (a.verbosity.verbose)
    std::cerr << fmt::format("wetshear-continuum: wrote {}{}\n", a.out.empty() ? "the JSON to stdout" : a.out,
                             a.csv.empty() ? "" : " and " + a.csv + ".band.csv");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return ws::cli::guarded_main("wetshear-continuum", [&]() -> int {
    CLI::App app{"wetshear-continuum: predict the shear band and the torque from fitted laws"};
    app.set_version_flag("--version", ws::cli::version_string("wetshear-continuum"));
    app.require_subcommand(1);
    ws::cli::Verbosity verb;
    ws::cli::add_verbosity_flags(app, verb);

    wc::CellGeometry g;
    auto* gf = app.add_subcommand("geometry-factor", "print M of E15 and its boundary parts as JSON [m^3]");
    gf->add_option("--R-o,--R_o", g.R_o, "outer cylinder radius [m]")->required();
    gf->add_option("--R-i,--R_i", g.R_i, "inner cylinder radius [m]")->required();
    gf->add_option("--R-s,--R_s", g.R_s, "split radius [m]")->required();
    gf->add_option("--H", g.H, "fill height [m]")->required();

    PredictArgs pa;
    auto* pr = app.add_subcommand("predict", "predict pressure, band and torque for a scene from calibrated laws");
    pr->add_option("--laws", pa.laws, "LAWS.json written by wetshear-calibrate")->required()->check(CLI::ExistingFile);
    pr->add_option("--config", pa.config, "scene TOML (geometry, particles, liquid)")->required()->check(CLI::ExistingFile);
    pr->add_option("--vb-nl", pa.vb_nl, "override liquid.vb_nl: bridge volume [nl]");
    pr->add_option("--gamma", pa.gamma, "override liquid.gamma: surface tension [N/m]");
    pr->add_option("--out", pa.out, "write the JSON here (atomically) instead of stdout");
    pr->add_option("--csv", pa.csv, "write PREFIX.band.csv: z, r_c(z), r_c'(z), P(z), tau_y(z)");
    pr->add_option("--density-from", pa.density_from,
                   "DEM run file (HDF5): pressure from its measured density profile /fields/density")
        ->check(CLI::ExistingFile);
    pr->add_option("--runs", pa.runs, "per-run calibration JSON (wetshear-calibrate run): compare side by side")
        ->check(CLI::ExistingFile);
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      const int rc = app.exit(e);
      return rc == 0 ? 0 : ws::kExitBadInput;
    }
    ws::cli::note_deprecated("wetshear-continuum", argc, argv, {{"--R_o", "--R-o"}, {"--R_i", "--R-i"}, {"--R_s", "--R-s"}});
    pa.verbosity = verb;
    if (*gf) {
      std::cout << geometry_factor_json(g).dump(2) << '\n';
      return 0;
    }
    if (pa.vb_nl && *pa.vb_nl < 0.0) throw ws::InputError("--vb-nl must be >= 0");
    if (pa.gamma && *pa.gamma < 0.0) throw ws::InputError("--gamma must be >= 0");
    return run_predict(pa);
  });
}
