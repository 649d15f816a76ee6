// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/scene/fill.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <unordered_map>

#include "common/error.hpp"
#include "common/h5.hpp"
#include "dem/engine.hpp"
#include "dem/io/state_io.hpp"

namespace ws::dem::scene {
namespace {
constexpr double kPi = std::numbers::pi;
constexpr long kMaxInsertTries = 1000000;

/// The wedge's floor area [m^2].
double floor_area(const CellGeometry& g) { return 0.5 * g.Phi * (g.R_o * g.R_o - g.R_i * g.R_i); }

/// Spatial hash for random sequential addition (cells of the largest diameter, which is
/// also the largest centre distance of an overlap).
class SpatialHash {
 public:
  /// r_min: the smallest distance from the axis of any sphere; sets the images to test.
  SpatialHash(double cell, const Periodicity& per, double r_min)
      : inv_(1.0 / cell), per_(per), images_(per.images_needed(r_min, cell)) {
    if (images_ > per.max_images())  // params_from refuses such wedges
      throw std::logic_error(fmt::format("fill: a {:.4g} deg wedge needs more periodic images at r = {:.4g} m than are "
                                         "valid (m Phi < 180 deg, docs/physics.md §4.1)", per.angle() * 180.0 / kPi, r_min));
  }
  void insert(const Vec3& x, double r) {
    pos_.push_back(x);
    rad_.push_back(r);
    cells_[key(x)].push_back(static_cast<std::uint32_t>(pos_.size() - 1));
  }
  /// No overlap with any stored sphere, nor with its images +-1..+-m across the seam (docs/physics.md
  /// §4.1; the nearest copy of a sphere lies within one sector, so +-1 decide).
  bool free(const Vec3& x, double r) const {
    if (!free_direct(x, r)) return false;
    for (int s = 1; s <= images_; ++s)
      if (!free_direct(per_.rotation(s)(x), r) || !free_direct(per_.rotation(-s)(x), r)) return false;
    return true;
  }

 private:
  bool free_direct(const Vec3& x, double r) const {
    const auto c = coords(x);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(pack(c[0] + dx, c[1] + dy, c[2] + dz));
          if (it == cells_.end()) continue;
          for (auto k : it->second) {
            const double s = r + rad_[k];
            if (norm2(pos_[k] - x) < s * s) return false;
          }
        }
    return true;
  }
  std::array<long, 3> coords(const Vec3& x) const {
    return {static_cast<long>(std::floor(x.x * inv_)), static_cast<long>(std::floor(x.y * inv_)),
            static_cast<long>(std::floor(x.z * inv_))};
  }
  static std::int64_t pack(long a, long b, long c) {
    return ((static_cast<std::int64_t>(a) + (1 << 20)) << 42) | ((static_cast<std::int64_t>(b) + (1 << 20)) << 21) |
           (static_cast<std::int64_t>(c) + (1 << 20));
  }
  std::int64_t key(const Vec3& x) const {
    const auto c = coords(x);
    return pack(c[0], c[1], c[2]);
  }
  double inv_;
  Periodicity per_;
  int images_;
  std::vector<Vec3> pos_;
  std::vector<double> rad_;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells_;
};

}  // namespace

