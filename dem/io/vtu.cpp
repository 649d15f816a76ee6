// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/io/vtu.hpp"

#include <fmt/format.h>

#include <cstring>
#include <type_traits>

#include "common/files.hpp"
#include "wetshear_version.hpp"

namespace ws::dem::io {

std::string provenance_text() {
  return fmt::format("wetshear {} (git {}, {}{})", kVersion, kGitDescribe, kGitHash, kGitDirty ? ", dirty" : "");
}

namespace {

template <class T>
constexpr const char* vtk_type() {
  if constexpr (std::is_same_v<T, double>) return "Float64";
  if constexpr (std::is_same_v<T, std::int64_t>) return "Int64";
  if constexpr (std::is_same_v<T, std::int32_t>) return "Int32";
  if constexpr (std::is_same_v<T, std::uint32_t>) return "UInt32";
  if constexpr (std::is_same_v<T, std::uint8_t>) return "UInt8";
}

/// Collects DataArray tags (format="appended") and the raw block they point into:
/// per array a UInt64 byte count, then the little-endian values (the host order on x86).
class Appended {
 public:
  template <class T>
  std::string array(const std::string& name, int components, const std::vector<T>& v) {
    std::string tag = fmt::format("<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"appended\" "
                                  "offset=\"{}\"/>\n",
                                  vtk_type<T>(), name, components, blob_.size());
    const std::uint64_t bytes = v.size() * sizeof(T);
    blob_.append(reinterpret_cast<const char*>(&bytes), sizeof bytes);
    if (bytes) blob_.append(reinterpret_cast<const char*>(v.data()), bytes);
    return tag;
  }
  std::string array(const std::string& name, const std::vector<Vec3>& v) {
    std::vector<double> flat;
    flat.reserve(3 * v.size());
    for (const Vec3& x : v) flat.insert(flat.end(), {x.x, x.y, x.z});
    return array(name, 3, flat);
  }
  std::string tail() const { return "<AppendedData encoding=\"raw\">\n_" + blob_ + "\n</AppendedData>\n</VTKFile>\n"; }

