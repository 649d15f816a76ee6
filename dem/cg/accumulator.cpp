// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/cg/accumulator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "common/error.hpp"
#include "dem/cg/kernel.hpp"

namespace ws::dem::cg {
namespace {

// Channels of the per-node sums. Each is Σ_snapshots Σ_items (value * W) with W the 2-D
// kernel (kernel.hpp); the 1 / (Phi r) of the toroidal average and the 1 / n_snapshots of
// the time average are applied in finish(). omega_k = v_phi,k / r_k.
enum Channel : std::size_t {
  kMass,       // Σ m W
  kVolume,     // Σ (4/3 pi R^3) W
  kMomR,       // Σ m v_r W
  kMomOmega,   // Σ m omega W
  kMomZ,       // Σ m v_z W
  kRR,         // Σ m v_r v_r W
  kROmega,     // Σ m v_r omega W
  kRZ,         // Σ m v_r v_z W
  kOmegaOmega, // Σ m omega omega W
  kOmegaZ,     // Σ m omega v_z W
  kZZ,         // Σ m v_z v_z W
  kGradMassR,  // Σ m ∂W/∂r, then the same for z and for the three momentum-like sums
  kGradMassZ,
  kGradMomRR,
  kGradMomRZ,
  kGradOmegaR,
  kGradOmegaZ,
  kGradMomZR,
  kGradMomZZ,
  kCount,      // Σ_free W
  kTouching,   // Σ_free (touching contacts of k) W
  kBridges,    // Σ_free (bridges of k) W
  kContact,    // 9 components Σ f_a b_b ∫ W ds, (a, b) in (r, phi, z) row-major
  kEnd = kContact + 9,
};
static_assert(kEnd == Accumulator::kChannels);

// Gauss-Legendre, 3 points on [0, 1] (exact for polynomials of degree 5).
constexpr double kGL3s[3] = {0.5 - 0.5 * 0.7745966692414834, 0.5, 0.5 + 0.5 * 0.7745966692414834};
constexpr double kGL3w[3] = {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};

/// Cylindrical basis at the azimuth of (x, y): cos phi, sin phi (phi = 0 on the axis).
struct Azimuth {
  double c = 1, s = 0, r = 0;
  explicit Azimuth(const Vec3& x) : r(std::hypot(x.x, x.y)) {
    if (r > 0) {
      c = x.x / r;
      s = x.y / r;
    }
  }
  Vec3 cylindrical(const Vec3& v) const { return {c * v.x + s * v.y, -s * v.x + c * v.y, v.z}; }  // (r, phi, z)
};

}  // namespace

const char* kernel_name(Options::Kernel k) { return k == Options::Kernel::Gaussian ? "gaussian" : "lucy"; }

Options::Kernel kernel_from_name(const std::string& name) {
  if (name == "gaussian") return Options::Kernel::Gaussian;
  if (name == "lucy") return Options::Kernel::Lucy;
  throw InputError(fmt::format("coarse-graining kernel '{}': allowed are 'gaussian' and 'lucy'", name));
}

void Options::validate() const {
  std::vector<std::string> errors;
  if (!(width > 0) || !std::isfinite(width)) errors.push_back(fmt::format("cg width = {} m: must be > 0", width));
  if (!(wedge_angle > 0) || wedge_angle > 2 * std::numbers::pi * (1 + 1e-12))
    errors.push_back(fmt::format("cg wedge angle = {} rad: must be in (0, 2 pi]", wedge_angle));
  if (!(t_start <= t_end)) errors.push_back(fmt::format("cg window [{}, {}] s: t_start must be <= t_end", t_start, t_end));
  if (!errors.empty()) throw InputError(errors);
}

Accumulator::Accumulator(Grid grid, Options options) : grid_(grid), options_(options) {
  grid_.validate();
  options_.validate();
  nr_ = grid_.nr();
  nz_ = grid_.nz();
  sums_.assign(nr_ * nz_ * kChannels, 0.0);
  factor_z_.assign(nz_, 0.0);
}

// Calls f(node, W, dW/dr, dW/dz) for every node within the kernel's cut-off of (rp, zp).
template <class K, class F>
void Accumulator::for_each_node(const K& kernel, double rp, double zp, F&& f) {
  const double h = grid_.spacing, c = kernel.cutoff;
  const auto lo = [h](double x) { return static_cast<long>(std::ceil(x / h)); };
  const auto hi = [h](double x) { return static_cast<long>(std::floor(x / h)); };
  const long a0 = std::max(0L, lo(rp - c - grid_.r_min)), a1 = std::min(static_cast<long>(nr_) - 1, hi(rp + c - grid_.r_min));
  const long b0 = std::max(0L, lo(zp - c - grid_.z_min)), b1 = std::min(static_cast<long>(nz_) - 1, hi(zp + c - grid_.z_min));
  if (a0 > a1 || b0 > b1) return;
  if constexpr (K::kSeparable) {
    for (long b = b0; b <= b1; ++b) factor_z_[b] = kernel.factor(grid_.z(b) - zp);
  }
  for (long a = a0; a <= a1; ++a) {
    const double dr = grid_.r(a) - rp;
    const double dr2 = dr * dr;
    if (dr2 >= kernel.cutoff2) continue;
    [[maybe_unused]] const double fr = K::kSeparable ? kernel.norm * kernel.factor(dr) : 0.0;
    double* row = &sums_[(static_cast<std::size_t>(a) * nz_) * kChannels];
    for (long b = b0; b <= b1; ++b) {
      const double dz = grid_.z(b) - zp;
      KernelValue kv;
      if constexpr (K::kSeparable) {
        const double s2 = dr2 + dz * dz;
        if (s2 >= kernel.cutoff2) continue;
        kv = kernel.finish(fr * factor_z_[b], s2);
      } else {
        kv = kernel.eval(dr, dz);
        if (kv.w == 0.0) continue;
      }
      f(row + static_cast<std::size_t>(b) * kChannels, kv.w, kv.grad_factor * dr, kv.grad_factor * dz);
    }
  }
}

template <class K>
void Accumulator::add_particles(const K& kernel, const ParticleView& p) {
  const bool have_bridges = !p.bridges.empty();
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!p.is_free[k]) continue;
    const Azimuth az(p.pos[k]);
    const Vec3 v = az.cylindrical(p.vel[k]);
    const double m = p.mass[k];
    const double vol = 4.0 / 3.0 * std::numbers::pi * p.radius[k] * p.radius[k] * p.radius[k];
    const double om = az.r > 0 ? v.y / az.r : 0.0;
    const double mvr = m * v.x, mom = m * om, mvz = m * v.z;
    const double touching = touching_[k];
    const double bridges = have_bridges ? p.bridges[k] : 0.0;
    for_each_node(kernel, az.r, p.pos[k].z, [&](double* s, double w, double gr, double gz) {
      // docs/physics.md §6: density, momentum and their analytic kernel gradients.
      s[kMass] += m * w;
      s[kVolume] += vol * w;
      s[kMomR] += mvr * w;
      s[kMomOmega] += mom * w;
      s[kMomZ] += mvz * w;
      s[kRR] += mvr * v.x * w;
      s[kROmega] += mvr * om * w;
      s[kRZ] += mvr * v.z * w;
      s[kOmegaOmega] += mom * om * w;
      s[kOmegaZ] += mom * v.z * w;
      s[kZZ] += mvz * v.z * w;
      s[kGradMassR] += m * gr;
      s[kGradMassZ] += m * gz;
      s[kGradMomRR] += mvr * gr;
      s[kGradMomRZ] += mvr * gz;
      s[kGradOmegaR] += mom * gr;
      s[kGradOmegaZ] += mom * gz;
      s[kGradMomZR] += mvz * gr;
      s[kGradMomZZ] += mvz * gz;
      s[kCount] += w;
      s[kTouching] += touching * w;
      s[kBridges] += bridges * w;
    });
  }
}