Particles build_walls(const SceneParams& sp, std::uint64_t seed) {
  const auto& g = sp.geom;
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Periodicity per(g.Phi);
  SpatialHash hash(sp.d_max, per, g.R_i);
  Particles p;
  auto diameter = [&] { return sp.d_min + (sp.d_max - sp.d_min) * u(rng); };
  const double a_mean = kPi * 0.25 * sp.d_p * sp.d_p;  // projected area of a mean particle
  auto place = [&](double area, auto&& sample) {
    const long attempts = static_cast<long>(30.0 * area / a_mean) + 100;
    for (long k = 0; k < attempts; ++k) {
      const double r = 0.5 * diameter();
      const auto [x, kind, group] = sample(r);
      if (!hash.free(x, r)) continue;
      hash.insert(x, r);
      p.add(x, r, sp.rho, kind, group);
    }
  };
  const double z_top = g.H + 2.0 * sp.d_max;  // the shells reach above the free surface
  // Outer cylinder shell: rotates with the outer part.
  place(g.Phi * g.R_o * z_top, [&](double) {
    const double phi = g.Phi * u(rng), z = z_top * u(rng);
    return std::tuple{Vec3{g.R_o * std::cos(phi), g.R_o * std::sin(phi), z}, Kind::Rotating, std::uint8_t{kOuter}};
  });
  // Inner cylinder shell: static.
  if (g.R_i > 0)
    place(g.Phi * g.R_i * z_top, [&](double) {
      const double phi = g.Phi * u(rng), z = z_top * u(rng);
      return std::tuple{Vec3{g.R_i * std::cos(phi), g.R_i * std::sin(phi), z}, Kind::Fixed, std::uint8_t{kInner}};
    });
  // Bottom: split at R_s.
  place(floor_area(g), [&](double) {
    const double r = std::sqrt(g.R_i * g.R_i + u(rng) * (g.R_o * g.R_o - g.R_i * g.R_i));
    const double phi = g.Phi * u(rng);
    const bool outer = r > g.R_s;
    return std::tuple{Vec3{r * std::cos(phi), r * std::sin(phi), 0.0}, outer ? Kind::Rotating : Kind::Fixed,
                      std::uint8_t{outer ? kOuter : kInner}};
  });
  return p;
}

double bed_height(const Particles& p, const SceneParams& sp) {
  // Columns of 2 d_p x 2 d_p in (r, r phi); the top of the highest free particle in each.
  const auto& g = sp.geom;
  const double w = 2.0 * sp.d_p;
  const double r0 = g.R_i + 2 * sp.d_max, r1 = g.R_o - 2 * sp.d_max;  // away from the shells
  std::unordered_map<long, double> top;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.is_free(i)) continue;
    const double r = std::hypot(p.pos[i].x, p.pos[i].y);
    if (r < r0 || r > r1) continue;
    double phi = std::atan2(p.pos[i].y, p.pos[i].x);
    if (phi < 0) phi += 2 * kPi;
    const long a = static_cast<long>((r - r0) / w), b = static_cast<long>(phi * r / w);
    const long key = a * 100000 + b;
    const double t = p.pos[i].z + p.radius[i];
    auto it = top.find(key);
    if (it == top.end() || t > it->second) top[key] = t;
  }
  if (top.empty()) return 0.0;
  double s = 0;
  for (const auto& [k, t] : top) s += t;
  return s / static_cast<double>(top.size());
}

double bulk_solid_fraction(const Particles& p, const SceneParams& sp) {
  const auto& g = sp.geom;
  // Away from the rough shells (2 d_p) and from the bottom and the surface (1.5 d_p).
  const double r0 = g.R_i + 2 * sp.d_p, r1 = g.R_o - 2 * sp.d_p;
  const double z0 = 1.5 * sp.d_p, z1 = g.H - 1.5 * sp.d_p;
  if (r1 <= r0 || z1 <= z0) return 0.0;
  double vol = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.is_free(i)) continue;
    const double r = std::hypot(p.pos[i].x, p.pos[i].y);
    if (r < r0 || r > r1 || p.pos[i].z < z0 || p.pos[i].z > z1) continue;
    vol += 4.0 / 3.0 * kPi * std::pow(p.radius[i], 3);
  }
  return vol / (0.5 * g.Phi * (r1 * r1 - r0 * r0) * (z1 - z0));
}

std::size_t shell_wall_estimate(const SceneParams& sp) {
  const auto& g = sp.geom;
  const double v_mean = sp.mean_volume();
  const double z_top = g.H + 2.0 * sp.d_max;
  const double shells = g.Phi * (g.R_o + g.R_i) * z_top * sp.d_p + floor_area(g) * sp.d_p;
  return static_cast<std::size_t>(std::ceil(0.60 * shells / v_mean));
}

std::size_t insert_count(const SceneParams& sp) {
  // A settled bed of solid fraction ~0.6 up to H, plus 10 % that the trim removes again so the
  // surface is flat at H.
  const auto& g = sp.geom;
  return static_cast<std::size_t>(std::ceil(1.10 * 0.60 * floor_area(g) * g.H / sp.mean_volume()));
}

