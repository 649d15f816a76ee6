// SPDX-License-Identifier: GPL-3.0-or-later
#include "calibrate/run_file.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>

#include "calibrate/least_squares.hpp"
#include "common/error.hpp"
#include "common/h5.hpp"
#include "common/physics/contact.hpp"

namespace ws::calib {

namespace {

struct Source {
  const std::filesystem::path& path;
  std::string item(const std::string& what) const { return fmt::format("{}: {}", path.string(), what); }
};

double real_attr(const Source& s, const h5::Group& g, const std::string& group, const std::string& name) {
  try {
    return g.attr_real(name);
  } catch (const h5::Error&) {
    throw InputError(s.item(fmt::format("missing numeric attribute {}/{}", group, name)));
  }
}

GridField field(const Source& s, const h5::Group& f, const std::vector<double>& r, const std::vector<double>& z,
                const std::string& name) {
  GridField out;
  out.r = r;
  out.z = z;
  std::vector<std::size_t> dims;
  try {
    out.v = f.read(name, &dims);
  } catch (const h5::Error&) {
    throw InputError(s.item("missing dataset fields/" + name));
  }
  if (dims.size() != 2 || dims[0] != r.size() || dims[1] != z.size())
    throw InputError(s.item(fmt::format("fields/{} has shape {} but the grid is ({}, {})", name,
                                        fmt::join(dims, " x "), r.size(), z.size())));
  require_finite(s.item("fields/" + name), out.v);
  return out;
}

std::vector<double> dataset(const Source& s, const h5::Group& g, const std::string& group, const std::string& name) {
  try {
    auto v = g.read(name);
    require_finite(s.item(group + "/" + name), v);
    return v;
  } catch (const h5::Error&) {
    throw InputError(s.item(fmt::format("missing dataset {}/{}", group, name)));
  }
}

}  // namespace

RunParameters read_contact_parameters(const std::filesystem::path& path, const h5::Group& par, bool g_from_f_g) {
  const Source s{path};
  RunParameters p;
  try {
    p.model = par.attr_string("contact.model");
  } catch (const h5::Error&) {
    throw InputError(s.item("missing string attribute parameters/contact.model"));
  }
  if (p.model != "dry" && p.model != "liquid" && p.model != "linear")
    throw InputError(s.item(fmt::format("parameters/contact.model = '{}' (expected dry, liquid or linear)", p.model)));
  if (par.has_attr("linear.equivalence")) p.equivalence = par.attr_string("linear.equivalence");
  if (p.equivalence == "none") p.equivalence.clear();  // the scene key's default: no stated equivalence
  p.family = p.model == "linear" && !p.equivalence.empty() ? "linear:" + p.equivalence : p.model;
  // E59 (liquid.radius = reduced, an experiment): a family of its own, never pooled with E5's runs
  const bool reduced = p.model == "liquid" && par.has_attr("liquid.radius") && par.attr_string("liquid.radius") == "reduced";
  if (reduced) p.family = "liquid:reduced-radius";
  const auto R = [&](const std::string& n) { return real_attr(s, par, "parameters", n); };
  p.scales.d_p = R("d_p");
  p.scales.rho = R("rho");
  if (g_from_f_g && !par.has_attr("g")) {
    Scales at_unit_g = p.scales;
    at_unit_g.g = 1.0;
    p.scales.g = R("f_g") / at_unit_g.force();  // f_g = rho g (pi/6) d_p^3 (§2)
  } else {
    p.scales.g = R("g");
  }
  const double theta_deg = R("liquid.theta_deg");
  p.vb_nl = p.model == "liquid" ? R("liquid.vb_nl") : (par.has_attr("liquid.vb_nl") ? R("liquid.vb_nl") : 0.0);
  const double gamma = p.model == "dry" ? 0.0 : R("liquid.gamma");
  p.liquid = physics::Liquid::from_keys(p.vb_nl, gamma, theta_deg);
  p.f_max = p.model == "dry" ? 0.0 : R("f_max");
  p.s_c = p.model == "dry" ? 0.0 : R("S_c");
  p.kc = p.model == "linear" ? R("linear.kc") : std::numeric_limits<double>::infinity();
  if (p.model == "liquid")  // E7 (docs/physics.md) for mean particles (r = d_p / 2, contact force f_max; E59: r / 2)
    p.energy = physics::capillary_energy((reduced ? 0.25 : 0.5) * p.scales.d_p, p.liquid.vb, p.liquid.theta, p.f_max);
  else if (p.model == "linear")  // E6/E7: E_lin = f_max^2 / (2 k_c)
    p.energy = physics::linear_energy(p.f_max, p.kc);
  for (double v : {p.scales.d_p, p.scales.rho, p.scales.g})
    if (!(v > 0.0) || !std::isfinite(v)) throw InputError(s.item("parameters: d_p, rho and g must be positive and finite"));
  if (par.has_attr("f_g")) {
    const double fg = par.attr_real("f_g");
    if (std::abs(fg - p.scales.force()) > 1e-6 * p.scales.force())
      throw InputError(s.item(fmt::format("parameters/f_g = {:g} N disagrees with rho g (pi/6) d_p^3 = {:g} N (§2)",
                                          fg, p.scales.force())));
  }
  return p;
}

RunData read_run(const std::filesystem::path& path) {
  const Source s{path};
  h5::Reader reader(path);  // throws h5::IncompleteFile for an unfinished file
  const auto& root = reader.root();
  if (root.has_attr("kind") && root.attr_string("kind") == "wetshear settled packing")
    throw InputError(s.item("this is a settled packing (wetshear-dem fill), not a run file: calibrate the run file that "
                            "`wetshear-dem run --packing` writes from it"));
  for (const char* g : {"parameters", "timeseries", "fields"})
    if (!root.has(g)) throw InputError(s.item(fmt::format("missing group /{}", g)));
  RunData run;
  run.path = path;
  const h5::Group par = root.open_group("parameters");
  run.par = read_contact_parameters(path, par);
  RunParameters& p = run.par;
  const auto R = [&](const std::string& n) { return real_attr(s, par, "parameters", n); };
  p.geometry = {R("R_o"), R("R_i"), R("R_s"), R("H"), R("Phi")};
  p.H_bed = R("bed_height");
  p.omega_rot = R("omega_rot");
  for (double v : {p.geometry.R_o, p.geometry.H, p.geometry.Phi, p.H_bed})
    if (!(v > 0.0) || !std::isfinite(v))
      throw InputError(s.item("parameters: R_o, H, Phi and bed_height must be positive and finite"));

  const h5::Group ts = root.open_group("timeseries");
  run.t = dataset(s, ts, "timeseries", "t");
  run.torque_net = dataset(s, ts, "timeseries", "torque_net");
  run.torque_outer = dataset(s, ts, "timeseries", "torque_outer");
  run.torque_inner = dataset(s, ts, "timeseries", "torque_inner");
  for (const auto* v : {&run.torque_net, &run.torque_outer, &run.torque_inner})
    if (run.t.size() != v->size())
      throw InputError(s.item("timeseries/t and the torque series (torque_net, torque_outer, torque_inner) differ in length"));

  const h5::Group f = root.open_group("fields");
  const auto r = dataset(s, f, "fields", "r");
  const auto z = dataset(s, f, "fields", "z");
  run.t_start = real_attr(s, f, "fields", "t_start");
  run.t_end = real_attr(s, f, "fields", "t_end");
  run.gammadot = field(s, f, r, z, "gammadot");
  run.pressure = field(s, f, r, z, "P");
  run.shear_stress = field(s, f, r, z, "tau");
  run.omega = field(s, f, r, z, "omega");
  run.solid_fraction = field(s, f, r, z, "solid_fraction");
  if (f.has("stress_rphi") && f.has("stress_phiz")) {
    run.stress_rphi = field(s, f, r, z, "stress_rphi");
    run.stress_phiz = field(s, f, r, z, "stress_phiz");
  }
  return run;
}

}  // namespace ws::calib
