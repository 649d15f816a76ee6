// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/io/xdmf.hpp"

#include <fmt/format.h>

#include <cmath>

#include "common/error.hpp"
#include "common/files.hpp"
#include "common/h5.hpp"
#include "dem/io/vtu.hpp"

namespace ws::dem::io {
namespace {

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string header(const FieldsLayout& L, const std::string& grid_comment) {
  std::string s = "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n";
  s += "<!-- " + xml_escape(provenance_text()) + " -->\n";
  s += "<!-- " + grid_comment + " -->\n";
  s += "<Xdmf Version=\"2.0\">\n<Domain>\n";
  s += fmt::format("<Information Name=\"written_by\" Value=\"{}\"/>\n", xml_escape(provenance_text()));
  s += fmt::format("<Information Name=\"run_file_written_by\" Value=\"{}\"/>\n", xml_escape(L.provenance));
  return s;
}

/// One <Attribute> per field, referencing its (nr, nz) dataset.
std::string attributes(const FieldsLayout& L, const std::string& h5_name) {
  std::string s;
  for (const std::string& f : L.fields)
    s += fmt::format("<Attribute Name=\"{}\" AttributeType=\"Scalar\" Center=\"Node\">\n<DataItem Dimensions=\"{} {}\" "
                     "NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{}:/fields/{}</DataItem>\n</Attribute>\n",
                     f, L.r.size(), L.z.size(), xml_escape(h5_name), f);
  return s;
}

}  // namespace

FieldsLayout read_fields_layout(const std::filesystem::path& h5_file) {
  const h5::Reader in(h5_file);
  const h5::Group& root = in.root();
  if (!root.has("fields"))
    throw InputError(fmt::format("{}: no /fields (the run had no coarse-graining snapshot)", h5_file.string()));
  const h5::Group f = root.open_group("fields");
  FieldsLayout L;
  L.r = f.read("r");
  L.z = f.read("z");
  for (const std::string& name : f.dataset_names()) {
    if (name == "r" || name == "z") continue;
    std::vector<std::size_t> dims;
    f.read(name, &dims);
    if (dims.size() == 2 && dims[0] == L.r.size() && dims[1] == L.z.size()) L.fields.push_back(name);
  }
  if (f.has_attr("wedge_angle")) L.wedge_angle = f.attr_real("wedge_angle");
  if (!(L.wedge_angle > 0) && root.has("parameters") && root.open_group("parameters").has_attr("Phi"))
    L.wedge_angle = root.open_group("parameters").attr_real("Phi");
  const auto text = [&](const char* a) { return root.has_attr(a) ? root.attr_string(a) : std::string("?"); };
  L.provenance = fmt::format("wetshear {} (git {}{})", text("wetshear_version"), text("git"),
                             root.has_attr("git_hash") ? ", " + text("git_hash") : std::string());
  return L;
}

std::filesystem::path xdmf_path(const std::filesystem::path& h5_file) { return h5_file.string() + ".xmf"; }
std::filesystem::path revolved_vts_path(const std::filesystem::path& h5_file) {
  return h5_file.string() + ".revolved.vts";
}

std::filesystem::path write_fields_xdmf(const std::filesystem::path& h5_file) {
  const FieldsLayout L = read_fields_layout(h5_file);
  const std::size_t nr = L.r.size(), nz = L.z.size();
  std::string s = header(L, "the (r, z) fields of /fields: x = r [m], y = z [m]; arrays are (nr, nz), z fastest");
  s += "<Grid Name=\"fields_rz\" GridType=\"Uniform\">\n";
  s += fmt::format("<Topology TopologyType=\"2DSMesh\" Dimensions=\"{} {}\"/>\n", nr, nz);
  s += "<Geometry GeometryType=\"XYZ\">\n";
  s += fmt::format("<DataItem Dimensions=\"{} {} 3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">\n", nr, nz);
  for (std::size_t a = 0; a < nr; ++a)
    for (std::size_t b = 0; b < nz; ++b) s += fmt::format("{:.9g} {:.9g} 0\n", L.r[a], L.z[b]);
  s += "</DataItem>\n</Geometry>\n";
  s += attributes(L, h5_file.filename().string());
  s += "</Grid>\n</Domain>\n</Xdmf>\n";
  const auto out = xdmf_path(h5_file);
  write_text_atomic(out, s);
  return out;
}

void check_revolved_vts(const std::filesystem::path& h5_file, int n_phi) {
  if (n_phi < 2 || n_phi > 720) throw InputError(fmt::format("--revolve {}: expected 2 .. 720 angular nodes", n_phi));
  if (!(read_fields_layout(h5_file).wedge_angle > 0))
    throw InputError(fmt::format("{}: no wedge angle (/fields wedge_angle or /parameters Phi)", h5_file.string()));
}

std::filesystem::path write_revolved_vts(const std::filesystem::path& h5_file, int n_phi) {
  check_revolved_vts(h5_file, n_phi);
  const FieldsLayout L = read_fields_layout(h5_file);
  const std::size_t nr = L.r.size(), nz = L.z.size(), np = static_cast<std::size_t>(n_phi);
  // VTK order: the first index (here z) fastest, then r, then phi.
  std::vector<Vec3> pts;
  pts.reserve(np * nr * nz);
  for (std::size_t k = 0; k < np; ++k) {
    const double phi = L.wedge_angle * static_cast<double>(k) / static_cast<double>(np - 1);
    for (std::size_t a = 0; a < nr; ++a)
      for (std::size_t b = 0; b < nz; ++b) pts.push_back({L.r[a] * std::cos(phi), L.r[a] * std::sin(phi), L.z[b]});
  }
  const h5::Reader in(h5_file);
  const h5::Group f = in.root().open_group("fields");
  std::vector<NamedArray> data;
  for (const std::string& name : L.fields) {
    const std::vector<double> v = f.read(name);  // [a * nz + b]
    NamedArray arr{name, {}};
    arr.values.reserve(np * v.size());
    for (std::size_t k = 0; k < np; ++k) arr.values.insert(arr.values.end(), v.begin(), v.end());
    data.push_back(std::move(arr));
  }
  const auto out = revolved_vts_path(h5_file);
  write_vts(out, nz, nr, np, pts, data);
  return out;
}

}  // namespace ws::dem::io