namespace {

/// Height [m] of `count` particles inserted loosely (solid fraction 0.25) over the floor.
double loose_height(const SceneParams& sp, std::size_t count) {
  return count * sp.mean_volume() / (0.25 * floor_area(sp.geom));
}
/// Free-fall time [s] from the top of such a column inserted from z0 up: the least settling time.
double fall_time(const SceneParams& sp, std::size_t count, double z0) {
  return std::sqrt(2.0 * (z0 + loose_height(sp, count)) / kGravity);
}

/// Insert `count` free particles without overlap into a loose region (solid fraction ~0.25)
/// between z_lo and z_lo + height. Each diameter is drawn once and kept until a free spot is
/// found, so the accepted sizes follow the distribution (retrying with a new diameter would
/// favour small ones).
void insert_free(const SceneParams& sp, const Periodicity& per, std::mt19937_64& rng, Particles& parts,
                 std::size_t count, double z_lo) {
  const auto& g = sp.geom;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (!std::isfinite(z_lo))
    throw UnphysicalState(fmt::format("fill: the settled bed has no finite height (z = {}); the settling diverged", z_lo));
  SpatialHash hash(sp.d_max, per, g.R_i);
  for (std::size_t i = 0; i < parts.size(); ++i) hash.insert(parts.pos[i], parts.radius[i]);
  double height = loose_height(sp, count);
  for (std::size_t k = 0; k < count; ++k) {
    const double r = 0.5 * (sp.d_min + (sp.d_max - sp.d_min) * u(rng));
    // Free spheres also clear their own copies in a narrow wedge (wall particles need not:
    // no force acts between wall particles); params_from makes sure the largest fits.
    const double r_lo = std::max(g.R_i + r, per.clear_of_own_images(r));
    if (!(r_lo < g.R_o - r))
      throw std::logic_error(fmt::format("fill: a sphere of radius {:.4g} m fits nowhere in the wedge", r));
    for (long tries = 0;; ++tries) {
      if (tries > 0 && tries % 20000 == 0) height *= 1.2;  // crowded: use a taller region
      // The region grows 1.2x every 20000 tries, so a finite bed always leaves room: this
      // many tries (a region 9000x taller) means the bed itself is broken (NaN heights).
      if (tries >= kMaxInsertTries)
        throw UnphysicalState(fmt::format("fill: no free place for particle {} of {} after {} tries above z = {} m",
                                          k + 1, count, tries, z_lo));
      const double rr = std::sqrt(std::pow(r_lo, 2) + u(rng) * (std::pow(g.R_o - r, 2) - std::pow(r_lo, 2)));
      const double phi = g.Phi * u(rng);
      const Vec3 x{rr * std::cos(phi), rr * std::sin(phi), z_lo + r + u(rng) * height};
      if (!hash.free(x, r)) continue;
      hash.insert(x, r);
      parts.add(x, r, sp.rho, Kind::Free, kBulk);
      break;
    }
  }
}

/// Settle with the dry law (packings are shared by runs that differ in adhesion) until the
/// kinetic energy per particle is below fill.ke_threshold (after t_min at least) or fill.t_max;
/// the time spent and a hit cap go into pk. Returns the particles at rest.
Particles settle(const SceneParams& sp, const Periodicity& per, Particles parts, double t_min, const std::string& stage,
                 const ProgressFn& progress, Packing& pk) {
  const EngineSettings es = engine_settings(sp, Stage::Settle);
  const SmoothWalls walls{true, sp.geom.R_i, sp.geom.R_o, 0.0, sp.normal()};
  const double e_ref = sp.mass_mean() * kGravity * sp.d_p;
  Engine<DryContact> e(DryContact{sp.normal(), sp.tangential(), {}}, std::move(parts), per, walls, es);
  std::size_t nfree = 0;
  for (auto k : e.particles().kind) nfree += k == Kind::Free;
  for (;;) {
    e.run(500);
    const double ke = e.kinetic_energy() / static_cast<double>(std::max<std::size_t>(nfree, 1));
    if (!std::isfinite(ke) || !std::isfinite(e.time()))
      throw UnphysicalState(fmt::format("fill ({}): the kinetic energy per particle became {} J at t = {} s; the "
                                        "parameters do not give a stable settling", stage, ke, e.time()));
    if (progress) progress(stage, pk.settle_time + e.time());
    if (e.time() >= t_min && ke < sp.ke_threshold * e_ref) break;
    if (e.time() >= sp.fill_t_max) {
      pk.hit_cap = true;
      break;
    }
  }
  pk.settle_time += e.time();
  Particles out = e.particles();
  for (std::size_t i = 0; i < out.size(); ++i) {
    out.vel[i] = out.kind[i] == Kind::Free ? Vec3{} : out.vel[i];
    out.omega[i] = Vec3{};
  }
  return out;
}

/// fill.walls = "shells" (§4.1's other way): a bed settled with smooth walls only in a cell
/// larger by half a mean diameter at each boundary (R_o + d_p/2, R_i - d_p/2, the floor d_p/2
/// lower) up to the shells' top H + 2 d_max; the particles whose centre lies within one mean
/// diameter of those boundaries are kept as the fixed shells (outer cylinder: rotating; inner:
/// static; bottom: split at R_s), the rest deleted. The shells' centres then straddle R_o, R_i
/// and the floor as the RSA walls' do, one jammed layer thick instead of one RSA layer.
Particles build_shell_walls(const SceneParams& sp, const ProgressFn& progress, Packing& pk) {
  const auto& g = sp.geom;
  const double h = 0.5 * sp.d_p;
  const double z_top = g.H + 2.0 * sp.d_max;  // as the RSA shells
  SceneParams big = sp;
  big.geom.R_o = g.R_o + h;
  big.geom.R_i = g.R_i > 0.0 ? std::max(0.0, g.R_i - h) : 0.0;
  big.geom.H = z_top + h;  // in the big cell's frame, whose floor is h below this cell's
  std::mt19937_64 rng(sp.seed ^ 0x5be11c0de5ULL);  // not the bulk's stream: the RSA path is unchanged
  const Periodicity per(g.Phi);
  Particles bed;
  const std::size_t count = insert_count(big);
  insert_free(big, per, rng, bed, count, sp.d_max);
  bed = settle(big, per, std::move(bed), fall_time(big, count, 0.0), "settling the wall shells", progress, pk);
  Particles walls;
  for (std::size_t i = 0; i < bed.size(); ++i) {
    const Vec3 x{bed.pos[i].x, bed.pos[i].y, bed.pos[i].z - h};  // into this cell's frame
    if (x.z > z_top) continue;
    const double r = std::hypot(x.x, x.y);
    if (big.geom.R_o - r < sp.d_p) {
      walls.add(x, bed.radius[i], sp.rho, Kind::Rotating, kOuter);
    } else if (g.R_i > 0.0 && r - big.geom.R_i < sp.d_p) {
      walls.add(x, bed.radius[i], sp.rho, Kind::Fixed, kInner);
    } else if (x.z + h < sp.d_p) {
      const bool outer = r > g.R_s;
      walls.add(x, bed.radius[i], sp.rho, outer ? Kind::Rotating : Kind::Fixed, outer ? kOuter : kInner);
    }
  }
  return walls;
}

}  // namespace

