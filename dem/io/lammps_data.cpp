// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/io/lammps_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>

#include "common/error.hpp"

namespace ws::dem::io {
namespace {

std::string trim_comment(const std::string& line) {
  const auto hash = line.find('#');
  std::string s = hash == std::string::npos ? line : line.substr(0, hash);
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

/// Limits of what the reader accepts (every value is also finite). The diameter and density
/// are those of particles.d_mean and particles.density; the atom count that of the particles
/// a run allows (dem/scene/params.cpp); speeds far beyond any granular flow.
constexpr double kMinDiameter = 1e-6, kMaxDiameter = 1.0;   // m
constexpr double kMaxDensity = 1e5;                         // kg/m^3
constexpr double kMaxBoxSize = 1e3;                         // m
constexpr double kMaxSpeed = 1e3;                           // m/s
constexpr double kMaxSpin = 1e7;                            // rad/s
constexpr std::uint64_t kMaxAtoms = 50'000'000;

/// The numbers of a section line, each finite; throws unless there are at least `min` of them.
std::vector<double> numbers(const std::string& s, std::size_t min, const std::string& where) {
  std::istringstream in(s);
  std::vector<double> v;
  std::string tok;
  while (in >> tok) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != tok.size()) throw InputError(fmt::format("{}: '{}' is not a number", where, tok));
    if (!std::isfinite(x)) throw InputError(fmt::format("{}: '{}' is not a finite number", where, tok));
    v.push_back(x);
  }
  if (v.size() < min) throw InputError(fmt::format("{}: expected at least {} numbers, found {}", where, min, v.size()));
  return v;
}

/// "N" of "N atoms": a plain decimal integer in [0, kMaxAtoms], parsed without overflow.
std::uint64_t atom_count(const std::string& tok, const std::string& where) {
  std::uint64_t n = 0;
  const auto [end, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), n);
  if (ec == std::errc::result_out_of_range || (ec == std::errc() && end == tok.data() + tok.size() && n > kMaxAtoms))
    throw InputError(fmt::format("{}: atom count {}: allowed at most {} (the particles a run allows)", where, tok,
                                 kMaxAtoms));
  if (ec != std::errc() || end != tok.data() + tok.size())
    throw InputError(fmt::format("{}: atom count '{}' is not a whole number >= 0", where, tok));
  return n;
}

void check_range(const std::string& where, const char* what, double x, double lo, double hi, const char* unit) {
  if (!(x >= lo && x <= hi))
    throw InputError(fmt::format("{}: {} {}: allowed [{}, {}] {}", where, what, x, lo, hi, unit));
}

std::uint64_t atom_id(double x, const std::string& where) {
  if (!(x >= 1.0 && x <= 9007199254740992.0) || x != static_cast<double>(static_cast<std::uint64_t>(x)))
    throw InputError(fmt::format("{}: atom id {} must be a positive integer", where, x));
  return static_cast<std::uint64_t>(x);
}

/// What the reader has gathered so far: the header's box and count, the atoms by id.
struct Reading {
  LammpsData d;
  long long natoms = -1;  // -1: no "N atoms" line yet
  bool box[3] = {false, false, false};
  std::map<std::uint64_t, LammpsData::Atom> atoms;
  std::map<std::uint64_t, bool> has_velocity;
};

/// A header line: "N atoms" and "lo hi xlo xhi" (and y, z) are read, other lines not needed
/// (atom types, tilt factors, ...).
void read_header_line(const std::string& s, const std::string& where, Reading& in) {
  std::istringstream hs(s);
  std::vector<std::string> w;
  for (std::string t; hs >> t;) w.push_back(t);
  if (w.size() == 2 && w[1] == "atoms") {
    in.natoms = static_cast<long long>(atom_count(w[0], where));
  } else if (w.size() == 4 && w[2].size() == 3 && w[2][1] == 'l' && w[2][2] == 'o' && w[3] == std::string(1, w[2][0]) + "hi") {
    const int axis = w[2][0] - 'x';
    if (axis < 0 || axis > 2) throw InputError(fmt::format("{}: unknown box bound '{}'", where, w[2]));
    const double lo = numbers(w[0], 1, where)[0], hi = numbers(w[1], 1, where)[0];
    if (!(hi > lo)) throw InputError(fmt::format("{}: box bound {} {} needs hi > lo", where, lo, hi));
    check_range(where, "box bound", lo, -kMaxBoxSize, kMaxBoxSize, "m");
    check_range(where, "box bound", hi, -kMaxBoxSize, kMaxBoxSize, "m");
    (axis == 0 ? in.d.lo.x : axis == 1 ? in.d.lo.y : in.d.lo.z) = lo;
    (axis == 0 ? in.d.hi.x : axis == 1 ? in.d.hi.y : in.d.hi.z) = hi;
    in.box[axis] = true;
  }
}

