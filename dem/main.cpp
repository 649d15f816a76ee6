// SPDX-License-Identifier: GPL-3.0-or-later
// wetshear-dem: the DEM producer (docs/physics.md §4-6).
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <string_view>

#include "common/checksum.hpp"
#include "common/cli.hpp"
#include "common/error.hpp"
#include "common/files.hpp"
#include "common/h5.hpp"
#include "dem/bench.hpp"
#include "dem/cg/snapshot.hpp"
#include "dem/io/xdmf.hpp"
#include "dem/presets.hpp"
#include "dem/scene/params.hpp"
#include "dem/scene/fill.hpp"
#include "dem/scene/run.hpp"
#include "dem/scene/shear_box.hpp"
#include "common/scene_schema.hpp"
#include "dem/two_particle.hpp"

namespace {

/// A command-line number checked against the range of the scene key it stands for (the
/// same bounds as in a scene file), e.g. `contact --k` against contact.k.
void check_like_key(std::vector<std::string>& errors, const std::string& option, double value, const std::string& key) {
  const ws::config::Key* k = ws::scene_schema().find(key);
  const bool inf_ok = k->allow_inf && value == HUGE_VAL;
  if (!inf_ok && !(std::isfinite(value) && k->range.contains(value)))
    errors.push_back(fmt::format("{} {}: allowed {} {} (as {}){}", option, value, k->range.to_string(), k->unit, key,
                                 k->range.why.empty() ? "" : " (" + k->range.why + ")"));
}

/// A command-line word checked against the choices of the scene key it stands for, e.g.
/// `contact --model` against contact.model.
void check_like_choice(std::vector<std::string>& errors, const std::string& option, const std::string& value,
                       const std::string& key) {
  const ws::config::Key* k = ws::scene_schema().find(key);
  if (std::find(k->choices.begin(), k->choices.end(), value) == k->choices.end())
    errors.push_back(fmt::format("{} {}: expected one of {} (as {})", option, value, fmt::join(k->choices, ", "), key));
}

/// "t0,t1": exactly two numbers in s with t1 > t0 >= 0.
std::pair<double, double> parse_window(const std::string& text) {
  const auto bad = [&] {
    return ws::InputError("--window " + text + ": expected t0,t1 in s (two numbers, 0 <= t0 < t1)");
  };
  const auto comma = text.find(',');
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos) throw bad();
  double v[2];
  const std::string part[2] = {text.substr(0, comma), text.substr(comma + 1)};
  for (int i = 0; i < 2; ++i) {
    char* end = nullptr;
    v[i] = std::strtod(part[i].c_str(), &end);
    if (part[i].empty() || *end != '\0' || !std::isfinite(v[i])) throw bad();
  }
  if (!(v[0] >= 0.0 && v[1] > v[0])) throw bad();
  return {v[0], v[1]};
}

using Command = ws::cli::Subcommand<CLI::App>;

/// What every subcommand may read: the scene presets and the verbosity.
struct Common {
  std::filesystem::path presets;  ///< --preset NAME: the scenes beside this binary, else the source tree's
  std::string preset_help;
  const ws::cli::Verbosity* verb = nullptr;
};

/// --config, --preset and --set: the scene of run, fill and plan.
struct SceneArgs {
  std::string config, preset;
  std::vector<std::string> sets;
  void add_options(CLI::App* cmd, const Common& c, const std::string& config_help, const std::string& set_help) {
    cmd->add_option("--config", config, config_help)->check(CLI::ExistingFile);
    cmd->add_option("--preset", preset, c.preset_help)->excludes("--config");
    cmd->add_option("--set", sets, set_help);
  }
};
constexpr const char* kConfigRequired = "scene file (TOML); this or --preset is required";

/// run and fill need a scene: without one the paper scene's defaults would run (~10 h).
std::filesystem::path scene_of(const Common& c, const std::string& cmd, const std::string& config,
                               const std::string& preset) {
  if (!config.empty()) return std::filesystem::path(config);
  if (preset.empty())
    throw ws::InputError(cmd + ": give the scene with --config FILE or --preset NAME (" +
                         ws::dem::preset_list(c.presets) + "); there is no default scene");
  return ws::dem::preset_path(preset, c.presets);
}