 private:
  std::string blob_;
};

std::string head(const char* type, double t) {
  return fmt::format("<?xml version=\"1.0\"?>\n<!-- {} -->\n<VTKFile type=\"{}\" version=\"1.0\" byte_order=\"LittleEndian\" "
                     "header_type=\"UInt64\">\n",
                     provenance_text(), type) +
         fmt::format("<{}>\n", type) + fmt::format("<!-- t = {:.9g} s -->\n", t);
}

std::string time_field(Appended& ap, double t) {
  return "<FieldData>\n" + ap.array("TimeValue", 1, std::vector<double>{t}) + "</FieldData>\n";
}

}  // namespace

void write_vtu(const std::filesystem::path& path, const Particles& p, const std::vector<std::uint16_t>& coordination,
               const std::vector<std::uint16_t>& bridges, double t) {
  const std::size_t n = p.size();
  Appended ap;
  std::string s = head("UnstructuredGrid", t) + time_field(ap, t);
  s += fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", n, n);
  s += "<Points>\n" + ap.array("position", p.pos) + "</Points>\n";
  s += "<PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  s += ap.array("radius", 1, p.radius);
  s += ap.array("velocity", p.vel);
  s += ap.array("angular_velocity", p.omega);
  s += ap.array("force", p.force);
  s += ap.array("id", 1, p.id);
  std::vector<std::int32_t> group(n), coord(n), br(n);
  for (std::size_t i = 0; i < n; ++i) {
    group[i] = p.is_free(i) ? 0 : static_cast<int>(p.group[i]);
    coord[i] = i < coordination.size() ? coordination[i] : 0;
    br[i] = i < bridges.size() ? bridges[i] : 0;
  }
  s += ap.array("group", 1, group) + ap.array("coordination", 1, coord) + ap.array("bridges", 1, br);
  s += "</PointData>\n";
  // One vertex cell (VTK type 1) per particle, so every ParaView representation shows them.
  std::vector<std::int64_t> conn(n), offs(n);
  for (std::size_t i = 0; i < n; ++i) {
    conn[i] = static_cast<std::int64_t>(i);
    offs[i] = static_cast<std::int64_t>(i + 1);
  }
  s += "<Cells>\n" + ap.array("connectivity", 1, conn) + ap.array("offsets", 1, offs) +
       ap.array("types", 1, std::vector<std::uint8_t>(n, 1)) + "</Cells>\n";
  s += "</Piece>\n</UnstructuredGrid>\n" + ap.tail();
  write_text_atomic(path, s);
}

void write_contacts_vtp(const std::filesystem::path& path, std::span<const ContactLine> lines, double t) {
  const std::size_t m = lines.size();
  Appended ap;
  std::string s = head("PolyData", t) + time_field(ap, t);
  s += fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" "
                   "NumberOfPolys=\"0\">\n",
                   2 * m, m);
  std::vector<Vec3> pts;
  std::vector<double> fn(m), ft(m), ov(m);
  std::vector<std::uint32_t> ia(m), ib(m);
  std::vector<std::uint8_t> touching(m), bridge(m);
  std::vector<std::int64_t> conn(2 * m), offs(m);
  pts.reserve(2 * m);
  for (std::size_t k = 0; k < m; ++k) {
    const ContactLine& c = lines[k];
    pts.push_back(c.a);
    pts.push_back(c.b);
    fn[k] = c.f_normal;
    ft[k] = c.f_tangential;
    ov[k] = c.overlap;
    ia[k] = c.id_a;
    ib[k] = c.id_b;
    touching[k] = c.touching;
    bridge[k] = c.bridge;
    conn[2 * k] = static_cast<std::int64_t>(2 * k);
    conn[2 * k + 1] = static_cast<std::int64_t>(2 * k + 1);
    offs[k] = static_cast<std::int64_t>(2 * k + 2);
  }
  s += "<Points>\n" + ap.array("position", pts) + "</Points>\n";
  s += "<CellData Scalars=\"normal_force\">\n";
  s += ap.array("normal_force", 1, fn) + ap.array("tangential_force", 1, ft) + ap.array("overlap", 1, ov);
  s += ap.array("id_a", 1, ia) + ap.array("id_b", 1, ib) + ap.array("touching", 1, touching) +
       ap.array("bridge", 1, bridge);
  s += "</CellData>\n";
  s += "<Lines>\n" + ap.array("connectivity", 1, conn) + ap.array("offsets", 1, offs) + "</Lines>\n";
  s += "</Piece>\n</PolyData>\n" + ap.tail();
  write_text_atomic(path, s);
}

void write_vts(const std::filesystem::path& path, std::size_t nx, std::size_t ny, std::size_t nz,
               const std::vector<Vec3>& points, const std::vector<NamedArray>& point_data) {
  Appended ap;
  const std::string extent = fmt::format("0 {} 0 {} 0 {}", nx - 1, ny - 1, nz - 1);
  std::string s = fmt::format("<?xml version=\"1.0\"?>\n<!-- {} -->\n<VTKFile type=\"StructuredGrid\" version=\"1.0\" "
                              "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
                              provenance_text());
  s += fmt::format("<StructuredGrid WholeExtent=\"{}\">\n<Piece Extent=\"{}\">\n", extent, extent);
  s += "<Points>\n" + ap.array("position", points) + "</Points>\n<PointData>\n";
  for (const NamedArray& a : point_data) s += ap.array(a.name, 1, a.values);
  s += "</PointData>\n</Piece>\n</StructuredGrid>\n" + ap.tail();
  write_text_atomic(path, s);
}

void write_pvd(const std::filesystem::path& path, const std::vector<PvdEntry>& entries) {
  std::string s = fmt::format("<?xml version=\"1.0\"?>\n<!-- {} -->\n<VTKFile type=\"Collection\" version=\"0.1\">\n"
                              "<Collection>\n",
                              provenance_text());
  for (const auto& e : entries)
    s += fmt::format("<DataSet timestep=\"{:.9g}\" part=\"{}\" file=\"{}\"/>\n", e.t, e.part, e.file);
  s += "</Collection>\n</VTKFile>\n";
  write_text_atomic(path, s);
}

}  // namespace ws::dem::io
