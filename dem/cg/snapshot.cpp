// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/cg/snapshot.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "common/error.hpp"

namespace ws::dem::cg {
namespace {

std::vector<double> flat(std::span<const Vec3> v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const Vec3& x : v) out.insert(out.end(), {x.x, x.y, x.z});
  return out;
}

std::vector<Vec3> unflat(const h5::Group& g, const std::string& name, std::size_t n) {
  std::vector<std::size_t> dims;
  const std::vector<double> d = g.read(name, &dims);
  if (d.size() != 3 * n) throw InputError(fmt::format("snapshot dataset '{}': {} values, expected {} x 3", name, d.size(), n));
  std::vector<Vec3> out(n);
  for (std::size_t k = 0; k < n; ++k) out[k] = {d[3 * k], d[3 * k + 1], d[3 * k + 2]};
  return out;
}

template <class T>
std::vector<std::int64_t> widen(std::span<const T> v) {
  return {v.begin(), v.end()};
}

template <class T>
std::vector<T> narrow(const h5::Group& g, const std::string& name) {
  const std::vector<std::int64_t> d = g.read_int(name);
  return {d.begin(), d.end()};
}

/// Copy every attribute of `from` to `to` by its HDF5 type class (float, integer, string, boolean).
void copy_attributes(const h5::Group& from, h5::Group& to, const std::string& skip = "") {
  for (const std::string& name : from.attr_names()) {
    if (name == skip) continue;
    h5::Handle a(H5Aopen(from.id(), name.c_str(), H5P_DEFAULT), H5Aclose, "open attribute " + name);
    h5::Handle t(H5Aget_type(a.get()), H5Tclose, "attribute type " + name);
    switch (H5Tget_class(t.get())) {
      case H5T_FLOAT: to.attr(name, from.attr_real(name)); break;
      case H5T_INTEGER: to.attr(name, from.attr_int(name)); break;
      case H5T_STRING: to.attr(name, from.attr_string(name)); break;
      case H5T_ENUM: to.attr(name, from.attr_bool(name)); break;  // booleans
      default: break;  // not written by wetshear; left out
    }
  }
}

}  // namespace

std::string snapshot_name(std::size_t index) { return fmt::format("{:06d}", index); }

void write_snapshot(h5::Group& g, const ParticleView& p, std::span<const ContactView> contacts, double time) {
  const std::size_t n = p.size(), m = contacts.size();
  g.attr("time", time, "s");
  g.write_nd("pos", flat(p.pos), {n, 3}, "m");
  g.write_nd("vel", flat(p.vel), {n, 3}, "m/s");
  g.write("mass", p.mass, "kg");
  g.write("radius", p.radius, "m");
  g.write_int("is_free", widen(p.is_free), {n}, "1 = free, 0 = wall particle");
  g.write_int("bridges", widen(p.bridges), {p.bridges.size()}, "liquid bridges per particle");
  std::vector<std::int64_t> ij, touching;
  std::vector<Vec3> xi, xj, cp, f;
  for (const ContactView& c : contacts) {
    ij.insert(ij.end(), {c.i, c.j});
    touching.push_back(c.touching ? 1 : 0);
    xi.push_back(c.xi);
    xj.push_back(c.xj);
    cp.push_back(c.contact_point);
    f.push_back(c.force);
  }
  g.write_int("contact_ij", ij, {m, 2}, "particle indices i (free), j");
  g.write_nd("contact_xi", flat(xi), {m, 3}, "m");
  g.write_nd("contact_xj", flat(xj), {m, 3}, "m", "image position of j used for the force");
  g.write_nd("contact_point", flat(cp), {m, 3}, "m");
  g.write_nd("contact_force", flat(f), {m, 3}, "N", "force on i from j");
  g.write_int("contact_touching", touching, {m}, "1 = overlap >= 0");
}

Snapshot read_snapshot(const h5::Group& g) {
  Snapshot s;
  s.time = g.attr_real("time");
  s.mass = g.read("mass");
  const std::size_t n = s.mass.size();
  s.pos = unflat(g, "pos", n);
  s.vel = unflat(g, "vel", n);
  s.radius = g.read("radius");
  s.is_free = narrow<std::uint8_t>(g, "is_free");
  s.bridges = narrow<std::uint16_t>(g, "bridges");
  const std::vector<std::int64_t> ij = g.read_int("contact_ij"), touching = g.read_int("contact_touching");
  const std::size_t m = touching.size();
  if (ij.size() != 2 * m) throw InputError("snapshot: contact_ij and contact_touching differ in length");
  const std::vector<Vec3> xi = unflat(g, "contact_xi", m), xj = unflat(g, "contact_xj", m),
                          cp = unflat(g, "contact_point", m), f = unflat(g, "contact_force", m);
  s.contacts.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    ContactView& c = s.contacts[k];
    c.i = static_cast<std::uint32_t>(ij[2 * k]);
    c.j = static_cast<std::uint32_t>(ij[2 * k + 1]);
    c.xi = xi[k];
    c.xj = xj[k];
    c.contact_point = cp[k];
    c.force = f[k];
    c.touching = touching[k] != 0;
  }
  return s;
}