/// -v: what a run or fill will do, before it starts.
void describe(const ws::config::Config& cfg, const std::filesystem::path& scene) {
  const auto sp = ws::dem::scene::params_from(cfg);
  std::cerr << fmt::format("scene {} ({}): dt = {:.4g} s = {:.3g} t_col, {:.0f} steps to t_end = {:g} s; "
                           "d_p = {:g} m, wedge {:.4g} rad, contact.model = {}\n",
                           scene.string(), cfg.str("scene.name"), sp.dt, sp.dt / sp.t_col,
                           std::ceil(sp.t_end / sp.dt), sp.t_end, sp.d_p, sp.geom.Phi, cfg.str("contact.model"));
}

/// run and fill: what to plan for instead of this machine's memory and disk.
struct Resources {
  std::optional<double> memory_gib, disk_gib;
  void add_options(CLI::App* cmd) {
    cmd->add_option("--memory", memory_gib, "memory to plan for, GiB (default: this machine's, or its cgroup limit); "
                                            "refused beforehand when the estimate exceeds it");
    cmd->add_option("--disk", disk_gib, "free disk space to plan for at the output, GiB (default: what is free)");
  }
};

std::optional<std::filesystem::path> optional_path(const std::string& s) {
  return s.empty() ? std::nullopt : std::optional<std::filesystem::path>(s);
}

Command schema_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("schema", "print the scene configuration reference");
  auto markdown = std::make_shared<bool>(false);
  cmd->add_flag("--markdown", *markdown, "Markdown table (as in docs/config-reference.md)");
  return {cmd, [markdown] {
            if (*markdown) {
              std::cout << "# Scene configuration reference\n\n"
                           "Generated by `wetshear-dem schema --markdown` from the one schema table that also drives\n"
                           "`wetshear-dem run --help` and the validation (a test fails if this page is stale;\n"
                           "regenerate with `make docs`). A scene file is TOML: the part of a key before the dot is\n"
                           "the table, e.g. `[contact]` then `k = 120`. Override any key with `--set key=value`.\n"
                           "Units are SI unless stated; `d_p` means multiples of the mean diameter.\n\n"
                        << ws::scene_schema().markdown();
            } else {
              std::cout << ws::scene_schema().help();
            }
            return 0;
          }};
}

