// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// HDF5 form of particles and engine state (packings and checkpoints). Bit-exact: doubles
// are stored as IEEE doubles, so a restart continues bitwise identically.
#include "common/h5.hpp"
#include "dem/engine.hpp"
#include "dem/particles.hpp"

namespace ws::dem::io {

void write_particles(h5::Group& g, const Particles& p);
Particles read_particles(const h5::Group& g);

void write_state(h5::Group& g, const EngineState& s);
EngineState read_state(const h5::Group& g);

void write_vec3(h5::Group& g, const std::string& name, const std::vector<Vec3>& v, const std::string& unit,
                const std::string& description = "");
std::vector<Vec3> read_vec3(const h5::Group& g, const std::string& name);

}  // namespace ws::dem::io
