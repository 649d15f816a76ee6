// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/bench.hpp"

#include <omp.h>

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <numbers>

#include "common/error.hpp"

#include "dem/engine.hpp"
#include "dem/io/lammps_data.hpp"
#include "dem/scene/fill.hpp"
#include "dem/scene/params.hpp"

namespace ws::dem {
namespace {

/// The engine of a bench case, built from the scene's contact and time parameters; a
/// bed (no rotation, omega_rot = 0) or the sheared cell.
EngineSettings engine_settings(const scene::SceneParams& sp, simd::Level level) {
  EngineSettings es = scene::engine_settings(sp, scene::Stage::Shear);
  es.simd = level;
  return es;
}

/// Kinetic energy and mean overlap of the engine's current state (its last step's pairs).
template <class Law>
BedState bed_state(const Engine<Law>& e) {
  const PairStats st = e.stats();
  return {e.kinetic_energy(), st.contacts > 0 ? st.overlap_sum / static_cast<double>(st.contacts) : 0.0,
          static_cast<double>(st.contacts)};
}

template <class Law>
BenchResult time_engine(Engine<Law>& e, std::uint64_t steps, std::uint64_t warmup) {
  e.run(warmup);
  BenchResult r;
  r.kernel = e.simd_level();
  r.particles = e.particles().size();
  for (auto k : e.particles().kind) r.free_particles += k == Kind::Free;
  r.start = bed_state(e);
  const std::size_t builds0 = e.neighbours().builds;
  const double build_s0 = e.neighbours().build_seconds;
  double pair_sum = 0, contact_sum = 0, seam_sum = 0;
  const std::uint64_t chunk = std::max<std::uint64_t>(1, steps / 20);
  std::uint64_t done = 0;
  double seconds = 0;
  while (done < steps) {
    const std::uint64_t n = std::min(chunk, steps - done);
    const auto t0 = std::chrono::steady_clock::now();
    e.run(n);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    pair_sum += static_cast<double>(e.neighbours().pairs.size()) * n;  // sampled, outside the timing
    contact_sum += static_cast<double>(e.stats().contacts) * n;
    std::size_t seam = 0;
    for (const auto& q : e.neighbours().pairs) seam += q.image != 0;
    seam_sum += static_cast<double>(seam) * n;
    done += n;
  }
  r.end = bed_state(e);
  r.steps = steps;
  r.seconds = seconds;
  const double per_step = steps > 0 ? 1.0 / static_cast<double>(steps) : 0.0;
  r.pairs = pair_sum * per_step;
  r.contacts = contact_sum * per_step;
  r.seam_pairs = seam_sum * per_step;
  r.rebuilds = e.neighbours().builds - builds0;
  r.rebuild_seconds = e.neighbours().build_seconds - build_s0;
  return r;
}

}  // namespace

Particles replicate_wedge(const Particles& p, double phi, int k) {
  Particles out;
  out.reserve(p.size() * static_cast<std::size_t>(k));
  for (int c = 0; c < k; ++c) {
    const RotZ R = RotZ::angle(c * phi);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const auto j = out.add(R(p.pos[i]), p.radius[i], p.mass[i] / (4.0 / 3.0 * std::numbers::pi * std::pow(p.radius[i], 3)),
                             p.kind[i], p.group[i]);
      out.vel[j] = R(p.vel[i]);
      out.omega[j] = R(p.omega[i]);
    }
  }
  return out;
}

BenchResult run_bench(const config::Config& cfg, const std::optional<std::filesystem::path>& packing,
                      std::uint64_t steps, std::uint64_t warmup, int threads, int replicate, simd::Level level) {
  auto sp = scene::params_from(cfg);
  if (replicate < 1 || replicate * sp.geom.Phi > 2.0 * std::numbers::pi + 1e-9)
    throw InputError(fmt::format("--replicate {}: needs 1 <= K and K Phi <= 360 deg (Phi = {:g} deg)", replicate,
                                 sp.geom.Phi * 180.0 / std::numbers::pi));
  omp_set_num_threads(threads > 0 ? threads : omp_get_num_procs());
  const scene::Packing pk = packing ? scene::load_packing(*packing, cfg) : scene::make_packing(sp);
  Particles parts = replicate > 1 ? replicate_wedge(pk.particles, sp.geom.Phi, replicate) : pk.particles;
  sp.geom.Phi *= replicate;
  return std::visit(
      [&](const auto& law) {
        using Law = std::decay_t<decltype(law)>;
        Engine<Law> e(law, std::move(parts), Periodicity(sp.geom.Phi),
                      SmoothWalls{true, sp.geom.R_i, sp.geom.R_o, 0.0, sp.normal()}, engine_settings(sp, level));
        return time_engine(e, steps, warmup);
      },
      sp.contact);
}

BenchResult run_bed_bench(const config::Config& cfg, const std::filesystem::path& data, std::uint64_t steps,
                          int threads, simd::Level level) {
  auto sp = scene::params_from(cfg);
  sp.omega_rot = 0.0;  // a bed at rest: nothing turns
  const io::LammpsData d = io::read_lammps_data(data);
  const BedContainer c = bed_container(d, data);
  omp_set_num_threads(threads > 0 ? threads : omp_get_num_procs());
  return std::visit(
      [&](const auto& law) {
        using Law = std::decay_t<decltype(law)>;
        Engine<Law> e(law, io::particles_from(d), Periodicity(),
                      SmoothWalls{true, 0.0, c.radius, c.z_floor, sp.normal()}, engine_settings(sp, level));
        return time_engine(e, steps, 0);
      },
      sp.contact);
}

BedContainer bed_container(const io::LammpsData& d, const std::filesystem::path& data) {
  const double wx = d.hi.x - d.lo.x, wy = d.hi.y - d.lo.y;
  const double off = std::max(std::abs(d.lo.x + d.hi.x), std::abs(d.lo.y + d.hi.y));
  if (std::abs(wx - wy) > 1e-9 * wx || off > 1e-9 * wx)
    throw InputError(fmt::format("{}: the bed's box must be a square centred on the z axis (x [{:g}, {:g}], y [{:g}, {:g}]): "
                                 "its container is the cylinder inscribed in it",
                                 data.string(), d.lo.x, d.hi.x, d.lo.y, d.hi.y));
  return {0.5 * wx, d.lo.z};
}

}  // namespace ws::dem
