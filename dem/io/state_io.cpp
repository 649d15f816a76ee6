// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/io/state_io.hpp"

#include <cstring>

namespace ws::dem::io {
namespace {
static_assert(sizeof(Vec3) == 3 * sizeof(double));

template <class T>
std::vector<std::int64_t> to_i64(const std::vector<T>& v) {
  std::vector<std::int64_t> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = static_cast<std::int64_t>(v[i]);
  return out;
}
template <class T>
std::vector<T> from_i64(const std::vector<std::int64_t>& v) {
  std::vector<T> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = static_cast<T>(v[i]);
  return out;
}
}  // namespace

void write_vec3(h5::Group& g, const std::string& name, const std::vector<Vec3>& v, const std::string& unit,
                const std::string& description) {
  g.write_nd(name, std::span<const double>(reinterpret_cast<const double*>(v.data()), 3 * v.size()), {v.size(), 3},
             unit, description);
}

std::vector<Vec3> read_vec3(const h5::Group& g, const std::string& name) {
  const auto d = g.read(name);
  std::vector<Vec3> v(d.size() / 3);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = {d[3 * i], d[3 * i + 1], d[3 * i + 2]};
  return v;
}

void write_particles(h5::Group& g, const Particles& p) {
  // Descriptions (issue 33): what each column is, for a reader of /final or of a packing.
  write_vec3(g, "pos", p.pos, "m", "particle centre (x, y, z), the cell's axis along z");
  write_vec3(g, "vel", p.vel, "m/s", "translational velocity");
  write_vec3(g, "omega", p.omega, "rad/s", "angular velocity");
  write_vec3(g, "force", p.force, "N", "force on the particle at the last step");
  write_vec3(g, "torque", p.torque, "N m", "torque on the particle about its centre at the last step");
  write_vec3(g, "ref_pos", p.ref_pos, "m",
             "rotating wall particles: the position at the reference time of their prescribed motion");
  g.write("radius", p.radius, "m", "particle radius");
  g.write("mass", p.mass, "kg", "particle mass");
  g.write("inertia", p.inertia, "kg m^2", "moment of inertia of the sphere about its centre");
  const auto n = p.size();
  g.write_int("kind", to_i64(std::vector<std::uint8_t>(reinterpret_cast<const std::uint8_t*>(p.kind.data()),
                                                       reinterpret_cast<const std::uint8_t*>(p.kind.data()) + n)),
              {n}, "0 free, 1 fixed, 2 rotating");
  g.write_int("group", to_i64(p.group), {n}, "0 bulk, 1 outer, 2 inner");
  g.write_int("id", to_i64(p.id), {n}, "persistent particle id");
}

Particles read_particles(const h5::Group& g) {
  Particles p;
  p.pos = read_vec3(g, "pos");
  p.vel = read_vec3(g, "vel");
  p.omega = read_vec3(g, "omega");
  p.force = read_vec3(g, "force");
  p.torque = read_vec3(g, "torque");
  p.ref_pos = read_vec3(g, "ref_pos");
  p.radius = g.read("radius");
  p.mass = g.read("mass");
  p.inertia = g.read("inertia");
  const auto kinds = from_i64<std::uint8_t>(g.read_int("kind"));
  p.kind.resize(kinds.size());
  for (std::size_t i = 0; i < kinds.size(); ++i) p.kind[i] = static_cast<Kind>(kinds[i]);
  p.group = from_i64<std::uint8_t>(g.read_int("group"));
  p.id = from_i64<std::uint32_t>(g.read_int("id"));
  const std::size_t n = p.pos.size();
  p.inv_mass.resize(n);
  p.inv_inertia.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    p.inv_mass[i] = p.kind[i] == Kind::Free ? 1.0 / p.mass[i] : 0.0;
    p.inv_inertia[i] = p.kind[i] == Kind::Free ? 1.0 / p.inertia[i] : 0.0;
  }
  return p;
}