Command run_command(CLI::App& app, const Common& c) {
  struct Args {
    SceneArgs scene;
    std::string out, packing;
    bool no_resume = false;
    Resources resources;
    std::int64_t checkpoint_steps = 0;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("run", "run a scene file");
  a->scene.add_options(cmd, c, kConfigRequired, "override a key: --set contact.k=150 (repeatable)");
  cmd->add_option("--out", a->out, "run file (HDF5) to write")->required();
  cmd->add_option("--packing", a->packing, "settled packing from `wetshear-dem fill` (else fill first)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--no-resume", a->no_resume, "ignore an existing checkpoint OUT.ckpt and start afresh");
  a->resources.add_options(cmd);
  cmd->add_option("--checkpoint-steps", a->checkpoint_steps,
                  "testing aid: checkpoint every N steps instead of every output.checkpoint_interval seconds");
  cmd->footer(fmt::format("\nSIGTERM or SIGINT: the run writes OUT.ckpt at the step it has reached and exits with {0}; "
                          "the same command resumes, bitwise as if uninterrupted (docs/cluster.md). Before it "
                          "computes (reading and checking its inputs) it exits with {0} at once, nothing written.\n\n",
                          ws::dem::scene::kExitInterrupted) +
              ws::scene_schema().help());
  return {cmd, [a, &c] {
            const std::filesystem::path scene = scene_of(c, "run", a->scene.config, a->scene.preset);
            const auto cfg = ws::scene_schema().load(scene, a->scene.sets);
            if (c.verb->verbose) describe(cfg, scene);
            if (a->checkpoint_steps < 0)
              throw ws::InputError(
                  fmt::format("--checkpoint-steps {}: allowed >= 0 (0: by wall time)", a->checkpoint_steps));
            const bool box = cfg.str("scene.type") == "shear-box";  // the run's dispatch by scene type
            if (box && !a->packing.empty())
              throw ws::InputError(
                  "--packing: the shear box (scene.type = \"shear-box\") makes its own start; give no packing");
            std::vector<std::filesystem::path> inputs{scene};
            if (!a->packing.empty()) inputs.emplace_back(a->packing);
            const ws::OutputLock lock("--out", a->out, inputs, ws::dem::scene::run_sidecars(a->out));
            ws::dem::scene::check_resources(cfg, optional_path(a->packing), a->out, false, a->resources.memory_gib,
                                            a->resources.disk_gib);
            ws::dem::scene::RunOptions ro;
            ro.out = a->out;
            if (!a->packing.empty()) ro.packing = a->packing;
            ro.resume = !a->no_resume;
            ro.progress = !c.verb->quiet;
            ro.checkpoint_every_steps = static_cast<std::uint64_t>(a->checkpoint_steps);
            const auto status =
                box ? ws::dem::scene::run_shear_box(cfg, ro) : ws::dem::scene::run_split_bottom(cfg, ro);
            return status == ws::dem::scene::RunStatus::Interrupted ? ws::dem::scene::kExitInterrupted : 0;
          }};
}

Command plan_command(CLI::App& app, const Common& c) {
  struct Args {
    SceneArgs scene;
    std::string packing;
    bool keys = false;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "plan", "what a run costs, as one JSON line: particles, steps, threads (for a scheduler's request, docs/cluster.md)");
  a->scene.add_options(cmd, c, "scene file (TOML)", "override a key (repeatable)");
  cmd->add_flag("--keys", a->keys,
                "also print every scene key as the run file's /parameters would hold it (\"keys\"), the "
                "packing's SHA-256 (\"packing_sha256\") and the keys a fill of this scene records "
                "(\"packing_keys\"): to match existing run and packing files to this run (pipelines/share.py)");
  cmd->add_option("--packing", a->packing, "settled packing (else the counts are estimated from the scene)")
      ->check(CLI::ExistingFile);
  return {cmd, [a, &c] {
            SceneArgs& sc = a->scene;
            if (!sc.preset.empty()) sc.config = ws::dem::preset_path(sc.preset, c.presets).string();
            const auto cfg = ws::scene_schema().load(optional_path(sc.config), sc.sets);
            const bool box = cfg.str("scene.type") == "shear-box";
            if (box && (!a->packing.empty() || a->keys))
              throw ws::InputError("scene.type = \"shear-box\": the box makes its own start; `plan --packing` and "
                                   "`--keys` are for the split-bottom cell");
            const auto p = box ? ws::dem::scene::plan_shear_box(cfg)
                               : ws::dem::scene::plan_run(cfg, optional_path(a->packing));
            std::string keys;
            if (a->keys)
              keys = fmt::format(
                  ", \"keys\": {}, \"packing_sha256\": \"{}\", \"packing_keys\": {}",
                  ws::dem::scene::scene_keys_json(cfg).dump(),
                  a->packing.empty() ? std::string(ws::dem::scene::kNoPacking) : ws::sha256_file(a->packing),
                  nlohmann::json(ws::dem::scene::fingerprint(cfg, &ws::dem::scene::defines_packing)).dump());
            std::cout << fmt::format(
                "{{\"scene\": \"{}\", \"free\": {}, \"wall\": {}, \"particles_from\": \"{}\", \"steps\": {}, "
                "\"fill_free\": {}, \"fill_steps_max\": {}, \"threads\": {}, \"checkpoint_interval_s\": {}{}}}\n",
                box ? "shear-box" : "split-bottom", p.free, p.wall,
                box ? "box.n_particles" : p.from_packing ? "packing" : "estimate", p.steps, p.fill_free,
                p.fill_steps_max, p.threads, p.checkpoint_interval, keys);
            return 0;
          }};
}

Command fill_command(CLI::App& app, const Common& c) {
  struct Args {
    SceneArgs scene;
    std::string out;
    Resources resources;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("fill", "fill and settle the cell; write the packing that runs start from");
  a->scene.add_options(cmd, c, kConfigRequired, "override a key (repeatable)");
  cmd->add_option("--out", a->out, "packing file (HDF5) to write")->required();
  a->resources.add_options(cmd);
  return {cmd, [a, &c] {
            const std::filesystem::path scene = scene_of(c, "fill", a->scene.config, a->scene.preset);
            const auto cfg = ws::scene_schema().load(scene, a->scene.sets);
            if (c.verb->verbose) describe(cfg, scene);
            if (cfg.str("scene.type") == "shear-box")
              throw ws::InputError("scene.type = \"shear-box\": the shear box makes its own start in `run`; fill is "
                                   "for the split-bottom cell");
            const ws::OutputLock lock("--out", a->out, {scene});
            ws::dem::scene::check_resources(cfg, std::nullopt, a->out, true, a->resources.memory_gib,
                                            a->resources.disk_gib);
            ws::dem::scene::fill_split_bottom(cfg, a->out, !c.verb->quiet);
            return 0;
          }};
}

Command contact_command(CLI::App& app) {
  struct Args {
    ws::dem::TwoParticleOptions tp;
    std::string kc_text = "1.0";
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "contact", "two-particle scene: force-overlap loop of a contact law as CSV (delta,force,phase) on stdout");
  ws::dem::TwoParticleOptions& tp = a->tp;
  cmd->add_option("--model", tp.model, "dry | liquid | linear")->capture_default_str();
  cmd->add_option("--diameter", tp.diameter, "sphere diameter [m]")->capture_default_str();
  cmd->add_option("--vb-nl", tp.vb_nl, "liquid bridge volume [nl]")->capture_default_str();
  cmd->add_option("--gamma", tp.gamma, "surface tension [N/m]")->capture_default_str();
  cmd->add_option("--theta-deg", tp.theta_deg, "contact angle [deg]")->capture_default_str();
  cmd->add_option("--kc", a->kc_text, "linear model adhesive stiffness [N/m], inf allowed")->capture_default_str();
  cmd->add_option("--fmax", tp.fmax, "linear model f_max [N] (default: the liquid f_max for --gamma)");
  cmd->add_option("--k", tp.k, "normal stiffness [N/m]")->capture_default_str();
  cmd->add_option("--gamma0", tp.gamma0, "normal damping [kg/s]")->capture_default_str();
  cmd->add_option("--speed", tp.speed, "relative speed [m/s]")->capture_default_str();
  cmd->add_option("--rows", tp.rows_per_phase, "rows per phase (>= 200)")->capture_default_str();
  return {cmd, [a, cmd] {
            ws::dem::TwoParticleOptions& o = a->tp;
            char* end = nullptr;
            o.kc = std::strtod(a->kc_text.c_str(), &end);
            if (end == a->kc_text.c_str() || *end != '\0')
              throw ws::InputError("--kc " + a->kc_text + ": expected a number in N/m or inf");
            std::vector<std::string> errors;
            check_like_choice(errors, "--model", o.model, "contact.model");
            check_like_key(errors, "--diameter", o.diameter, "particles.d_mean");
            check_like_key(errors, "--k", o.k, "contact.k");
            check_like_key(errors, "--gamma0", o.gamma0, "contact.gamma0");
            check_like_key(errors, "--vb-nl", o.vb_nl, "liquid.vb_nl");
            check_like_key(errors, "--gamma", o.gamma, "liquid.gamma");
            check_like_key(errors, "--theta-deg", o.theta_deg, "liquid.theta_deg");
            check_like_key(errors, "--kc", o.kc, "linear.kc");
            if (cmd->count("--fmax")) check_like_key(errors, "--fmax", o.fmax, "linear.fmax");
            if (!errors.empty()) throw ws::InputError(errors);
            const auto res = ws::dem::run_two_particle(o);
            std::cout << "delta,force,phase\n";
            for (const auto& r : res.rows)
              std::cout << fmt::format("{:.10e},{:.10e},{}\n", r.delta, r.force, r.approach ? "approach" : "separate");
            std::cerr << fmt::format("adhesive_energy_J={:.10e}\n", res.adhesive_energy);
            std::cerr << fmt::format("f_max_N={:.10e} rupture_distance_m={:.10e}\n", res.f_max, res.rupture_distance);
            return 0;
          }};
}

Command cg_command(CLI::App& app, const Common& c) {
  struct Args {
    std::string run, out, window, kernel = "gaussian";
    double width = 1.0, spacing = 0.0;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "cg", "recompute the coarse-grained fields of a run that kept its snapshots (output.keep_snapshots = true)");
  cmd->add_option("run", a->run, "complete run file (HDF5)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--width", a->width, "kernel width w in units of d_p")->capture_default_str();
  cmd->add_option("--kernel", a->kernel, "gaussian | lucy")->capture_default_str();
  cmd->add_option("--window", a->window, "averaging window t0,t1 in s (time since the rotation started)")->required();
  cmd->add_option("--spacing", a->spacing,
                  "grid spacing in units of d_p over the run's (r, z) extent (default: the run's own grid, cg.spacing)");
  cmd->add_option("--out", a->out, "output file (default RUN.cg-w<W>.h5)");
  return {cmd, [a, &c] {
            const auto [t0, t1] = parse_window(a->window);
            std::vector<std::string> errors;
            check_like_key(errors, "--width", a->width, "cg.width");
            if (a->spacing != 0.0) check_like_key(errors, "--spacing", a->spacing, "cg.spacing");
            if (!errors.empty()) throw ws::InputError(errors);
            double d_p = 0;
            std::optional<ws::dem::cg::Grid> grid;
            {
              const ws::h5::Reader reader(a->run);
              if (!reader.root().has("parameters") || !reader.root().open_group("parameters").has_attr("d_p"))
                throw ws::InputError(a->run + ": not a run file of `wetshear-dem run` (no /parameters with d_p)");
              d_p = reader.root().open_group("parameters").attr_real("d_p");
              if (a->spacing != 0.0) {  // the run's grid extent, another node spacing
                if (!reader.root().has("fields")) throw ws::InputError(a->run + ": no /fields to take the grid extent from");
                const auto fg = reader.root().open_group("fields");
                const std::vector<double> r = fg.read("r"), z = fg.read("z");
                if (r.empty() || z.empty()) throw ws::InputError(a->run + ": /fields has no grid");
                grid = ws::dem::cg::Grid{r.front(), r.back(), z.front(), z.back(), a->spacing * d_p};
              }
            }
            ws::dem::cg::Options o;
            o.kernel = ws::dem::cg::kernel_from_name(a->kernel);
            o.width = a->width * d_p;
            o.wedge_angle = 0.0;  // from the run's /parameters
            if (a->out.empty()) {
              std::string stem = a->run;
              if (stem.ends_with(".h5")) stem.resize(stem.size() - 3);
              a->out = fmt::format("{}.cg-w{:g}.h5", stem, a->width);
            }
            const ws::OutputLock lock("--out", a->out, {a->run}, {ws::dem::io::xdmf_path(a->out)});
            ws::dem::cg::recompute(a->run, o, t0, t1, a->out, grid);
            const auto xmf = ws::dem::io::write_fields_xdmf(a->out);
            if (!c.verb->quiet) std::cerr << "wrote " << a->out << " and " << xmf.string() << "\n";
            return 0;
          }};
}

Command xdmf_command(CLI::App& app, const Common& c) {
  struct Args {
    std::string run;
    int revolve = 0;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "xdmf", "write the XDMF sidecar RUN.h5.xmf that opens a run file's /fields in ParaView (run and cg write it)");
  cmd->add_option("run", a->run, "complete run file or cg output (HDF5)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--revolve", a->revolve,
                  "also RUN.h5.revolved.vts: the fields swept over the wedge angle, N angular nodes (3-D grid)");
  return {cmd, [a, &c] {
            // Every check before the first file is written: the node count, the wedge angle, the paths.
            if (a->revolve) ws::dem::io::check_revolved_vts(a->run, a->revolve);
            const ws::OutputLock lock("RUN.xmf", ws::dem::io::xdmf_path(a->run), {a->run});
            std::optional<ws::OutputLock> lock_vts;
            if (a->revolve)
              lock_vts.emplace("RUN.revolved.vts", ws::dem::io::revolved_vts_path(a->run),
                               std::vector<std::filesystem::path>{a->run});
            std::string wrote = ws::dem::io::write_fields_xdmf(a->run).string();
            if (a->revolve) wrote += " and " + ws::dem::io::write_revolved_vts(a->run, a->revolve).string();
            if (!c.verb->quiet) std::cerr << "wrote " << wrote << "\n";
            return 0;
          }};
}

struct BenchArgs {
  std::string preset = "paper", config, packing, model = "liquid", bed, simd = "auto";
  std::vector<std::string> sets;
  std::uint64_t steps = 2000, warmup = 200;
  int threads = 1, replicate = 1;
  bool fast = false, params = false;
};

/// bench --params: the scene's contact and time parameters (and the particle count of --packing).
void print_bench_params(const BenchArgs& a, const ws::config::Config& cfg) {
  const auto sp = ws::dem::scene::params_from(cfg);
  std::cout << fmt::format("k={:.17g} kt={:.17g} gamma0={:.17g} gammat={:.17g} mu={:.17g} dt={:.17g} t_col={:.17g} "
                           "skin={:.17g} d_p={:.17g} d_min={:.17g} d_max={:.17g} density={:.17g} g={:.17g} "
                           "mass_mean={:.17g}",
                           sp.normal().k, sp.tangential().kt, sp.normal().gamma0, sp.tangential().gammat,
                           sp.tangential().mu, sp.dt, sp.t_col, sp.skin, sp.d_p, sp.d_min, sp.d_max, sp.rho,
                           ws::kGravity, sp.mass_mean());
  if (!a.packing.empty())
    std::cout << fmt::format(" particles={}", ws::dem::scene::load_packing(a.packing, cfg).particles.size());
  std::cout << "\n";
}

/// The bench's measurements, four lines of key=value.
void print_bench_result(const BenchArgs& a, bool bed, const ws::dem::BenchResult& r) {
  std::cout << fmt::format("scene={} replicate={} mode={} ", bed ? "bed" : "cell", a.replicate,
                           a.fast ? "fast" : "deterministic");
  std::cout << fmt::format("model={} threads={} particles={} free={} steps={} seconds={:.4g} rebuilds={} "
                           "contacts_per_particle={:.3f} seam_pair_fraction={:.4f} kernel={}\n",
                           a.model, a.threads, r.particles, r.free_particles, r.steps, r.seconds, r.rebuilds,
                           r.contacts / r.particles, r.pairs > 0 ? r.seam_pairs / r.pairs : 0.0,
                           ws::dem::simd::name(r.kernel));
  std::cout << fmt::format("ke_start={:.10e} mean_overlap_start={:.10e} contacts_start={:g} ke_end={:.10e} "
                           "mean_overlap_end={:.10e} contacts_end={:g}\n",
                           r.start.kinetic_energy, r.start.mean_overlap, r.start.contacts, r.end.kinetic_energy,
                           r.end.mean_overlap, r.end.contacts);
  std::cout << fmt::format("rebuilds_per_1000_steps={:.4g} rebuild_share={:.4f}\n", r.rebuilds_per_1000_steps(),
                           r.seconds > 0 ? r.rebuild_seconds / r.seconds : 0.0);
  std::cout << fmt::format("particle_steps_per_s={:.6g} contact_updates_per_s={:.6g} pairs_per_particle={:.4g}\n",
                           r.particle_steps_per_s(), r.contact_updates_per_s(), r.pairs_per_particle());
}

Command bench_command(CLI::App& app, const Common& c) {
  auto a = std::make_shared<BenchArgs>();
  auto* cmd = app.add_subcommand("bench", "throughput of the sheared split-bottom cell (particle-steps/s)");
  cmd->add_option("--preset", a->preset, c.preset_help)->capture_default_str();
  cmd->add_option("--config", a->config, "scene file instead of a preset")->check(CLI::ExistingFile);
  cmd->add_option("--set", a->sets, "override a key (repeatable)");
  cmd->add_option("--model", a->model, "dry | liquid | linear")->capture_default_str();
  cmd->add_option("--packing", a->packing, "settled packing of the scene (else filled first)")->check(CLI::ExistingFile);
  cmd->add_option("--steps", a->steps, "timed steps")->capture_default_str();
  cmd->add_option("--warmup", a->warmup, "steps before timing")->capture_default_str();
  cmd->add_option("--threads", a->threads, "OpenMP threads")->capture_default_str();
  cmd->add_flag("--fast", a->fast, "fast mode: run.deterministic = false (per-thread force sums)");
  cmd->add_option("--bed", a->bed,
                  "peer benchmark: the grains of a LAMMPS write_data file in a cylinder on a floor (no shear, no "
                  "warm-up; docs/performance.md)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--simd", a->simd,
                  "pair loop: auto (WETSHEAR_SIMD, else the widest vector level), scalar, sse2, avx2, avx512")
      ->capture_default_str();
  cmd->add_flag("--params", a->params,
                "print the scene's contact and time parameters (and the particle count of --packing) and exit");
  cmd->add_option("--replicate", a->replicate, "copy the periodic wedge K times around the axis (K times the particles)")
      ->capture_default_str();
  return {cmd, [a, &c] {
            const std::filesystem::path scene = scene_of(c, "bench", a->config, a->preset);
            a->sets.push_back("contact.model=" + a->model);
            if (a->fast) a->sets.push_back("run.deterministic=false");
            const auto cfg = ws::scene_schema().load(scene, a->sets);
            if (a->params) {
              print_bench_params(*a, cfg);
              return 0;
            }
            const bool bed = !a->bed.empty();
            if (bed && (!a->packing.empty() || a->replicate != 1))
              throw ws::InputError("--bed: takes neither --packing nor --replicate (the bed file is the packing)");
            const auto level = ws::dem::simd::parse(a->simd, "--simd");
            const auto r = bed ? ws::dem::run_bed_bench(cfg, a->bed, a->steps, a->threads, level)
                               : ws::dem::run_bench(cfg, optional_path(a->packing), a->steps, a->warmup, a->threads,
                                                    a->replicate, level);
            print_bench_result(*a, bed, r);
            return 0;
          }};
}

}  // namespace

int main(int argc, char** argv) {
  // SIGTERM/SIGINT to a run are handled from the start: while it parses, loads, locks and checks,
  // the process ends at once with exit 75, nothing written; once it computes, it checkpoints and
  // exits 75 (dem/scene/run.hpp). Other commands keep the default.
  for (int i = 1; i < argc; ++i)
    if (argv[i][0] != '-') {
      if (std::string_view(argv[i]) == "run") ws::dem::scene::install_stop_handlers();
      break;
    }
  Common c;  // outlives the subcommands' actions
  return ws::cli::program_main<CLI::App, CLI::ParseError>(
      "wetshear-dem",
      "wetshear-dem: discrete element simulations of wet granular materials in a split-bottom ring shear cell", argc,
      argv, [&](CLI::App& app, const ws::cli::Verbosity& verb) {
        c.verb = &verb;
        c.presets = ws::dem::preset_dir(ws::dem::self_path(argv[0]), WS_SOURCE_DIR);
        c.preset_help = "scene preset: " + ws::dem::preset_list(c.presets) + " (in " + c.presets.string() + ")";
        return std::vector<Command>{schema_command(app),  run_command(app, c),  plan_command(app, c),
                                    fill_command(app, c), contact_command(app), cg_command(app, c),
                                    xdmf_command(app, c), bench_command(app, c)};
      });
}