/// A line of the Atoms section (style sphere): id type diameter density x y z [ix iy iz].
void read_atom_line(const std::string& s, const std::string& where, Reading& in) {
  const auto v = numbers(s, 7, where);
  if (v.size() != 7 && v.size() != 10)
    throw InputError(fmt::format("{}: {} numbers; an Atoms line of style sphere has 7 (id type diameter density x "
                                 "y z) or 10 (with the image flags ix iy iz)", where, v.size()));
  for (std::size_t k = 7; k < v.size(); ++k)
    if (v[k] != std::floor(v[k]) || std::abs(v[k]) > 1e9)
      throw InputError(fmt::format("{}: image flag {} is not a whole number (a column missing?)", where, v[k]));
  LammpsData::Atom a;
  a.id = atom_id(v[0], where);
  a.diameter = v[2];
  a.density = v[3];
  if (!(a.diameter > 0.0)) throw InputError(fmt::format("{}: diameter {} must be > 0", where, a.diameter));
  if (!(a.density > 0.0)) throw InputError(fmt::format("{}: density {} must be > 0", where, a.density));
  check_range(where, "diameter", a.diameter, kMinDiameter, kMaxDiameter, "m (as particles.d_mean)");
  check_range(where, "density", a.density, 0.0, kMaxDensity, "kg/m^3 (as particles.density)");
  a.x = {v[4], v[5], v[6]};
  const double lo[3] = {in.d.lo.x, in.d.lo.y, in.d.lo.z}, hi[3] = {in.d.hi.x, in.d.hi.y, in.d.hi.z};
  for (int k = 0; k < 3; ++k)  // the header (before the sections) gave the box; write_data wraps into it
    if (in.box[k] && !(v[4 + k] >= lo[k] - a.diameter && v[4 + k] <= hi[k] + a.diameter))
      throw InputError(fmt::format("{}: atom {} at {} = {} m lies outside the box [{}, {}] m", where, a.id, "xyz"[k],
                                   v[4 + k], lo[k], hi[k]));
  if (!in.atoms.emplace(a.id, a).second) throw InputError(fmt::format("{}: atom id {} listed twice", where, a.id));
}

/// A line of the Velocities section: id vx vy vz wx wy wz, of an atom listed before.
void read_velocity_line(const std::string& s, const std::string& where, Reading& in) {
  const auto v = numbers(s, 7, where);
  if (v.size() != 7)
    throw InputError(fmt::format("{}: {} numbers; a Velocities line has 7 (id vx vy vz wx wy wz)", where, v.size()));
  for (int k = 1; k <= 3; ++k) check_range(where, "velocity", v[k], -kMaxSpeed, kMaxSpeed, "m/s");
  for (int k = 4; k <= 6; ++k) check_range(where, "angular velocity", v[k], -kMaxSpin, kMaxSpin, "rad/s");
  const std::uint64_t id = atom_id(v[0], where);
  const auto it = in.atoms.find(id);
  if (it == in.atoms.end())
    throw InputError(fmt::format("{}: velocity of atom {}, which the Atoms section (before it) does not list", where, id));
  if (in.has_velocity[id]) throw InputError(fmt::format("{}: velocity of atom {} given twice", where, id));
  in.has_velocity[id] = true;
  it->second.v = {v[1], v[2], v[3]};
  it->second.omega = {v[4], v[5], v[6]};
}

}  // namespace

LammpsData read_lammps_data(const std::filesystem::path& file) {
  std::ifstream is(file);
  if (!is) throw InputError(fmt::format("{}: cannot open the LAMMPS data file", file.string()));
  Reading in;
  std::string line;
  std::size_t lineno = 0;
  std::getline(is, line);  // the first line is a title
  ++lineno;
  std::string section;
  while (std::getline(is, line)) {
    ++lineno;
    const std::string where = fmt::format("{}:{}", file.string(), lineno);
    const std::string s = trim_comment(line);
    if (s.empty()) continue;
    const bool header_line = section.empty();
    // A section keyword: a line starting with a letter.
    if (std::isalpha(static_cast<unsigned char>(s[0]))) {
      section = s;
      if (section == "Atoms") {
        const auto hash = line.find('#');
        const std::string style = hash == std::string::npos ? "" : trim_comment(line.substr(hash + 1) + " ");
        if (!style.empty() && style != "sphere")
          throw InputError(fmt::format("{}: Atoms section of style '{}', expected sphere", where, style));
      }
      continue;
    }
    if (header_line) read_header_line(s, where, in);
    else if (section == "Atoms") read_atom_line(s, where, in);
    else if (section == "Velocities") read_velocity_line(s, where, in);
    // other sections skipped
  }
  if (in.natoms < 0) throw InputError(fmt::format("{}: no 'N atoms' line in the header", file.string()));
  for (int a = 0; a < 3; ++a)
    if (!in.box[a])
      throw InputError(fmt::format("{}: no '{}lo {}hi' box line in the header", file.string(), "xyz"[a], "xyz"[a]));
  if (static_cast<long long>(in.atoms.size()) != in.natoms)
    throw InputError(fmt::format("{}: the header says {} atoms, the Atoms section lists {}", file.string(), in.natoms,
                                 in.atoms.size()));
  in.d.atoms.reserve(in.atoms.size());
  for (auto& [id, a] : in.atoms) in.d.atoms.push_back(a);
  return std::move(in.d);
}

Particles particles_from(const LammpsData& d) {
  Particles p;
  p.reserve(d.atoms.size());
  for (const auto& a : d.atoms) {
    const std::size_t i = p.add(a.x, 0.5 * a.diameter, a.density, Kind::Free, kBulk);
    p.vel[i] = a.v;
    p.omega[i] = a.omega;
  }
  return p;
}

}  // namespace ws::dem::io