// §6 contact stress, Weinhart et al., Granular Matter 14 (2012) 289, eqs. 10 and 27:
// sigma_c(x) = Σ_contacts f_ij ⊗ b_ij ∫_0^1 W(x - x_i + s b_ij) ds (compression positive),
// b_ij = x_i - x_j for a free partner, b_ij = x_i - c_ij (up to the contact point) for a
// wall partner. The line integral is composite 3-point Gauss-Legendre with sub-segments no
// longer than w; the tensor is projected on the cylindrical basis at each quadrature point.
template <class K>
void Accumulator::add_contacts(const K& kernel, const ParticleView& p, std::span<const ContactView> contacts) {
  for (const ContactView& cv : contacts) {
    const Vec3 end = p.is_free[cv.j] ? cv.xj : cv.contact_point;
    const Vec3 b = cv.xi - end;
    const int nseg = std::max(1, static_cast<int>(std::ceil(norm(b) / kernel.width)));
    const double seg = 1.0 / nseg;
    for (int sgi = 0; sgi < nseg; ++sgi) {
      for (int q = 0; q < 3; ++q) {
        const double s = (sgi + kGL3s[q]) * seg;
        const Vec3 x = cv.xi - s * b;
        const Azimuth az(x);
        const Vec3 fc = az.cylindrical(cv.force), bc = az.cylindrical(b);
        const double wq = kGL3w[q] * seg;
        const double t[9] = {wq * fc.x * bc.x, wq * fc.x * bc.y, wq * fc.x * bc.z,
                             wq * fc.y * bc.x, wq * fc.y * bc.y, wq * fc.y * bc.z,
                             wq * fc.z * bc.x, wq * fc.z * bc.y, wq * fc.z * bc.z};
        for_each_node(kernel, az.r, x.z, [&](double* sum, double w, double, double) {
          for (int c = 0; c < 9; ++c) sum[kContact + c] += t[c] * w;
        });
      }
    }
  }
}

