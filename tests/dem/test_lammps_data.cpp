// SPDX-License-Identifier: GPL-3.0-or-later
// The LAMMPS write_data reader (peer benchmark): a file of known content read back
// number for number, the particles it makes, the bed's container, and bad files refused
// with the line named.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "common/error.hpp"
#include "dem/bench.hpp"
#include "dem/io/lammps_data.hpp"
#include "common/scene_schema.hpp"

using namespace ws::dem;

namespace {

std::filesystem::path write_file(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("ws_lmp_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p;
}

// As LAMMPS 29 Sep 2021 writes it (atom_style sphere), ids out of order, a Masses-like
// section to skip, image flags present, comments.
const char* kGood = R"(LAMMPS data file via write_data, version 29 Sep 2021, timestep = 2500

3 atoms
1 atom types

-0.02 0.02 xlo xhi
-0.02 0.02 ylo yhi
0 0.1 zlo zhi

Pair Coeffs # gran/hooke/history

1

Atoms # sphere

7 1 0.002 2000 0.001 -0.002 0.003 0 0 0
2 1 0.0015 2500 -0.01 0.0 0.0008 0 0 0
5 1 0.0025 2000 0.0 0.01 0.02 0 0 0

Velocities

2 0.1 -0.2 0.3 1.0 2.0 -3.0
7 0 0 -0.5 0 10 0
5 0 0 0 0 0 0
)";

TEST(LammpsData, ReadsAFileOfKnownContent) {
  const auto f = write_file("good.data", kGood);
  const auto d = io::read_lammps_data(f);
  EXPECT_DOUBLE_EQ(d.lo.x, -0.02);
  EXPECT_DOUBLE_EQ(d.hi.y, 0.02);
  EXPECT_DOUBLE_EQ(d.hi.z, 0.1);
  ASSERT_EQ(d.atoms.size(), 3u);
  // increasing id order
  EXPECT_EQ(d.atoms[0].id, 2u);
  EXPECT_EQ(d.atoms[1].id, 5u);
  EXPECT_EQ(d.atoms[2].id, 7u);
  EXPECT_DOUBLE_EQ(d.atoms[0].diameter, 0.0015);
  EXPECT_DOUBLE_EQ(d.atoms[0].density, 2500);
  EXPECT_DOUBLE_EQ(d.atoms[0].x.x, -0.01);
  EXPECT_DOUBLE_EQ(d.atoms[0].x.z, 0.0008);
  EXPECT_DOUBLE_EQ(d.atoms[0].v.y, -0.2);
  EXPECT_DOUBLE_EQ(d.atoms[0].omega.z, -3.0);
  EXPECT_DOUBLE_EQ(d.atoms[2].x.y, -0.002);
  EXPECT_DOUBLE_EQ(d.atoms[2].v.z, -0.5);
  EXPECT_DOUBLE_EQ(d.atoms[2].omega.y, 10.0);

  const Particles p = io::particles_from(d);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_DOUBLE_EQ(p.radius[0], 0.00075);
  const double m0 = 2500.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(0.00075, 3);
  EXPECT_NEAR(p.mass[0], m0, 1e-15 * m0);  // LAMMPS's rmass = 4/3 pi r^3 rho
  EXPECT_NEAR(p.inertia[0], 0.4 * m0 * 0.00075 * 0.00075, 1e-15 * p.inertia[0]);
  EXPECT_TRUE(p.is_free(0) && p.is_free(1) && p.is_free(2));
  EXPECT_DOUBLE_EQ(p.vel[2].z, -0.5);
  EXPECT_DOUBLE_EQ(p.omega[0].x, 1.0);

  const BedContainer c = bed_container(d, f);
  EXPECT_DOUBLE_EQ(c.radius, 0.02);
  EXPECT_DOUBLE_EQ(c.z_floor, 0.0);
  std::filesystem::remove(f);
}

TEST(LammpsData, WithoutVelocitiesTheGrainsAreAtRest) {
  std::string s = kGood;
  s = s.substr(0, s.find("Velocities"));
  const auto f = write_file("novel.data", s);
  const auto d = io::read_lammps_data(f);
  ASSERT_EQ(d.atoms.size(), 3u);
  EXPECT_EQ(d.atoms[1].v.x, 0.0);
  EXPECT_EQ(d.atoms[1].omega.z, 0.0);
  std::filesystem::remove(f);
}

/// The reader's message for a copy of kGood with `from` replaced by `to`.
std::string error_for(const std::string& from, const std::string& to) {
  std::string s = kGood;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  s.replace(at, from.size(), to);
  const auto f = write_file("bad.data", s);
  std::string msg;
  try {
    io::read_lammps_data(f);
  } catch (const ws::InputError& e) {
    msg = e.what();
  }
  std::filesystem::remove(f);
  return msg;
}

TEST(LammpsData, BadFilesAreRefusedWithTheLineNamed) {
  EXPECT_NE(error_for("3 atoms", "4 atoms").find("header says 4 atoms, the Atoms section lists 3"), std::string::npos);
  EXPECT_NE(error_for("3 atoms\n", "").find("no 'N atoms' line"), std::string::npos);
  EXPECT_NE(error_for("0 0.1 zlo zhi\n", "").find("no 'zlo zhi'"), std::string::npos);
  EXPECT_NE(error_for("0.0015 2500", "0.0015 25x0").find(":17: '25x0' is not a number"), std::string::npos);
  EXPECT_NE(error_for("0.0015 2500", "-0.0015 2500").find(":17: diameter -0.0015 must be > 0"), std::string::npos);
  EXPECT_NE(error_for("0.0015 2500", "0.0015 0").find("density 0 must be > 0"), std::string::npos);
  EXPECT_NE(error_for("5 1 0.0025", "7 1 0.0025").find("atom id 7 listed twice"), std::string::npos);
  EXPECT_NE(error_for("5 0 0 0 0 0 0", "9 0 0 0 0 0 0").find("velocity of atom 9"), std::string::npos);
  EXPECT_NE(error_for("Atoms # sphere", "Atoms # atomic").find("style 'atomic', expected sphere"), std::string::npos);
  EXPECT_NE(error_for("2 1 0.0015 2500 -0.01 0.0 0.0008 0 0 0", "2 1 0.0015 2500 -0.01").find("expected at least 7 numbers"),
            std::string::npos);
  EXPECT_THROW(io::read_lammps_data("/nonexistent/bed.data"), ws::InputError);
}

TEST(LammpsData, NonFiniteAndAbsurdValuesAreRefusedWithTheLineNamed) {  // issue 32 item 7
  const auto has = [](const std::string& msg, const std::string& part) {
    return msg.find(part) != std::string::npos;
  };
  EXPECT_TRUE(has(error_for("0.0015 2500", "inf 2500"), ":17: 'inf' is not a finite number"));
  EXPECT_TRUE(has(error_for("0.0015 2500", "nan 2500"), ":17: 'nan' is not a finite number"));
  EXPECT_TRUE(has(error_for("0.0015 2500", "0.0015 -inf"), ":17: '-inf' is not a finite number"));
  EXPECT_TRUE(has(error_for("0.0015 2500", "1e300 2500"), ":17: diameter 1e+300: allowed [1e-06, 1] m"));
  EXPECT_TRUE(has(error_for("0.0015 2500", "0.0015 1e300"), ":17: density 1e+300: allowed [0, 100000] kg/m^3"));
  EXPECT_TRUE(has(error_for("-0.01 0.0 0.0008", "1e300 0.0 0.0008"), ":17: atom 2 at x = 1e+300 m lies outside the box"));
  EXPECT_TRUE(has(error_for("-0.01 0.0 0.0008", "-0.01 0.0 NaN"), ":17: 'NaN' is not a finite number"));
  EXPECT_TRUE(has(error_for("2 0.1 -0.2 0.3", "2 1e300 -0.2 0.3"), ":22: velocity 1e+300: allowed [-1000, 1000] m/s"));
  EXPECT_TRUE(has(error_for("2 0.1 -0.2 0.3", "2 0.1 inf 0.3"), ":22: 'inf' is not a finite number"));
  EXPECT_TRUE(has(error_for("1.0 2.0 -3.0", "1.0 2.0 -1e300"), ":22: angular velocity -1e+300: allowed"));
  EXPECT_TRUE(has(error_for("-0.02 0.02 xlo xhi", "-inf 0.02 xlo xhi"), ":6: '-inf' is not a finite number"));
  EXPECT_TRUE(has(error_for("0 0.1 zlo zhi", "0 1e300 zlo zhi"), ":8: box bound 1e+300: allowed [-1000, 1000] m"));
  // Counts parsed as whole numbers, without wrapping: no -2^63 in the message.
  const std::string big = error_for("3 atoms", "100000000000000000000 atoms");
  EXPECT_TRUE(has(big, ":3: atom count 100000000000000000000: allowed at most 50000000")) << big;
  EXPECT_FALSE(has(big, "-9223372036854775808"));
  EXPECT_TRUE(has(error_for("3 atoms", "1e20 atoms"), ":3: atom count '1e20' is not a whole number"));
  EXPECT_TRUE(has(error_for("3 atoms", "60000000 atoms"), "allowed at most 50000000"));
  // Columns counted: a line short of one column no longer takes an image flag as z.
  EXPECT_TRUE(has(error_for("2 1 0.0015 2500 -0.01 0.0 0.0008 0 0 0", "2 1 0.0015 2500 -0.01 0.0 0 0 0"),
                  ":17: 9 numbers; an Atoms line of style sphere has 7"));
  EXPECT_TRUE(has(error_for("2 1 0.0015 2500 -0.01 0.0 0.0008 0 0 0", "2 1 0.0015 2500 -0.01 0.0 0.0008 0 0 0.5"),
                  ":17: image flag 0.5 is not a whole number"));
  EXPECT_TRUE(has(error_for("2 0.1 -0.2 0.3 1.0 2.0 -3.0", "2 0.1 -0.2 0.3 1.0 2.0 -3.0 4"),
                  ":22: 8 numbers; a Velocities line has 7"));
  // Without the image flags (7 columns) the line is read.
  std::string s = kGood;
  s.replace(s.find("2 1 0.0015 2500 -0.01 0.0 0.0008 0 0 0"), 38, "2 1 0.0015 2500 -0.01 0.0 0.0008");
  const auto f = write_file("noimage.data", s);
  EXPECT_DOUBLE_EQ(io::read_lammps_data(f).atoms[0].x.z, 0.0008);
  std::filesystem::remove(f);
}

TEST(LammpsData, ABoxOffTheAxisHasNoContainer) {
  std::string s = kGood;
  s.replace(s.find("-0.02 0.02 xlo xhi"), 18, "-0.015 0.04 xlo xhi");  // the atoms inside, the axis off centre
  const auto f = write_file("offaxis.data", s);
  const auto d = io::read_lammps_data(f);
  EXPECT_THROW(bed_container(d, f), ws::InputError);
  std::filesystem::remove(f);
}

}  // namespace

