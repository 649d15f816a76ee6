// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/cg/fields.hpp"

#include <cmath>

#include <fmt/format.h>

#include "common/error.hpp"

namespace ws::dem::cg {

namespace {
std::size_t count_nodes(double lo, double hi, double h) {
  return static_cast<std::size_t>(std::floor((hi - lo) / h + 1e-9)) + 1;
}
}  // namespace

std::size_t Grid::nr() const { return count_nodes(r_min, r_max, spacing); }
std::size_t Grid::nz() const { return count_nodes(z_min, z_max, spacing); }

void Grid::validate() const {
  std::vector<std::string> errors;
  if (!(spacing > 0) || !std::isfinite(spacing)) errors.push_back(fmt::format("cg grid spacing = {} m: must be > 0", spacing));
  if (!(r_min > 0) || !std::isfinite(r_min))
    errors.push_back(fmt::format("cg grid r_min = {} m: must be > 0 (the toroidal average divides by r)", r_min));
  if (!(r_max >= r_min) || !std::isfinite(r_max))
    errors.push_back(fmt::format("cg grid r range [{}, {}] m: r_max must be >= r_min", r_min, r_max));
  if (!(z_max >= z_min) || !std::isfinite(z_min) || !std::isfinite(z_max))
    errors.push_back(fmt::format("cg grid z range [{}, {}] m: z_max must be >= z_min", z_min, z_max));
  if (errors.empty() && static_cast<double>(nr()) * static_cast<double>(nz()) > 1e8)
    errors.push_back(fmt::format("cg grid of {} x {} nodes is too large", nr(), nz()));
  if (!errors.empty()) throw InputError(errors);
}

const std::vector<FieldInfo>& field_table() {
  static const std::vector<FieldInfo> table = {
      {"density", "kg/m^3", &Fields::density, "mass density of the free particles"},
      {"solid_fraction", "1", &Fields::solid_fraction, "volume fraction of the free particles"},
      {"momentum_r", "kg/(m^2 s)", &Fields::momentum_r, "density * v_r"},
      {"momentum_phi", "kg/(m^2 s)", &Fields::momentum_phi, "density * v_phi"},
      {"momentum_z", "kg/(m^2 s)", &Fields::momentum_z, "density * v_z"},
      {"v_r", "m/s", &Fields::v_r, "radial velocity, time-averaged momentum / time-averaged density"},
      {"v_phi", "m/s", &Fields::v_phi, "azimuthal velocity omega * r"},
      {"v_z", "m/s", &Fields::v_z, "vertical velocity"},
      {"omega", "rad/s", &Fields::omega, "angular velocity, mass-weighted mean of v_phi,k / r_k"},
      {"stress_rr", "Pa", &Fields::stress_rr, "total stress, compression positive"},
      {"stress_rphi", "Pa", &Fields::stress_rphi, "total stress, compression positive"},
      {"stress_rz", "Pa", &Fields::stress_rz, "total stress, compression positive"},
      {"stress_phiphi", "Pa", &Fields::stress_phiphi, "total stress, compression positive"},
      {"stress_phiz", "Pa", &Fields::stress_phiz, "total stress, compression positive"},
      {"stress_zz", "Pa", &Fields::stress_zz, "total stress, compression positive"},
      {"kinetic_stress_rr", "Pa", &Fields::kinetic_stress_rr, "kinetic part of the stress"},
      {"kinetic_stress_rphi", "Pa", &Fields::kinetic_stress_rphi, "kinetic part of the stress"},
      {"kinetic_stress_rz", "Pa", &Fields::kinetic_stress_rz, "kinetic part of the stress"},
      {"kinetic_stress_phiphi", "Pa", &Fields::kinetic_stress_phiphi, "kinetic part of the stress"},
      {"kinetic_stress_phiz", "Pa", &Fields::kinetic_stress_phiz, "kinetic part of the stress"},
      {"kinetic_stress_zz", "Pa", &Fields::kinetic_stress_zz, "kinetic part of the stress"},
      {"P", "Pa", &Fields::P, "pressure tr(sigma)/3"},
      {"tau", "Pa", &Fields::tau, "shear stress sqrt(J2)"},
      {"strain_rate_rr", "1/s", &Fields::strain_rate_rr, "strain-rate tensor D"},
      {"strain_rate_rphi", "1/s", &Fields::strain_rate_rphi, "strain-rate tensor D"},
      {"strain_rate_rz", "1/s", &Fields::strain_rate_rz, "strain-rate tensor D"},
      {"strain_rate_phiphi", "1/s", &Fields::strain_rate_phiphi, "strain-rate tensor D"},
      {"strain_rate_phiz", "1/s", &Fields::strain_rate_phiz, "strain-rate tensor D"},
      {"strain_rate_zz", "1/s", &Fields::strain_rate_zz, "strain-rate tensor D"},
      {"gammadot", "1/s", &Fields::gammadot, "shear rate sqrt(D':D'/2)"},
      {"coordination", "1", &Fields::coordination, "touching contacts per free particle"},
      {"bridges_per_particle", "1", &Fields::bridges_per_particle, "liquid bridges per free particle"},
  };
  return table;
}

void write_fields(h5::Group& g, const Fields& f) {
  g.write("r", f.r, "m", "radial node coordinates");
  g.write("z", f.z, "m", "vertical node coordinates");
  for (const FieldInfo& fi : field_table()) g.write_nd(fi.name, f.*fi.member, {f.nr, f.nz}, fi.unit, fi.description);
  g.attach_scales({"r", "z"});  // dimension scales: dims[0] is r, dims[1] is z (h5py, xarray)
  g.attr("t_start", f.t_start, "s");
  g.attr("t_end", f.t_end, "s");
  g.attr("n_snapshots", f.n_snapshots);
  g.attr("kernel", f.kernel);
  g.attr("width", f.width, "m");
  g.attr("wedge_angle", f.wedge_angle, "rad");
}

Fields read_fields(const h5::Group& g) {
  Fields f;
  f.r = g.read("r");
  f.z = g.read("z");
  f.nr = f.r.size();
  f.nz = f.z.size();
  for (const FieldInfo& fi : field_table()) {
    std::vector<std::size_t> dims;
    f.*fi.member = g.read(fi.name, &dims);
    if (dims != std::vector<std::size_t>{f.nr, f.nz})
      throw InputError(fmt::format("/fields/{}: shape does not match r ({}) and z ({})", fi.name, f.nr, f.nz));
  }
  f.t_start = g.attr_real("t_start");
  f.t_end = g.attr_real("t_end");
  f.n_snapshots = g.attr_int("n_snapshots");
  f.kernel = g.attr_string("kernel");
  f.width = g.attr_real("width");
  f.wedge_angle = g.has_attr("wedge_angle") ? g.attr_real("wedge_angle") : 0.0;
  return f;
}

}  // namespace ws::dem::cg