bool Accumulator::add(const ParticleView& p, std::span<const ContactView> contacts, double time) {
  const std::size_t n = p.size();
  if (p.vel.size() != n || p.mass.size() != n || p.radius.size() != n || p.is_free.size() != n ||
      (!p.bridges.empty() && p.bridges.size() != n))
    throw InputError(fmt::format("coarse-graining: particle spans of unequal length (pos {}, vel {}, mass {}, "
                                 "radius {}, is_free {}, bridges {})",
                                 n, p.vel.size(), p.mass.size(), p.radius.size(), p.is_free.size(), p.bridges.size()));
  if (!(time >= options_.t_start && time <= options_.t_end)) return false;
  touching_.assign(n, 0);
  for (const ContactView& cv : contacts) {
    if (cv.i >= n || cv.j >= n || !p.is_free[cv.i])
      throw InputError(fmt::format("coarse-graining: contact ({}, {}) with {} particles: i must be a free particle "
                                   "and both indices in range", cv.i, cv.j, n));
    if (cv.touching) {
      ++touching_[cv.i];
      if (p.is_free[cv.j]) ++touching_[cv.j];
    }
  }
  if (options_.kernel == Options::Kernel::Gaussian) {
    const GaussianKernel k(options_.width);
    add_particles(k, p);
    add_contacts(k, p, contacts);
  } else {
    const LucyKernel k(options_.width);
    add_particles(k, p);
    add_contacts(k, p, contacts);
  }
  if (n_snapshots_ == 0) t_first_ = time;
  t_last_ = time;
  ++n_snapshots_;
  return true;
}