namespace {
/// Two equal grains (d = 2.2 mm, 2000 kg/m^3) stacked at rest on the floor z = zlo = 1 mm, each
/// contact pressed by the weight above it: overlaps m g / k (pair) and 2 m g / k (floor).
std::string stacked_bed() {
  const double r = 1.1e-3, m = 2000.0 * 4.0 / 3.0 * std::numbers::pi * r * r * r, k = 120.0, g = 9.81;
  const double zlo = 1e-3, z1 = zlo + r - 2 * m * g / k, z2 = z1 + 2 * r - m * g / k;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "bed\n\n2 atoms\n\n-0.01 0.01 xlo xhi\n-0.01 0.01 ylo yhi\n%.17g 0.1 zlo zhi\n\nAtoms # sphere\n\n"
                "1 1 0.0022 2000 0 0 %.17g 0 0 0\n2 1 0.0022 2000 0 0 %.17g 0 0 0\n",
                zlo, z1, z2);
  return buf;
}
}  // namespace

TEST(LammpsData, ABedAtRestStaysAtRestWithTheWeightOnItsContact) {
  const auto f = write_file("stacked.data", stacked_bed());
  const auto cfg = ws::scene_schema().load(std::filesystem::path(WS_SOURCE_DIR) / "pipelines/scenes/paper.toml",
                                       {"contact.model=dry"});
  const BenchResult r = run_bed_bench(cfg, f, 1000, 1);
  const double m = 2000.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(1.1e-3, 3);
  EXPECT_EQ(r.particles, 2u);
  EXPECT_EQ(r.start.contacts, 1.0);
  EXPECT_EQ(r.end.contacts, 1.0);
  EXPECT_NEAR(r.start.mean_overlap, m * 9.81 / 120.0, 1e-9 * r.start.mean_overlap);
  EXPECT_NEAR(r.end.mean_overlap, m * 9.81 / 120.0, 1e-3 * r.end.mean_overlap) << "still at rest after 1000 steps";
  EXPECT_LT(r.end.kinetic_energy, 1e-6 * m * 9.81 * 1e-3) << "no motion beyond round-off";
  std::filesystem::remove(f);
}