Packing make_packing(const SceneParams& sp, const ProgressFn& progress) {
  const auto& g = sp.geom;
  std::mt19937_64 rng(sp.seed);
  Packing pk;
  Particles p = sp.fill_walls == "shells" ? build_shell_walls(sp, progress, pk) : build_walls(sp, sp.seed);
  const std::size_t n_wall = p.size();
  const double v_mean = sp.mean_volume();
  const double area = floor_area(g);
  const std::size_t n_target = insert_count(sp);
  const Periodicity per(g.Phi);
  insert_free(sp, per, rng, p, n_target, sp.d_max);
  p = settle(sp, per, std::move(p), fall_time(sp, n_target, sp.d_max), "settling", progress, pk);
  // Top up if the settled bed stays below H (denser packing than estimated).
  for (int round = 0; round < 3; ++round) {
    const double h = bed_height(p, sp);
    if (h >= g.H + 0.5 * sp.d_p) break;
    const auto extra = static_cast<std::size_t>(std::ceil(0.65 * area * (g.H + sp.d_p - h) / v_mean)) + 1;
    insert_free(sp, per, rng, p, extra, h + sp.d_max);
    p = settle(sp, per, std::move(p), fall_time(sp, extra, 0.0), "settling (top-up)", progress, pk);
  }
  // Trim: remove free particles reaching above H, then let the rest come to rest again.
  std::vector<bool> drop(p.size(), false);
  for (std::size_t i = 0; i < p.size(); ++i) drop[i] = p.is_free(i) && p.pos[i].z + p.radius[i] > g.H;
  p.remove_if(drop);
  p = settle(sp, per, std::move(p), 0.02, "settling after trim", progress, pk);
  pk.bed_height = bed_height(p, sp);
  pk.solid_fraction = bulk_solid_fraction(p, sp);
  pk.n_wall = n_wall;
  pk.n_free = p.size() - n_wall;
  pk.particles = std::move(p);
  return pk;
}