namespace {

/// Node i's velocity, momentum, kinetic stress and counts from its sums s (mass sum S > 0) at
/// radius r; inv_vol = 1 / (Phi r n_snapshots), f.density[i] already set.
void velocity_and_kinetic_stress(const double* s, double r, double inv_vol, std::size_t i, Fields& f) {
  const double S = s[kMass];
  // Velocity = time-averaged momentum / time-averaged density; v_phi = omega r with
  // omega the mass-weighted angular velocity (exact for a rigid rotation).
  const double vr = s[kMomR] / S, om = s[kMomOmega] / S, vz = s[kMomZ] / S, vphi = om * r;
  f.v_r[i] = vr;
  f.v_phi[i] = vphi;
  f.v_z[i] = vz;
  f.omega[i] = om;
  f.momentum_r[i] = f.density[i] * vr;
  f.momentum_phi[i] = f.density[i] * vphi;
  f.momentum_z[i] = f.density[i] * vz;

  // Kinetic stress: Σ m v' v' W / (Phi r) with v' the fluctuation about the node's mean
  // velocity; the phi fluctuation is r (omega_k - omega) (docs/coarse-graining.md §4).
  f.kinetic_stress_rr[i] = (s[kRR] - S * vr * vr) * inv_vol;
  f.kinetic_stress_rphi[i] = r * (s[kROmega] - S * vr * om) * inv_vol;
  f.kinetic_stress_rz[i] = (s[kRZ] - S * vr * vz) * inv_vol;
  f.kinetic_stress_phiphi[i] = r * r * (s[kOmegaOmega] - S * om * om) * inv_vol;
  f.kinetic_stress_phiz[i] = r * (s[kOmegaZ] - S * om * vz) * inv_vol;
  f.kinetic_stress_zz[i] = (s[kZZ] - S * vz * vz) * inv_vol;

  f.coordination[i] = s[kCount] > 0 ? s[kTouching] / s[kCount] : 0.0;
  f.bridges_per_particle[i] = s[kCount] > 0 ? s[kBridges] / s[kCount] : 0.0;
}

/// Node i's strain rate from the analytic kernel gradients of its sums, its velocity set.
void strain_rate(const double* s, double r, std::size_t i, Fields& f) {
  const double S = s[kMass], vr = f.v_r[i], om = f.omega[i], vz = f.v_z[i];
  // Gradients of the mass-weighted means: ∂(A/S) = (∂A - (A/S) ∂S) / S.
  const double dvr_dr = (s[kGradMomRR] - vr * s[kGradMassR]) / S;
  const double dvr_dz = (s[kGradMomRZ] - vr * s[kGradMassZ]) / S;
  const double dom_dr = (s[kGradOmegaR] - om * s[kGradMassR]) / S;
  const double dom_dz = (s[kGradOmegaZ] - om * s[kGradMassZ]) / S;
  const double dvz_dr = (s[kGradMomZR] - vz * s[kGradMassR]) / S;
  const double dvz_dz = (s[kGradMomZZ] - vz * s[kGradMassZ]) / S;
  // Axisymmetric strain rate in cylindrical components (∂/∂phi = 0):
  // D_rphi = ½ (∂v_phi/∂r - v_phi/r) = ½ r ∂omega/∂r, D_phiz = ½ ∂v_phi/∂z = ½ r ∂omega/∂z,
  // D_phiphi = v_r / r (§6).
  f.strain_rate_rr[i] = dvr_dr;
  f.strain_rate_phiphi[i] = vr / r;
  f.strain_rate_zz[i] = dvz_dz;
  f.strain_rate_rz[i] = 0.5 * (dvr_dz + dvz_dr);
  f.strain_rate_rphi[i] = 0.5 * r * dom_dr;
  f.strain_rate_phiz[i] = 0.5 * r * dom_dz;
}

/// Node i's total stress (kinetic plus contact, symmetrised) and the invariants P, tau and
/// gammadot (§6).
void stress_and_invariants(const double* s, double inv_vol, std::size_t i, Fields& f) {
  const double* c = s + kContact;  // rr rp rz / pr pp pz / zr zp zz
  f.stress_rr[i] = f.kinetic_stress_rr[i] + c[0] * inv_vol;
  f.stress_rphi[i] = f.kinetic_stress_rphi[i] + 0.5 * (c[1] + c[3]) * inv_vol;
  f.stress_rz[i] = f.kinetic_stress_rz[i] + 0.5 * (c[2] + c[6]) * inv_vol;
  f.stress_phiphi[i] = f.kinetic_stress_phiphi[i] + c[4] * inv_vol;
  f.stress_phiz[i] = f.kinetic_stress_phiz[i] + 0.5 * (c[5] + c[7]) * inv_vol;
  f.stress_zz[i] = f.kinetic_stress_zz[i] + c[8] * inv_vol;
  // §6: P = tr(sigma)/3, tau = sqrt(J2), J2 = ½ s:s.
  const double P = (f.stress_rr[i] + f.stress_phiphi[i] + f.stress_zz[i]) / 3.0;
  const double srr = f.stress_rr[i] - P, spp = f.stress_phiphi[i] - P, szz = f.stress_zz[i] - P;
  const double j2 = 0.5 * (srr * srr + spp * spp + szz * szz) +
                    f.stress_rphi[i] * f.stress_rphi[i] + f.stress_rz[i] * f.stress_rz[i] +
                    f.stress_phiz[i] * f.stress_phiz[i];
  f.P[i] = P;
  f.tau[i] = std::sqrt(j2);
  // §6: gammadot = sqrt(½ D':D') of the deviatoric strain rate.
  const double tr = (f.strain_rate_rr[i] + f.strain_rate_phiphi[i] + f.strain_rate_zz[i]) / 3.0;
  const double drr = f.strain_rate_rr[i] - tr, dpp = f.strain_rate_phiphi[i] - tr, dzz = f.strain_rate_zz[i] - tr;
  const double dd = 0.5 * (drr * drr + dpp * dpp + dzz * dzz) + f.strain_rate_rphi[i] * f.strain_rate_rphi[i] +
                    f.strain_rate_rz[i] * f.strain_rate_rz[i] + f.strain_rate_phiz[i] * f.strain_rate_phiz[i];
  f.gammadot[i] = std::sqrt(dd);
}

}  // namespace

