// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/scene_schema.hpp"

#include "common/physics/scaling.hpp"

namespace ws {

// Better whole: this is the one table of scene keys, in the order docs/config-reference.md and
// `wetshear-dem run --help` list them (generated from it); each key is one call with its type,
// unit, default, range and description, and cut into functions per table the same calls would
// only be spread over more places.
const config::Schema& scene_schema() {
  using config::Range;
  static const config::Schema schema = [] {
    config::Schema s("wetshear-dem scene");
    // --- scene
    s.choice("scene.type", {"split-bottom", "shear-box"}, "split-bottom",
             "scene to simulate (docs/physics.md §10): the split-bottom cell, or the periodic simple-shear box "
             "(docs/shear-box.md; keys box.*)");
    s.string("scene.name", "custom", "label stored in the run file");
    // --- particles (§3, §4.2)
    s.real("particles.d_mean", "m", "2.2e-3",
           Range::closed(1e-6, 1).because("the contact and bridge laws (docs/physics.md §5) are for non-Brownian "
                                          "grains of at least a micrometre"),
           "mean particle diameter d_p");
    s.real("particles.size_ratio", "1", "2.0", Range::closed(1, 10),
           "d_max/d_min of the uniform diameter distribution (1 = monodisperse)");
    s.real("particles.density", "kg/m^3", "2000", Range::open_closed(0, 1e5), "particle density rho");
    // --- contact (§5)
    s.choice("contact.model", {"dry", "liquid", "linear"}, "liquid",
             "adhesion law: dry (none), liquid (Willett bridge, E3-E5), linear (irreversible, E6)");
    s.real("contact.k", "N/m", "120", Range::open_closed(0, 1e9), "normal elastic stiffness k (E2)");
    s.real("contact.gamma0", "kg/s", "0.5e-3", Range::closed(0, 1e3), "normal viscous damping gamma_0 (E2)");
    s.real("contact.kt_over_k", "1", "1.0",
           Range::open_closed(0, 10).because("the tangential spring's slip limit divides by k_t; for no tangential "
                                             "force set contact.mu_p = 0"),
           "tangential stiffness k_t / k (§5.2)");
    s.real("contact.gammat_over_gamma0", "1", "1.0", Range::closed(0, 10),
           "tangential damping gamma_t / gamma_0 (§5.2)");
    s.real("contact.mu_p", "1", "0.01", Range::closed(0, 10), "sliding friction coefficient mu_p (§5.2)");
    s.real("liquid.gamma", "N/m", "0.020", Range::closed(0, 10), "surface tension gamma (E3)");
    s.real("liquid.vb_nl", "nl", "14", Range::closed(0, 1e5), "liquid bridge volume V_b in nanolitres (E4, E5)");
    s.real("liquid.theta_deg", "deg", "20", Range::closed_open(0, 90), "contact angle theta (E3, E4)");
    s.choice("liquid.radius", {"effective", "reduced"}, "effective",
             "the radius E5 uses: effective (E1's r, E5 as written) or reduced (r / 2 = r_i r_j / (r_i + r_j) in "
             "the prefactor and in Sbar: E59, the variant E5r: half the contact force; an experiment, not a model)");
    s.real("linear.kc", "N/m", "1.0", Range::positive(), "adhesive stiffness k_c of the linear model (E6); inf: adhesion only while touching",
           {.allow_inf = true});
    s.real("linear.fmax", "N", "auto", Range::non_negative(),
           "maximum adhesive force f_max^lin (E6); auto: the liquid model's f_max (E3) from liquid.gamma",
           {.allow_auto = true});
    s.boolean("linear.size_scaled", "false",
              "scale f_max^lin and k_c of each pair by 2 r / d_p (r: the pair's effective radius, E1) as the liquid "
              "bridge's force is; false: the same law for every pair, as in the reference study (E6)");
    s.choice("linear.equivalence", {"none", "equal-distance", "equal-energy"}, "none",
             "which liquid-bridge equivalence chose linear.kc (§5.4); recorded so the calibration fits each "
             "family apart");
    // --- geometry (§4.1)
    s.real("geometry.R_o", "m", "0.110", Range::open_closed(0, 10), "outer cylinder radius R_o");
    s.real("geometry.R_i", "m", "0.0147", Range::closed(0, 10), "inner cylinder radius R_i");
    s.real("geometry.R_s", "m", "0.085", Range::open_closed(0, 10), "radius of the split in the bottom R_s");
    s.real("geometry.H", "m", "0.040", Range::open_closed(0, 10), "fill height H");
    s.real("geometry.phi_deg", "deg", "30", Range::open_closed(0, 360), "wedge angle Phi (360 = full ring, no seam)");
    s.real("geometry.scale", "1", "1.0", Range::open_closed(0, 10),
           "geometry scale factor applied to R_o, R_i, R_s and H (reduced cells)");
    // --- drive and protocol (§4.3)
    s.real("drive.f_rot", "1/s", "0.01", Range::closed(0, 100), "rotation frequency of the outer part f_rot");
    s.real("time.dt_over_tcol", "1", "0.02", Range::open_closed(0, 1),
           "time step as a fraction of the collision time t_col (§5.5)");
    s.real("time.t_end", "s", "200", Range::non_negative(), "simulated shear time after the start of rotation");
    s.real("fill.ke_threshold", "1", "1e-5", Range::positive(),
           "settling ends when the kinetic energy per particle falls below this times m g d_p");
    s.real("fill.dt_over_tcol", "t_col", "0.02", Range::open_closed(0, 0.5),
           "time step of the settling, in collision times (§5.5); the shear's own step is time.dt_over_tcol");
    s.real("fill.t_max", "s", "5", Range::positive(), "cap on simulated settling time (reported if hit)");
    s.choice("fill.walls", {"rsa", "shells"}, "rsa",
             "how the rough walls and bottom are built (§4.1): rsa, random sequential addition of fixed "
             "particles on the shells (about 55 % covered); shells, the layer one diameter thick cut from a bed "
             "settled in a cell larger by half a diameter (a jammed layer; one more settling)");
    s.real("fill.drag", "1/s", "20", Range::non_negative(),
           "background viscous drag rate on free particles while settling (speeds up the fill; none during shear)");
    s.real("neighbours.skin", "d_p", "0.1", Range::open_closed(0, 2), "Verlet skin in units of d_p");
    s.integer("run.seed", "1", Range::closed(0, 4294967295.0), "random seed for insertion and diameters");
    s.integer("run.threads", "1", Range::closed(0, 1024),
            "OpenMP threads (0 = all cores); on cores other processes share, set OMP_WAIT_POLICY=passive "
            "(the default spinning policy took 8.8x the wall time there, docs/performance.md; the run warns)");
    s.boolean("run.deterministic", "true",
              "with several threads, sum pair forces in a fixed order: bitwise the one-thread result; false: "
              "per-thread sums, faster, differing by round-off between thread counts (docs/performance.md)");
    // --- shear box (scene.type = "shear-box"; docs/shear-box.md, E54-E57)
    s.integer("box.n_particles", "1000",
              Range::closed(50, 5e6).because("fewer particles leave a box side below twice the neighbour cut, where "
                                             "a pair would see two images (E54)"),
              "free particles in the shear box");
    s.real("box.pressure", "f_g/d_p^2", "10", Range::open_closed(0, 1e5),
           "prescribed mean pressure P* = tr(sigma)/3 (E33) the barostat holds, in the stress unit f_g/d_p^2 (E19)");
    s.real("box.inertial_number", "1", "0.002", Range::open_closed(0, 1),
           "inertial number I at the prescribed pressure (E57): sets the imposed shear rate du_x/dz = "
           "2 I sqrt(P/rho) / d_p");
    s.real("box.barostat_time", "t_col", "100", Range::closed(1, 1e7),
           "barostat time constant tau_p (E56): the box height changes at the rate (P - P_set) / (P_set tau_p)");
    s.real("box.solid_fraction_start", "1", "0.3", Range::closed(0.05, 0.4),
           "solid fraction of the random start (cubic box); the barostat then compresses it to the prescribed P");
    s.real("box.strain", "1", "10", Range::open_closed(0, 1e6), "total shear strain du_x/dz * t_end of the run");
    s.real("box.strain_steady", "1", "3", Range::non_negative(),
           "start of the steady-state window (strain) over which the means and their block-averaged errors are taken");
    s.real("box.ts_strain", "1", "0.01", Range::positive(), "shear strain between time-series rows");
    // --- output
    s.real("output.ts_interval", "s", "0.1", Range::positive(), "simulated time between time-series rows");
    s.real("output.snapshot_interval", "s", "0", Range::non_negative(),
           "simulated time between particle snapshots (VTU, with t = 0 and t_end); 0 = none");
    s.boolean("output.snapshot_contacts", "false",
              "with each particle snapshot, the contact network (VTP lines with normal and tangential force "
              "and bridge flag) in the same .pvd series");
    s.boolean("output.keep_snapshots", "false",
              "store every coarse-graining snapshot (particles and contacts) in the run file, so that "
              "`wetshear-dem cg` can recompute the fields with another width or window (large files)");
    s.real("output.checkpoint_interval", "s", "600", Range::positive(), "wall-clock time between checkpoints");
    // --- coarse-graining (§6)
    s.choice("cg.kernel", {"gaussian", "lucy"}, "gaussian", "coarse-graining kernel (Gaussian cut at 3w, or Lucy)");
    s.real("cg.width", "d_p", "1.0",
           Range::closed(0.1, 10).because("a narrower kernel resolves single particles, not a field (§6), and "
                                          "falls between the grid nodes"),
           "kernel width w in units of d_p");
    s.real("cg.spacing", "d_p", "1.0",
           Range::closed(0.05, 10).because("a finer grid adds nodes, not information, below the narrowest kernel"),
           "(r, z) grid spacing in units of d_p");
    s.real("cg.t_start", "s", "80", Range::non_negative(), "start of the averaging window (time since rotation began)");
    s.real("cg.interval", "s", "0.5", Range::positive(), "simulated time between coarse-graining snapshots");
    return s;
  }();
  return schema;
}

physics::CellGeometry scene_geometry(const config::Config& c) {
  const double scale = c.real("geometry.scale");
  return {scale * c.real("geometry.R_o"), scale * c.real("geometry.R_i"), scale * c.real("geometry.R_s"),
          scale * c.real("geometry.H"), c.real("geometry.phi_deg") * kDegree};
}

}  // namespace ws
