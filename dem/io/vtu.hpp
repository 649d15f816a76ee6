#pragma once
// Particle snapshots for ParaView: VTK XML unstructured grid (.vtu, one vertex per
// particle) and a .pvd index of the series. Files are written atomically.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "dem/particles.hpp"

namespace ws::dem::io {

void write_vtu(const std::filesystem::path& path, const Particles& p, const std::vector<std::uint16_t>& coordination,
               const std::vector<std::uint16_t>& bridges);

/// Rewrite the .pvd index listing (time, file) pairs.
void write_pvd(const std::filesystem::path& path, const std::vector<std::pair<double, std::string>>& entries);

}  // namespace ws::dem::io