std::vector<std::string> snapshot_names(const h5::Group& snapshots) {
  H5G_info_t info;
  if (H5Gget_info(snapshots.id(), &info) < 0) throw h5::Error("HDF5: H5Gget_info on /snapshots failed");
  std::vector<std::string> names;
  for (hsize_t k = 0; k < info.nlinks; ++k) {
    const ssize_t len = H5Lget_name_by_idx(snapshots.id(), ".", H5_INDEX_NAME, H5_ITER_INC, k, nullptr, 0, H5P_DEFAULT);
    if (len < 0) throw h5::Error("HDF5: H5Lget_name_by_idx on /snapshots failed");
    std::string s(static_cast<std::size_t>(len) + 1, '\0');
    H5Lget_name_by_idx(snapshots.id(), ".", H5_INDEX_NAME, H5_ITER_INC, k, s.data(), s.size(), H5P_DEFAULT);
    s.resize(static_cast<std::size_t>(len));
    names.push_back(s);
  }
  std::sort(names.begin(), names.end());
  return names;
}

void recompute(const std::filesystem::path& run_file, Options options, double t0, double t1,
               const std::filesystem::path& out_file, std::optional<Grid> grid) {
  const h5::Reader in(run_file);
  const h5::Group& root = in.root();
  if (!root.has("snapshots"))
    throw InputError(fmt::format("{}: the run kept no snapshots (/snapshots is missing); rerun with snapshot "
                                 "output enabled to recompute the fields", run_file.string()));
  const h5::Group snaps = root.open_group("snapshots");
  const std::vector<std::string> names = snapshot_names(snaps);
  if (names.empty()) throw InputError(fmt::format("{}: /snapshots holds no snapshot", run_file.string()));
  if (!(options.wedge_angle > 0)) {
    if (!root.has("parameters") || !root.open_group("parameters").has_attr("Phi"))
      throw InputError(fmt::format("{}: no /parameters attribute Phi; give the wedge angle", run_file.string()));
    options.wedge_angle = root.open_group("parameters").attr_real("Phi");
  }
  if (!grid) {
    if (!root.has("fields"))
      throw InputError(fmt::format("{}: no /fields to take the grid from; give the grid", run_file.string()));
    const h5::Group fg = root.open_group("fields");
    const std::vector<double> r = fg.read("r"), z = fg.read("z");
    if (r.size() < 2 || z.empty()) throw InputError(fmt::format("{}: /fields has fewer than 2 r nodes", run_file.string()));
    grid = Grid{r.front(), r.back(), z.front(), z.back(), r[1] - r[0]};
  }
  options.t_start = t0;
  options.t_end = t1;
  Accumulator acc(*grid, options);
  double t_min = 0, t_max = 0;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const h5::Group g = snaps.open_group(names[k]);
    const double t = g.attr_real("time");
    t_min = k ? std::min(t_min, t) : t;
    t_max = k ? std::max(t_max, t) : t;
    if (!(t >= t0 && t <= t1)) continue;  // read the arrays only of the snapshots used
    const Snapshot s = read_snapshot(g);
    acc.add(s.view(), s.contacts, s.time);
  }
  if (acc.n_snapshots() == 0)
    throw InputError(fmt::format("{}: no snapshot in the window [{}, {}] s; the {} stored snapshots span [{}, {}] s",
                                 run_file.string(), t0, t1, names.size(), t_min, t_max));
  const Fields fields = acc.finish();

  h5::Writer out(out_file);
  copy_attributes(root, out.root(), h5::kCompleteAttr);
  out.root().attr("recomputed_from", run_file.string());
  if (root.has("parameters")) {
    h5::Group params = out.root().create_group("parameters");
    copy_attributes(root.open_group("parameters"), params);
  }
  // The time series travel along unchanged, so the file is a complete run file for
  // `wetshear-calibrate run` (its torque window is the fields' window).
  // Copied column by column through h5::Group, not with H5Ocopy: on a full disk HDF5 1.10's
  // H5Ocopy crashed (SIGSEGV in H5T_close_real) instead of failing (docs/reliability.md).
  if (root.has("timeseries")) {
    const h5::Group ts = root.open_group("timeseries");
    h5::Group copy = out.root().create_group("timeseries");
    for (const std::string& name : snapshot_names(ts)) {
      std::vector<std::size_t> dims;
      const std::vector<double> column = ts.read(name, &dims);
      const h5::Group ds(h5::Handle(H5Oopen(ts.id(), name.c_str(), H5P_DEFAULT), H5Oclose, "open " + name));
      copy.write_nd(name, column, dims, ts.dataset_unit(name),
                    ds.has_attr("description") ? ds.attr_string("description") : "");
    }
    copy.attach_scales({"t"});  // the time axis as a dimension scale of every column
  }
  h5::Group fg = out.root().create_group("fields");
  write_fields(fg, fields);
  out.commit();
}

}  // namespace ws::dem::cg