void write_state(h5::Group& g, const EngineState& s) {
  auto pg = g.create_group("particles");
  write_particles(pg, s.particles);
  const std::size_t m = s.pairs.size();
  std::vector<std::int64_t> pairs(3 * m);
  std::vector<double> xi(3 * m);
  std::vector<std::int64_t> bridge(m);
  for (std::size_t k = 0; k < m; ++k) {
    pairs[3 * k] = s.pairs[k].a;
    pairs[3 * k + 1] = s.pairs[k].b;
    pairs[3 * k + 2] = s.pairs[k].image;
    xi[3 * k] = s.history[k].xi.x;
    xi[3 * k + 1] = s.history[k].xi.y;
    xi[3 * k + 2] = s.history[k].xi.z;
    bridge[k] = s.history[k].bridge;
  }
  g.write_int("pairs", pairs, {m, 3}, "a, b, image");
  g.write_nd("xi", xi, {m, 3}, "m", "tangential spring per pair");
  g.write_int("bridge", bridge, {m}, "bridge exists per pair");
  write_vec3(g, "build_pos", s.build_pos, "m");
  // Per-pair results of the last step (used by the statistics of the next output row).
  std::vector<double> res(15 * s.results.size());
  for (std::size_t k = 0; k < s.results.size(); ++k) {
    const PairResult& r = s.results[k];
    const double v[15] = {r.force.x, r.force.y, r.force.z, r.torque_a.x, r.torque_a.y, r.torque_a.z,
                          r.torque_b.x, r.torque_b.y, r.torque_b.z, r.contact_point.x, r.contact_point.y,
                          r.contact_point.z, r.delta, r.f_normal, r.f_adhesive};
    std::memcpy(&res[15 * k], v, sizeof v);
  }
  g.write_nd("results", res, {s.results.size(), 15}, "SI");
  std::vector<std::int64_t> flags(s.results.size());
  for (std::size_t k = 0; k < s.results.size(); ++k)
    flags[k] = (s.results[k].touching ? 1 : 0) | (s.results[k].interacting ? 2 : 0);
  g.write_int("result_flags", flags, {flags.size()}, "1 touching, 2 interacting");
  g.attr("t", s.t, "s");
  g.attr("t_ref", s.t_ref, "s");
  g.attr("steps", static_cast<long long>(s.steps));
}

EngineState read_state(const h5::Group& g) {
  EngineState s;
  s.particles = read_particles(g.open_group("particles"));
  const auto pairs = g.read_int("pairs");
  const auto xi = g.read("xi");
  const auto bridge = g.read_int("bridge");
  const std::size_t m = bridge.size();
  s.pairs.resize(m);
  s.history.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    s.pairs[k] = {static_cast<std::uint32_t>(pairs[3 * k]), static_cast<std::uint32_t>(pairs[3 * k + 1]),
                  static_cast<std::int8_t>(pairs[3 * k + 2])};
    s.history[k].xi = {xi[3 * k], xi[3 * k + 1], xi[3 * k + 2]};
    s.history[k].bridge = static_cast<std::uint8_t>(bridge[k]);
  }
  s.build_pos = read_vec3(g, "build_pos");
  const auto res = g.read("results");
  const auto flags = g.read_int("result_flags");
  s.results.resize(flags.size());
  for (std::size_t k = 0; k < flags.size(); ++k) {
    const double* v = &res[15 * k];
    PairResult& r = s.results[k];
    r.force = {v[0], v[1], v[2]};
    r.torque_a = {v[3], v[4], v[5]};
    r.torque_b = {v[6], v[7], v[8]};
    r.contact_point = {v[9], v[10], v[11]};
    r.delta = v[12];
    r.f_normal = v[13];
    r.f_adhesive = v[14];
    r.touching = (flags[k] & 1) != 0;
    r.interacting = (flags[k] & 2) != 0;
  }
  s.t = g.attr_real("t");
  s.t_ref = g.attr_real("t_ref");
  s.steps = static_cast<std::uint64_t>(g.attr_int("steps"));
  return s;
}

}  // namespace ws::dem::io
