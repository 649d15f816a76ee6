// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The periodic simple-shear box (docs/shear-box.md, docs/physics.md E54-E57): free particles
// in a box periodic in x and y with Lees–Edwards images in z (dem/lees_edwards.hpp), started
// on the linear profile u_x = gammadot_s z, the box height under a barostat that holds the
// mean pressure. No walls, no gravity, no drive, no seam.
#include <array>
#include <cstdint>

#include "common/config.hpp"
#include "dem/engine.hpp"
#include "dem/lees_edwards.hpp"
#include "dem/scene/params.hpp"
#include "dem/scene/run.hpp"

namespace ws::dem::scene {

/// The box's own parameters (SI), from the box.* keys and the scene's particles and time step.
struct BoxParams {
  std::size_t n = 0;           ///< free particles
  double pressure = 0;         ///< prescribed mean pressure P_set [Pa]
  double inertial_number = 0;  ///< I at P_set (E57)
  double rate = 0;             ///< imposed shear rate gammadot_s = du_x/dz [1/s] (E57)
  double tau_p = 0;            ///< barostat time constant [s] (E56)
  double phi_start = 0;        ///< solid fraction of the start
  double strain_end = 0, strain_steady = 0, ts_strain = 0;
  std::uint64_t steps = 0, every_ts = 0;  ///< steps of the run, steps between time-series rows
};
/// Derive and check (InputError naming the keys), with the scene's SceneParams.
BoxParams box_params(const config::Config& cfg, const SceneParams& sp);

/// Symmetric tensor (xx, yy, zz, xy, xz, yz) [Pa], compression positive.
using Sym3 = std::array<double, 6>;
struct BoxStress {
  Sym3 contact{}, kinetic{};  ///< E55's two parts
  Sym3 total() const {
    Sym3 s;
    for (std::size_t i = 0; i < 6; ++i) s[i] = contact[i] + kinetic[i];
    return s;
  }
};
/// The mean pressure tr(sigma)/3 and tau = sqrt(J2) of a stress (E33).
double mean_pressure(const Sym3& s);
double shear_invariant(const Sym3& s);

/// w a (x) b, symmetrised, added to s.
inline void add_outer(Sym3& s, const Vec3& a, const Vec3& b, double w) {
  s[0] += w * a.x * b.x;
  s[1] += w * a.y * b.y;
  s[2] += w * a.z * b.z;
  s[3] += w * 0.5 * (a.x * b.y + a.y * b.x);
  s[4] += w * 0.5 * (a.x * b.z + a.z * b.x);
  s[5] += w * 0.5 * (a.y * b.z + a.z * b.y);
}

/// E55's contact part before the division by V: sum f_a (x) (x_a - image of x_b) over the
/// interacting pairs in pair order (the branch across the sliding images), one pair per
/// call. A visitor of Engine::step (the sum formed in the pair loop) or of the stored
/// results (box_stress(e)): the same bits. The images' shifts are read at the first pair
/// (the boundary moves at the start of a step and at a rebuild, never during the pair loop).
class ContactStress {
 public:
  ContactStress(const Particles& p, const LeesEdwards& box) : p_(p), box_(box) {}
  WS_HOT_INLINE void operator()(const Pair& q, const PairResult& r) {
    if (!ready_) {
      shifts_ = box_.shifts();
      ready_ = true;
    }
    const Vec3 image = p_.pos[q.b] + shifts_[static_cast<std::size_t>(q.image + LeesEdwards::kMaxCode)];
    add_outer(sum_, r.force, p_.pos[q.a] - image, 1.0);  // image_point(q.image, x_b)
  }
  const Sym3& sum() const { return sum_; }

 private:
  const Particles& p_;
  const LeesEdwards& box_;
  LeesEdwards::Table shifts_{};
  bool ready_ = false;
  Sym3 sum_{};
};

/// E55 of the last step: the contact part summed by `contact` over its pairs, the kinetic part
/// sum m v' (x) v' about the profile, both over V.
template <class Law>
BoxStress box_stress(const Engine<Law, LeesEdwards>& e, const ContactStress& contact) {
  BoxStress st;
  const auto& p = e.particles();
  const LeesEdwards& box = e.periodicity();
  st.contact = contact.sum();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 v = p.vel[i] - box.profile(p.pos[i]);
    add_outer(st.kinetic, v, v, p.mass[i]);
  }
  const double inv_v = 1.0 / box.volume();
  for (std::size_t i = 0; i < 6; ++i) {
    st.contact[i] *= inv_v;
    st.kinetic[i] *= inv_v;
  }
  return st;
}

/// E55 of the last step from its stored pair results (a step that kept them).
template <class Law>
BoxStress box_stress(const Engine<Law, LeesEdwards>& e) {
  ContactStress contact(e.particles(), e.periodicity());
  const auto& res = e.results();
  const auto& pairs = e.neighbours().pairs;
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (res[k].interacting) contact(pairs[k], res[k]);
  return box_stress(e, contact);
}

/// E56: one barostat step of length dt: the height scaled by 1 + rate dt about z = 0, with
/// rate = clamp((P - P_set) / P_set, -1, 1) / tau_p, the particles' z with it. Returns the rate.
template <class Law>
double barostat_step(Engine<Law, LeesEdwards>& e, double p_measured, const BoxParams& bp) {
  const double err = std::clamp((p_measured - bp.pressure) / bp.pressure, -1.0, 1.0);
  const double rate = err / bp.tau_p;
  const double f = 1.0 + rate * e.settings().dt;
  e.boundary().set_height(e.periodicity().lz() * f);
  for (auto& x : e.particles().pos) x.z *= f;
  return rate;
}

/// The random start: n particles of the scene's size distribution placed without overlap
/// (random sequential addition, periodic, the largest first) in a cube at box.solid_fraction_start, on the
/// linear profile; the box with the imposed rate.
Particles box_start(const SceneParams& sp, const BoxParams& bp, LeesEdwards& box);

/// `wetshear-dem plan` for the box: box.n_particles free particles, no walls, the steps of
/// box.strain at the imposed rate (E57); no fill.
Plan plan_shear_box(const config::Config& cfg);

/// `wetshear-dem run` for scene.type = "shear-box": time series, steady means, checkpoints
/// and SIGTERM as the split-bottom run (RunOptions, RunStatus).
RunStatus run_shear_box(const config::Config& cfg, const RunOptions& opts);

}  // namespace ws::dem::scene