void write_packing_info(h5::Group& g, const Packing& pk) {
  g.attr("bed_height", pk.bed_height, "m");
  g.attr("solid_fraction", pk.solid_fraction, "1");
  g.attr("settle_time", pk.settle_time, "s");
  g.attr("hit_cap", static_cast<long long>(pk.hit_cap));
  g.attr("n_free", static_cast<long long>(pk.n_free));
  g.attr("n_wall", static_cast<long long>(pk.n_wall));
}

void read_packing_info(const h5::Group& g, Packing& pk) {
  pk.bed_height = g.attr_real("bed_height");
  pk.solid_fraction = g.attr_real("solid_fraction");
  pk.settle_time = g.attr_real("settle_time");
  pk.hit_cap = g.attr_int("hit_cap") != 0;
  pk.n_free = static_cast<std::size_t>(g.attr_int("n_free"));
  pk.n_wall = static_cast<std::size_t>(g.attr_int("n_wall"));
}

void save_packing(const std::filesystem::path& path, const Packing& pk, const config::Config& cfg, double cpu_s,
                  double wall_s) {
  h5::Writer w(path);
  auto& root = w.root();
  root.attr("kind", "wetshear settled packing");
  if (cpu_s >= 0.0) root.attr("cpu_time", cpu_s, "s");
  if (wall_s >= 0.0) root.attr("wall_time", wall_s, "s");
  root.attr("packing_keys", fingerprint(cfg, &defines_packing));
  write_packing_info(root, pk);
  auto g = root.create_group("particles");
  io::write_particles(g, pk.particles);
  w.commit();
}

Packing load_packing(const std::filesystem::path& path, const config::Config& cfg) {
  h5::Reader r(path);
  const auto& root = r.root();
  if (!root.has_attr("packing_keys") || !root.has("particles"))
    throw InputError(fmt::format("--packing {}: not a packing written by `wetshear-dem fill` (it has no packing_keys "
                                 "and /particles{})", path.string(),
                                 root.has("timeseries") ? "; it looks like a run file" : ""));
  const std::string have = root.attr_string("packing_keys");
  const std::string want = fingerprint(cfg, &defines_packing);
  if (have != want) {
    // Name the first differing key.
    std::string diff;
    std::istringstream a(have), b(want);
    std::string la, lb;
    while (std::getline(a, la) && std::getline(b, lb))
      if (la != lb) {
        diff = fmt::format("packing has {}, the scene has {}", la, lb);
        break;
      }
    throw InputError(fmt::format("--packing {}: made for a different cell or particles ({}); make a new one with "
                                 "`wetshear-dem fill`", path.string(), diff.empty() ? "keys differ" : diff));
  }
  Packing pk;
  read_packing_info(root, pk);
  pk.particles = io::read_particles(root.open_group("particles"));
  return pk;
}

}  // namespace ws::dem::scene