Fields Accumulator::finish() const {
  if (n_snapshots_ == 0)
    throw InputError(fmt::format("coarse-graining: no snapshot in the averaging window [{}, {}] s",
                                 options_.t_start, options_.t_end));
  Fields f;
  f.nr = nr_;
  f.nz = nz_;
  for (std::size_t a = 0; a < nr_; ++a) f.r.push_back(grid_.r(a));
  for (std::size_t b = 0; b < nz_; ++b) f.z.push_back(grid_.z(b));
  for (const FieldInfo& fi : field_table()) (f.*fi.member).assign(nr_ * nz_, 0.0);
  const double phi = options_.wedge_angle, nsnap = static_cast<double>(n_snapshots_);
  // Velocities, strain rates and per-particle counts only where the mass sum exceeds 1e-9 of
  // its maximum: at the very edge of a kernel's support S ~ (1 - q)^3 while ∂S ~ (1 - q)^2,
  // and the ratios would only amplify round-off.
  double s_max = 0;
  for (std::size_t i = 0; i < nr_ * nz_; ++i) s_max = std::max(s_max, sums_[i * kChannels + kMass]);
  const double s_min = 1e-9 * s_max;

  for (std::size_t a = 0; a < nr_; ++a) {
    const double r = grid_.r(a);
    const double inv_vol = 1.0 / (phi * r * nsnap);  // toroidal (Phi r) and time (n) average
    for (std::size_t b = 0; b < nz_; ++b) {
      const std::size_t i = f.index(a, b);
      const double* s = &sums_[i * kChannels];
      f.density[i] = s[kMass] * inv_vol;
      f.solid_fraction[i] = s[kVolume] * inv_vol;
      if (!(s[kMass] > s_min)) continue;  // no free particle reaches this node: the rest stays 0
      velocity_and_kinetic_stress(s, r, inv_vol, i, f);
      strain_rate(s, r, i, f);
    }
  }
  for (std::size_t i = 0; i < nr_ * nz_; ++i)
    stress_and_invariants(&sums_[i * kChannels], 1.0 / (phi * f.r[i / nz_] * nsnap), i, f);

  f.n_snapshots = n_snapshots_;
  f.t_start = std::isfinite(options_.t_start) ? options_.t_start : t_first_;
  f.t_end = std::isfinite(options_.t_end) ? options_.t_end : t_last_;
  f.kernel = kernel_name(options_.kernel);
  f.width = options_.width;
  f.wedge_angle = options_.wedge_angle;
  return f;
}

void Accumulator::save(h5::Group& g) const {
  g.attr("format", "wetshear-cg-accumulator-1");
  g.attr("kernel", kernel_name(options_.kernel));
  g.attr("width", options_.width, "m");
  g.attr("wedge_angle", options_.wedge_angle, "rad");
  g.attr("t_start", options_.t_start, "s");
  g.attr("t_end", options_.t_end, "s");
  g.attr("grid_r_min", grid_.r_min, "m");
  g.attr("grid_r_max", grid_.r_max, "m");
  g.attr("grid_z_min", grid_.z_min, "m");
  g.attr("grid_z_max", grid_.z_max, "m");
  g.attr("grid_spacing", grid_.spacing, "m");
  g.attr("n_snapshots", n_snapshots_);
  g.attr("t_first", t_first_, "s");
  g.attr("t_last", t_last_, "s");
  g.write_nd("sums", sums_, {nr_, nz_, kChannels}, "mixed", "raw kernel-weighted sums (dem/cg/accumulator.cpp Channel)");
}

Accumulator Accumulator::load(const h5::Group& g) {
  if (!g.has_attr("format") || g.attr_string("format") != "wetshear-cg-accumulator-1")
    throw InputError("coarse-graining checkpoint: not a wetshear-cg-accumulator-1 group");
  Grid grid{g.attr_real("grid_r_min"), g.attr_real("grid_r_max"), g.attr_real("grid_z_min"),
            g.attr_real("grid_z_max"), g.attr_real("grid_spacing")};
  Options o;
  o.kernel = kernel_from_name(g.attr_string("kernel"));
  o.width = g.attr_real("width");
  o.wedge_angle = g.attr_real("wedge_angle");
  o.t_start = g.attr_real("t_start");
  o.t_end = g.attr_real("t_end");
  Accumulator acc(grid, o);
  std::vector<std::size_t> dims;
  std::vector<double> sums = g.read("sums", &dims);
  if (dims != std::vector<std::size_t>{acc.nr_, acc.nz_, kChannels})
    throw InputError("coarse-graining checkpoint: 'sums' does not match the grid");
  acc.sums_ = std::move(sums);
  acc.n_snapshots_ = g.attr_int("n_snapshots");
  acc.t_first_ = g.attr_real("t_first");
  acc.t_last_ = g.attr_real("t_last");
  return acc;
}

}  // namespace ws::dem::cg
