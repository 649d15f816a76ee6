// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// XDMF sidecars that let ParaView (or VisIt) open the coarse-grained fields of a run file
// (docs/run-file.md /fields): "RUN.h5.xmf" next to "RUN.h5". The XDMF only describes; the
// numbers stay in the HDF5 file, referenced as "RUN.h5:/fields/NAME".
//
// The fields are (nr, nz) arrays, z varying fastest. The grid is therefore written as a
// structured mesh with explicit point coordinates (the point of array index [a][b] is at
// x = r_a, y = z_b), so no reader can swap the axes: ParaView shows r to the right and z up.
//
// The revolved view sweeps the same (r, z) fields over the wedge angle: a 3-D structured
// grid (VTK .vts, binary; ParaView's XDMF3 reader cannot repeat an array) of nz x nr x n_phi
// points at (r cos phi, r sin phi, z), phi in [0, wedge angle], in the frame of the particle
// snapshots, so the shear band appears in the cell's own shape.
#include <filesystem>
#include <string>
#include <vector>

namespace ws::dem::io {

/// What an XDMF sidecar describes, read from a complete run file (or cg output).
struct FieldsLayout {
  std::vector<double> r, z;          ///< node coordinates [m]
  std::vector<std::string> fields;   ///< datasets of /fields with shape (nr, nz), name order
  double wedge_angle = 0.0;          ///< [rad], /fields or /parameters Phi
  std::string provenance;            ///< the run file's writer (version, git)
};
FieldsLayout read_fields_layout(const std::filesystem::path& h5_file);

/// The (r, z) sidecar's path: "<h5_file>.xmf".
std::filesystem::path xdmf_path(const std::filesystem::path& h5_file);
/// The revolved view's path: "<h5_file>.revolved.vts".
std::filesystem::path revolved_vts_path(const std::filesystem::path& h5_file);

/// Write the (r, z) sidecar of `h5_file` (atomically); returns its path.
std::filesystem::path write_fields_xdmf(const std::filesystem::path& h5_file);
/// The checks write_revolved_vts makes before it writes (InputError, exit 2): 2 <= n_phi <=
/// 720, and a wedge angle in the file.
void check_revolved_vts(const std::filesystem::path& h5_file, int n_phi);
/// Write the revolved view with n_phi >= 2 angular nodes over the wedge; returns its path.
std::filesystem::path write_revolved_vts(const std::filesystem::path& h5_file, int n_phi);

}  // namespace ws::dem::io
