// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The two-particle scene (docs/physics.md §10): two equal spheres driven along their line of
// centres through approach, contact (1 % of d overlap) and separation, at constant speed.
// It draws the force-overlap loops of §5 and checks the laws.
#include <string>
#include <vector>

namespace ws::dem {

struct TwoParticleOptions {
  std::string model = "liquid";  ///< dry | liquid | linear
  double diameter = 2.2e-3;      ///< [m]
  double density = 2000.0;       ///< [kg/m^3]
  double k = 120.0;              ///< [N/m]
  double gamma0 = 0.5e-3;        ///< [kg/s]
  double vb_nl = 14.0;           ///< bridge volume [nl]
  double gamma = 0.020;          ///< surface tension [N/m]
  double theta_deg = 20.0;       ///< contact angle [deg]
  double kc = 1.0;               ///< linear model adhesive stiffness [N/m] (inf allowed)
  double fmax = -1.0;            ///< linear model f_max [N]; < 0: the liquid f_max (E3) for gamma
  double speed = 1e-4;           ///< relative approach speed [m/s]
  int rows_per_phase = 400;      ///< rows printed per phase (>= 200)
  int substeps_per_phase = 200000;  ///< internal steps per phase (quadrature of E7)
};

struct TwoParticleRow {
  double delta;  ///< overlap [m], positive when touching
  double force;  ///< net normal force on a particle [N], positive repulsive
  bool approach;
};

struct TwoParticleResult {
  std::vector<TwoParticleRow> rows;
  double adhesive_energy = 0.0;  ///< work of the adhesive force from contact to rupture [J] (E7)
  double rupture_distance = 0.0; ///< [m]
  double f_max = 0.0;            ///< adhesive force at contact [N]
};

/// Validates the options (InputError naming the option) and runs the scene.
TwoParticleResult run_two_particle(const TwoParticleOptions& o);

}  // namespace ws::dem
