#include "dem/io/vtu.hpp"

#include "common/files.hpp"

#include <fmt/format.h>

#include <fstream>
#include <stdexcept>

namespace ws::dem::io {
void write_vtu(const std::filesystem::path& path, const Particles& p, const std::vector<std::uint16_t>& coordination,
               const std::vector<std::uint16_t>& bridges) {
  const std::size_t n = p.size();
  std::string s;
  s.reserve(200 * n + 2000);
  s += "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  s += fmt::format("<UnstructuredGrid><Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", n, n);
  s += "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto& x : p.pos) s += fmt::format("{:.9g} {:.9g} {:.9g}\n", x.x, x.y, x.z);
  s += "</DataArray></Points>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  s += "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (double r : p.radius) s += fmt::format("{:.9g}\n", r);
  s += "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto& v : p.vel) s += fmt::format("{:.9g} {:.9g} {:.9g}\n", v.x, v.y, v.z);
  s += "</DataArray>\n<DataArray type=\"Int32\" Name=\"group\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) s += fmt::format("{}\n", p.is_free(i) ? 0 : static_cast<int>(p.group[i]));
  s += "</DataArray>\n<DataArray type=\"Int32\" Name=\"coordination\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) s += fmt::format("{}\n", i < coordination.size() ? coordination[i] : 0);
  s += "</DataArray>\n<DataArray type=\"Int32\" Name=\"bridges\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) s += fmt::format("{}\n", i < bridges.size() ? bridges[i] : 0);
  // One vertex cell (VTK type 1) per particle, so every ParaView representation shows them.
  s += "</DataArray>\n</PointData>\n<Cells><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) s += fmt::format("{}\n", i);
  s += "</DataArray><DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) s += fmt::format("{}\n", i + 1);
  s += "</DataArray><DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) s += "1\n";
  s += "</DataArray></Cells>\n";
  s += "</Piece></UnstructuredGrid></VTKFile>\n";
  write_text_atomic(path, s);
}

void write_pvd(const std::filesystem::path& path, const std::vector<std::pair<double, std::string>>& entries) {
  std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& [t, f] : entries) s += fmt::format("<DataSet timestep=\"{:.9g}\" file=\"{}\"/>\n", t, f);
  s += "</Collection>\n</VTKFile>\n";
  write_text_atomic(path, s);
}

}  // namespace ws::dem::io
