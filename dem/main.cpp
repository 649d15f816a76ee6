// SPDX-License-Identifier: GPL-3.0-or-later
// wetshear-dem: the DEM producer (docs/physics.md §4-6).
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <iostream>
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
  return ws::cli::guarded_main("wetshear-dem", [&]() -> int {
    CLI::App app{"wetshear-dem: discrete element simulations of wet granular materials in a split-bottom ring shear cell"};
    ws::cli::Verbosity verb;
    ws::cli::add_program_options(app, "wetshear-dem", verb);
    // --preset NAME: the scenes beside this binary (installed: PREFIX/share/wetshear/scenes), else the source tree's.
    const std::filesystem::path presets = ws::dem::preset_dir(ws::dem::self_path(argv[0]), WS_SOURCE_DIR);
    const std::string preset_help = "scene preset: " + ws::dem::preset_list(presets) + " (in " + presets.string() + ")";

    auto* schema_cmd = app.add_subcommand("schema", "print the scene configuration reference");
    bool markdown = false;
    schema_cmd->add_flag("--markdown", markdown, "Markdown table (as in docs/config-reference.md)");

    auto* run_cmd = app.add_subcommand("run", "run a scene file");
    std::string config_file, out_file;
    std::vector<std::string> sets;
    std::string run_preset, fill_preset;
    run_cmd->add_option("--config", config_file, "scene file (TOML); this or --preset is required")
        ->check(CLI::ExistingFile);
    run_cmd->add_option("--preset", run_preset, preset_help)
        ->excludes("--config");
    run_cmd->add_option("--set", sets, "override a key: --set contact.k=150 (repeatable)");
    run_cmd->add_option("--out", out_file, "run file (HDF5) to write")->required();
    std::string packing_file;
    bool no_resume = false;
    run_cmd->add_option("--packing", packing_file, "settled packing from `wetshear-dem fill` (else fill first)")
        ->check(CLI::ExistingFile);
    run_cmd->add_flag("--no-resume", no_resume, "ignore an existing checkpoint OUT.ckpt and start afresh");
    std::optional<double> memory_gib, disk_gib;  // run and fill: what to plan for instead of this machine's
    const auto add_resource_options = [&](CLI::App* cmd) {
      cmd->add_option("--memory", memory_gib, "memory to plan for, GiB (default: this machine's, or its cgroup limit); "
                                              "refused beforehand when the estimate exceeds it");
      cmd->add_option("--disk", disk_gib, "free disk space to plan for at the output, GiB (default: what is free)");
    };
    add_resource_options(run_cmd);
    std::int64_t ckpt_steps = 0;
    run_cmd->add_option("--checkpoint-steps", ckpt_steps,
                        "testing aid: checkpoint every N steps instead of every output.checkpoint_interval seconds");
    run_cmd->footer(fmt::format("\nSIGTERM or SIGINT: the run writes OUT.ckpt at the step it has reached and exits "
                                "with {0}; the same command resumes, bitwise as if uninterrupted (docs/cluster.md). "
                                "Before it computes (reading and checking its inputs) it exits with {0} at once, "
                                "nothing written.\n\n",
                                ws::dem::scene::kExitInterrupted) +
                    ws::scene_schema().help());

    auto* plan_cmd = app.add_subcommand(
        "plan", "what a run costs, as one JSON line: particles, steps, threads (for a scheduler's request, docs/cluster.md)");
    std::string plan_config, plan_packing, plan_preset;
    std::vector<std::string> plan_sets;
    plan_cmd->add_option("--config", plan_config, "scene file (TOML)")->check(CLI::ExistingFile);
    plan_cmd->add_option("--preset", plan_preset, preset_help)->excludes("--config");
    plan_cmd->add_option("--set", plan_sets, "override a key (repeatable)");
    bool plan_keys = false;
    plan_cmd->add_flag("--keys", plan_keys,
                       "also print every scene key as the run file's /parameters would hold it (\"keys\"), the "
                       "packing's SHA-256 (\"packing_sha256\") and the keys a fill of this scene records "
                       "(\"packing_keys\"): to match existing run and packing files to this run (pipelines/share.py)");
    plan_cmd->add_option("--packing", plan_packing, "settled packing (else the counts are estimated from the scene)")
        ->check(CLI::ExistingFile);

    auto* fill_cmd = app.add_subcommand("fill", "fill and settle the cell; write the packing that runs start from");
    std::string fill_config, fill_out;
    std::vector<std::string> fill_sets;
    fill_cmd->add_option("--config", fill_config, "scene file (TOML); this or --preset is required")
        ->check(CLI::ExistingFile);
    fill_cmd->add_option("--preset", fill_preset, preset_help)
        ->excludes("--config");
    fill_cmd->add_option("--set", fill_sets, "override a key (repeatable)");
    fill_cmd->add_option("--out", fill_out, "packing file (HDF5) to write")->required();
    add_resource_options(fill_cmd);

    auto* contact_cmd = app.add_subcommand(
        "contact", "two-particle scene: force-overlap loop of a contact law as CSV (delta,force,phase) on stdout");
    ws::dem::TwoParticleOptions tp;
    std::string kc_text = "1.0";
    contact_cmd->add_option("--model", tp.model, "dry | liquid | linear")->capture_default_str();
    contact_cmd->add_option("--diameter", tp.diameter, "sphere diameter [m]")->capture_default_str();
    contact_cmd->add_option("--vb-nl", tp.vb_nl, "liquid bridge volume [nl]")->capture_default_str();
    contact_cmd->add_option("--gamma", tp.gamma, "surface tension [N/m]")->capture_default_str();
    contact_cmd->add_option("--theta-deg", tp.theta_deg, "contact angle [deg]")->capture_default_str();
    contact_cmd->add_option("--kc", kc_text, "linear model adhesive stiffness [N/m], inf allowed")->capture_default_str();
    contact_cmd->add_option("--fmax", tp.fmax, "linear model f_max [N] (default: the liquid f_max for --gamma)");
    contact_cmd->add_option("--k", tp.k, "normal stiffness [N/m]")->capture_default_str();
    contact_cmd->add_option("--gamma0", tp.gamma0, "normal damping [kg/s]")->capture_default_str();
    contact_cmd->add_option("--speed", tp.speed, "relative speed [m/s]")->capture_default_str();
    contact_cmd->add_option("--rows", tp.rows_per_phase, "rows per phase (>= 200)")->capture_default_str();

    auto* cg_cmd = app.add_subcommand(
        "cg", "recompute the coarse-grained fields of a run that kept its snapshots (output.keep_snapshots = true)");
    std::string cg_run, cg_out, cg_window, cg_kernel = "gaussian";
    double cg_width = 1.0;
    cg_cmd->add_option("run", cg_run, "complete run file (HDF5)")->required()->check(CLI::ExistingFile);
    cg_cmd->add_option("--width", cg_width, "kernel width w in units of d_p")->capture_default_str();
    cg_cmd->add_option("--kernel", cg_kernel, "gaussian | lucy")->capture_default_str();
    cg_cmd->add_option("--window", cg_window, "averaging window t0,t1 in s (time since the rotation started)")
        ->required();
    cg_cmd->add_option("--out", cg_out, "output file (default RUN.cg-w<W>.h5)");

    auto* xdmf_cmd = app.add_subcommand(
        "xdmf", "write the XDMF sidecar RUN.h5.xmf that opens a run file's /fields in ParaView (run and cg write it)");
    std::string xdmf_run;
    int xdmf_revolve = 0;
    xdmf_cmd->add_option("run", xdmf_run, "complete run file or cg output (HDF5)")->required()->check(CLI::ExistingFile);
    xdmf_cmd->add_option("--revolve", xdmf_revolve,
                         "also RUN.h5.revolved.vts: the fields swept over the wedge angle, N angular nodes (3-D grid)");

    auto* bench_cmd = app.add_subcommand("bench", "throughput of the sheared split-bottom cell (particle-steps/s)");
    std::string bench_preset = "paper", bench_config, bench_packing, bench_model = "liquid";
    std::vector<std::string> bench_sets;
    std::uint64_t bench_steps = 2000, bench_warmup = 200;
    int bench_threads = 1;
    bench_cmd->add_option("--preset", bench_preset, preset_help)
        ->capture_default_str();
    bench_cmd->add_option("--config", bench_config, "scene file instead of a preset")->check(CLI::ExistingFile);
    bench_cmd->add_option("--set", bench_sets, "override a key (repeatable)");
    bench_cmd->add_option("--model", bench_model, "dry | liquid | linear")->capture_default_str();
    bench_cmd->add_option("--packing", bench_packing, "settled packing of the scene (else filled first)")
        ->check(CLI::ExistingFile);
    bench_cmd->add_option("--steps", bench_steps, "timed steps")->capture_default_str();
    bench_cmd->add_option("--warmup", bench_warmup, "steps before timing")->capture_default_str();
    bench_cmd->add_option("--threads", bench_threads, "OpenMP threads")->capture_default_str();
    bool bench_fast = false;
    bench_cmd->add_flag("--fast", bench_fast, "fast mode: run.deterministic = false (per-thread force sums)");
    std::string bench_bed;
    bench_cmd->add_option("--bed", bench_bed,
                          "peer benchmark: the grains of a LAMMPS write_data file in a cylinder on a floor (no shear, no "
                          "warm-up; docs/performance.md)")
        ->check(CLI::ExistingFile);
    std::string bench_simd = "auto";
    bench_cmd->add_option("--simd", bench_simd,
                          "pair loop: auto (WETSHEAR_SIMD, else the widest vector level), scalar, sse2, avx2, avx512")
        ->capture_default_str();
    bool bench_params = false;
    bench_cmd->add_flag("--params", bench_params,
                        "print the scene's contact and time parameters (and the particle count of --packing) and exit");
    int bench_replicate = 1;
    bench_cmd->add_option("--replicate", bench_replicate,
                          "copy the periodic wedge K times around the axis (K times the particles)")
        ->capture_default_str();

    if (const int rc = ws::cli::parse<CLI::ParseError>("wetshear-dem", app, argc, argv); rc >= 0) return rc;

    // run and fill need a scene: without one the paper scene's defaults would run (~10 h).
    const auto scene_of = [&](const std::string& cmd, const std::string& config, const std::string& preset) {
      if (!config.empty()) return std::filesystem::path(config);
      if (preset.empty())
        throw ws::InputError(cmd + ": give the scene with --config FILE or --preset NAME (" +
                             ws::dem::preset_list(presets) + "); there is no default scene");
      return ws::dem::preset_path(preset, presets);
    };

    // -v: what a run or fill will do, before it starts.
    const auto describe = [](const ws::config::Config& cfg, const std::filesystem::path& scene) {
      const auto sp = ws::dem::scene::params_from(cfg);
      std::cerr << fmt::format("scene {} ({}): dt = {:.4g} s = {:.3g} t_col, {:.0f} steps to t_end = {:g} s; "
                               "d_p = {:g} m, wedge {:.4g} rad, contact.model = {}\n",
                               scene.string(), cfg.str("scene.name"), sp.dt, sp.dt / sp.t_col,
                               std::ceil(sp.t_end / sp.dt), sp.t_end, sp.d_p, sp.geom.Phi, cfg.str("contact.model"));
    };

    if (*schema_cmd) {
      if (markdown) {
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
    }
    if (*bench_cmd) {
      const std::filesystem::path scene = scene_of("bench", bench_config, bench_preset);
      bench_sets.push_back("contact.model=" + bench_model);
      if (bench_fast) bench_sets.push_back("run.deterministic=false");
      const auto cfg = ws::scene_schema().load(scene, bench_sets);
      if (bench_params) {
        const auto sp = ws::dem::scene::params_from(cfg);
        std::cout << fmt::format("k={:.17g} kt={:.17g} gamma0={:.17g} gammat={:.17g} mu={:.17g} dt={:.17g} t_col={:.17g} "
                                 "skin={:.17g} d_p={:.17g} d_min={:.17g} d_max={:.17g} density={:.17g} g={:.17g} "
                                 "mass_mean={:.17g}",
                                 sp.normal().k, sp.tangential().kt, sp.normal().gamma0, sp.tangential().gammat, sp.tangential().mu,
                                 sp.dt, sp.t_col, sp.skin, sp.d_p, sp.d_min, sp.d_max, sp.rho, ws::kGravity,
                                 sp.mass_mean());
        if (!bench_packing.empty())
          std::cout << fmt::format(" particles={}", ws::dem::scene::load_packing(bench_packing, cfg).particles.size());
        std::cout << "\n";
        return 0;
      }
      const bool bed = !bench_bed.empty();
      if (bed && (!bench_packing.empty() || bench_replicate != 1))
        throw ws::InputError("--bed: takes neither --packing nor --replicate (the bed file is the packing)");
      const auto r = bed ? ws::dem::run_bed_bench(cfg, bench_bed, bench_steps, bench_threads, ws::dem::simd::parse(bench_simd, "--simd"))
                         : ws::dem::run_bench(cfg, bench_packing.empty() ? std::nullopt
                                                                         : std::optional<std::filesystem::path>(bench_packing),
                                              bench_steps, bench_warmup, bench_threads, bench_replicate,
                                              ws::dem::simd::parse(bench_simd, "--simd"));
      std::cout << fmt::format("scene={} replicate={} mode={} ", bed ? "bed" : "cell", bench_replicate,
                               bench_fast ? "fast" : "deterministic");
      std::cout << fmt::format("model={} threads={} particles={} free={} steps={} seconds={:.4g} rebuilds={} "
                               "contacts_per_particle={:.3f} seam_pair_fraction={:.4f} kernel={}\n",
                               bench_model, bench_threads, r.particles, r.free_particles, r.steps, r.seconds,
                               r.rebuilds, r.contacts / r.particles, r.pairs > 0 ? r.seam_pairs / r.pairs : 0.0,
                               ws::dem::simd::name(r.kernel));
      std::cout << fmt::format("ke_start={:.10e} mean_overlap_start={:.10e} contacts_start={:g} ke_end={:.10e} "
                               "mean_overlap_end={:.10e} contacts_end={:g}\n",
                               r.start.kinetic_energy, r.start.mean_overlap, r.start.contacts, r.end.kinetic_energy,
                               r.end.mean_overlap, r.end.contacts);
      std::cout << fmt::format("rebuilds_per_1000_steps={:.4g} rebuild_share={:.4f}\n", r.rebuilds_per_1000_steps(),
                               r.seconds > 0 ? r.rebuild_seconds / r.seconds : 0.0);
      std::cout << fmt::format("particle_steps_per_s={:.6g} contact_updates_per_s={:.6g} pairs_per_particle={:.4g}\n",
                               r.particle_steps_per_s(), r.contact_updates_per_s(), r.pairs_per_particle());
      return 0;
    }
    if (*cg_cmd) {
      const auto [t0, t1] = parse_window(cg_window);
      std::vector<std::string> errors;
      check_like_key(errors, "--width", cg_width, "cg.width");
      if (!errors.empty()) throw ws::InputError(errors);
      double d_p = 0;
      {
        const ws::h5::Reader reader(cg_run);
        if (!reader.root().has("parameters") || !reader.root().open_group("parameters").has_attr("d_p"))
          throw ws::InputError(cg_run + ": not a run file of `wetshear-dem run` (no /parameters with d_p)");
        d_p = reader.root().open_group("parameters").attr_real("d_p");
      }
      ws::dem::cg::Options o;
      o.kernel = ws::dem::cg::kernel_from_name(cg_kernel);
      o.width = cg_width * d_p;
      o.wedge_angle = 0.0;  // from the run's /parameters
      if (cg_out.empty()) {
        std::string stem = cg_run;
        if (stem.ends_with(".h5")) stem.resize(stem.size() - 3);
        cg_out = fmt::format("{}.cg-w{:g}.h5", stem, cg_width);
      }
      const ws::OutputLock lock("--out", cg_out, {cg_run}, {ws::dem::io::xdmf_path(cg_out)});
      ws::dem::cg::recompute(cg_run, o, t0, t1, cg_out);
      const auto xmf = ws::dem::io::write_fields_xdmf(cg_out);
      if (!verb.quiet) std::cerr << "wrote " << cg_out << " and " << xmf.string() << "\n";
      return 0;
    }
    if (*xdmf_cmd) {
      // Every check before the first file is written: the node count, the wedge angle, the paths.
      if (xdmf_revolve) ws::dem::io::check_revolved_vts(xdmf_run, xdmf_revolve);
      const ws::OutputLock lock("RUN.xmf", ws::dem::io::xdmf_path(xdmf_run), {xdmf_run});
      std::optional<ws::OutputLock> lock_vts;
      if (xdmf_revolve) lock_vts.emplace("RUN.revolved.vts", ws::dem::io::revolved_vts_path(xdmf_run),
                                         std::vector<std::filesystem::path>{xdmf_run});
      std::string wrote = ws::dem::io::write_fields_xdmf(xdmf_run).string();
      if (xdmf_revolve) wrote += " and " + ws::dem::io::write_revolved_vts(xdmf_run, xdmf_revolve).string();
      if (!verb.quiet) std::cerr << "wrote " << wrote << "\n";
      return 0;
    }
    if (*contact_cmd) {
      char* end = nullptr;
      tp.kc = std::strtod(kc_text.c_str(), &end);
      if (end == kc_text.c_str() || *end != '\0') throw ws::InputError("--kc " + kc_text + ": expected a number in N/m or inf");
      std::vector<std::string> errors;
      check_like_choice(errors, "--model", tp.model, "contact.model");
      check_like_key(errors, "--diameter", tp.diameter, "particles.d_mean");
      check_like_key(errors, "--k", tp.k, "contact.k");
      check_like_key(errors, "--gamma0", tp.gamma0, "contact.gamma0");
      check_like_key(errors, "--vb-nl", tp.vb_nl, "liquid.vb_nl");
      check_like_key(errors, "--gamma", tp.gamma, "liquid.gamma");
      check_like_key(errors, "--theta-deg", tp.theta_deg, "liquid.theta_deg");
      check_like_key(errors, "--kc", tp.kc, "linear.kc");
      if (contact_cmd->count("--fmax")) check_like_key(errors, "--fmax", tp.fmax, "linear.fmax");
      if (!errors.empty()) throw ws::InputError(errors);
      const auto res = ws::dem::run_two_particle(tp);
      std::cout << "delta,force,phase\n";
      for (const auto& r : res.rows)
        std::cout << fmt::format("{:.10e},{:.10e},{}\n", r.delta, r.force, r.approach ? "approach" : "separate");
      std::cerr << fmt::format("adhesive_energy_J={:.10e}\n", res.adhesive_energy);
      std::cerr << fmt::format("f_max_N={:.10e} rupture_distance_m={:.10e}\n", res.f_max, res.rupture_distance);
      return 0;
    }
    if (*run_cmd) {
      const std::filesystem::path run_scene = scene_of("run", config_file, run_preset);
      const auto cfg = ws::scene_schema().load(run_scene, sets);
      if (verb.verbose) describe(cfg, run_scene);
      if (ckpt_steps < 0) throw ws::InputError(fmt::format("--checkpoint-steps {}: allowed >= 0 (0: by wall time)", ckpt_steps));
      const bool box = cfg.str("scene.type") == "shear-box";  // the run's dispatch by scene type
      if (box && !packing_file.empty())
        throw ws::InputError("--packing: the shear box (scene.type = \"shear-box\") makes its own start; give no packing");
      std::vector<std::filesystem::path> inputs{run_scene};
      if (!packing_file.empty()) inputs.emplace_back(packing_file);
      const ws::OutputLock lock("--out", out_file, inputs, ws::dem::scene::run_sidecars(out_file));
      ws::dem::scene::check_resources(cfg, packing_file.empty() ? std::nullopt : std::optional<std::filesystem::path>(packing_file),
                                      out_file, false, memory_gib, disk_gib);
      ws::dem::scene::RunOptions ro;
      ro.out = out_file;
      if (!packing_file.empty()) ro.packing = packing_file;
      ro.resume = !no_resume;
      ro.progress = !verb.quiet;
      ro.checkpoint_every_steps = static_cast<std::uint64_t>(ckpt_steps);
      const auto status = box ? ws::dem::scene::run_shear_box(cfg, ro) : ws::dem::scene::run_split_bottom(cfg, ro);
      if (status == ws::dem::scene::RunStatus::Interrupted) return ws::dem::scene::kExitInterrupted;
      return 0;
    }
    if (*plan_cmd) {
      if (!plan_preset.empty()) plan_config = ws::dem::preset_path(plan_preset, presets).string();
      const auto cfg = ws::scene_schema().load(
          plan_config.empty() ? std::nullopt : std::optional<std::filesystem::path>(plan_config), plan_sets);
      if (cfg.str("scene.type") == "shear-box")
        throw ws::InputError("scene.type = \"shear-box\": `plan` estimates the split-bottom cell only (the box's steps: "
                             "box.strain over the shear rate of E57 and time.dt_over_tcol)");
      const auto p = ws::dem::scene::plan_run(
          cfg, plan_packing.empty() ? std::nullopt : std::optional<std::filesystem::path>(plan_packing));
      std::string keys;
      if (plan_keys)
        keys = fmt::format(", \"keys\": {}, \"packing_sha256\": \"{}\", \"packing_keys\": {}",
                           ws::dem::scene::scene_keys_json(cfg).dump(),
                           plan_packing.empty() ? std::string(ws::dem::scene::kNoPacking) : ws::sha256_file(plan_packing),
                           nlohmann::json(ws::dem::scene::fingerprint(cfg, &ws::dem::scene::defines_packing)).dump());
      std::cout << fmt::format(
          "{{\"free\": {}, \"wall\": {}, \"particles_from\": \"{}\", \"steps\": {}, \"fill_free\": {}, "
          "\"fill_steps_max\": {}, \"threads\": {}, \"checkpoint_interval_s\": {}{}}}\n",
          p.free, p.wall, p.from_packing ? "packing" : "estimate", p.steps, p.fill_free, p.fill_steps_max, p.threads,
          p.checkpoint_interval, keys);
      return 0;
    }
    if (*fill_cmd) {
      const std::filesystem::path fill_scene = scene_of("fill", fill_config, fill_preset);
      const auto cfg = ws::scene_schema().load(fill_scene, fill_sets);
      if (verb.verbose) describe(cfg, fill_scene);
      if (cfg.str("scene.type") == "shear-box")
        throw ws::InputError("scene.type = \"shear-box\": the shear box makes its own start in `run`; fill is for the "
                             "split-bottom cell");
      const ws::OutputLock lock("--out", fill_out, {fill_scene});
      ws::dem::scene::check_resources(cfg, std::nullopt, fill_out, true, memory_gib, disk_gib);
      ws::dem::scene::fill_split_bottom(cfg, fill_out, !verb.quiet);
    }
    return 0;
  });
}
