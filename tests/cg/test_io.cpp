// SPDX-License-Identifier: GPL-3.0-or-later
// Time averaging, checkpoint/restart of the Accumulator, /fields writing, snapshot storage
// and recomputation (docs/physics.md §6, §9; docs/run-file.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>

#include "common/error.hpp"
#include "dem/cg/accumulator.hpp"
#include "dem/cg/snapshot.hpp"
#include "ring_lattice.hpp"

namespace ws::dem::cg {
namespace {

using test::RingLattice;

const Grid kGrid{10e-3, 130e-3, -15e-3, 95e-3, 2e-3};

std::filesystem::path tmp_file(const std::string& name) {
  const auto dir = std::filesystem::path(WS_BINARY_DIR) / "test-tmp" / "cg";
  std::filesystem::create_directories(dir);
  return dir / name;
}

/// Snapshot k of a small sheared lattice: v_phi = (0.1 + 0.01 k) z r plus a wobble in z.
struct Series {
  RingLattice lat;
  std::vector<ContactView> contacts;
  Series() {
    lat.layers = 10;
    lat.wall_below = true;
  }
  void at(int k) {
    lat.build([k](const Vec3& x) {
      return (0.1 + 0.01 * k) * x.z * cross(Vec3{0, 0, 1}, x) + Vec3{0, 0, (k % 2 ? 1e-3 : -1e-3)};
    });
    contacts = lat.ring_contacts(1e-4 * (1 + k), 2e-5);
    for (const auto& c : lat.vertical_contacts([&](int l) { return (10 - l) * 8e-5 * (1 + 0.1 * k); })) contacts.push_back(c);
  }
};

void expect_bitwise_equal(const Fields& a, const Fields& b) {
  for (const FieldInfo& fi : field_table()) {
    const auto& x = a.*fi.member;
    const auto& y = b.*fi.member;
    ASSERT_EQ(x.size(), y.size()) << fi.name;
    EXPECT_EQ(std::memcmp(x.data(), y.data(), x.size() * sizeof(double)), 0) << fi.name;
  }
  EXPECT_EQ(a.n_snapshots, b.n_snapshots);
  EXPECT_EQ(a.t_start, b.t_start);
  EXPECT_EQ(a.t_end, b.t_end);
}

TEST(TimeAverage, WindowAndTemporalFluctuations) {
  // Two snapshots moving up and down at u: the time-averaged velocity is 0 and the kinetic
  // stress holds the fluctuation about the time-averaged mean, rho u^2 (docs §5).
  RingLattice lat;
  const double u = 0.02;
  Accumulator acc(kGrid, {Options::Kernel::Gaussian, 4e-3, lat.phi, 1.0, 2.0});
  lat.build([&](const Vec3&) { return Vec3{0, 0, u}; });
  EXPECT_FALSE(acc.add(lat.view(), {}, 0.5));  // before the window: ignored
  EXPECT_TRUE(acc.add(lat.view(), {}, 1.0));
  lat.build([&](const Vec3&) { return Vec3{0, 0, -u}; });
  EXPECT_TRUE(acc.add(lat.view(), {}, 2.0));
  EXPECT_FALSE(acc.add(lat.view(), {}, 2.5));  // after it
  const Fields f = acc.finish();
  EXPECT_EQ(f.n_snapshots, 2);
  EXPECT_EQ(f.t_start, 1.0);
  EXPECT_EQ(f.t_end, 2.0);
  const std::size_t i = f.index(30, 20);
  const double rho = lat.bulk_density();
  EXPECT_NEAR(f.density[i], rho, 0.01 * rho);  // averaged, not summed over snapshots
  EXPECT_NEAR(f.v_z[i], 0.0, 1e-12);
  EXPECT_NEAR(f.kinetic_stress_zz[i], rho * u * u, 0.01 * rho * u * u);
}

TEST(Checkpoint, SaveLoadContinuesBitwise) {
  Series s;
  Accumulator whole(kGrid, {Options::Kernel::Lucy, 4e-3, s.lat.phi, 0.0, 10.0});
  Accumulator first(kGrid, {Options::Kernel::Lucy, 4e-3, s.lat.phi, 0.0, 10.0});
  for (int k = 0; k < 2; ++k) {
    s.at(k);
    whole.add(s.lat.view(), s.contacts, k);
    first.add(s.lat.view(), s.contacts, k);
  }
  const auto path = tmp_file("checkpoint.h5");
  {
    h5::Writer w(path);
    h5::Group g = w.root().create_group("cg");
    first.save(g);
    w.commit();
  }
  const h5::Reader r(path);
  Accumulator resumed = Accumulator::load(r.root().open_group("cg"));
  ASSERT_EQ(resumed.n_snapshots(), 2);
  for (int k = 2; k < 4; ++k) {
    s.at(k);
    whole.add(s.lat.view(), s.contacts, k);
    resumed.add(s.lat.view(), s.contacts, k);
  }
  ASSERT_EQ(whole.sums().size(), resumed.sums().size());
  EXPECT_EQ(std::memcmp(whole.sums().data(), resumed.sums().data(), whole.sums().size() * sizeof(double)), 0);
  const Fields a = whole.finish(), b = resumed.finish();
  expect_bitwise_equal(a, b);
  EXPECT_GT(a.stress_zz[a.index(30, 5)], 0.0);  // a real, loaded state
}

TEST(FieldsFile, WriteReadWithUnits) {
  Series s;
  s.at(1);
  Accumulator acc(kGrid, {Options::Kernel::Gaussian, 4e-3, s.lat.phi});
  acc.add(s.lat.view(), s.contacts, 3.0);
  const Fields f = acc.finish();
  const auto path = tmp_file("fields.h5");
  {
    h5::Writer w(path);
    h5::Group g = w.root().create_group("fields");
    write_fields(g, f);
    w.commit();
  }
  const h5::Reader r(path);
  const h5::Group g = r.root().open_group("fields");
  EXPECT_EQ(g.dataset_unit("density"), "kg/m^3");
  EXPECT_EQ(g.dataset_unit("stress_zz"), "Pa");
  EXPECT_EQ(g.dataset_unit("gammadot"), "1/s");
  EXPECT_EQ(g.dataset_unit("r"), "m");
  EXPECT_EQ(g.attr_int("n_snapshots"), 1);
  EXPECT_EQ(g.attr_string("kernel"), "gaussian");
  EXPECT_EQ(g.attr_real("width"), 4e-3);
  EXPECT_EQ(g.attr_string("width_unit"), "m");
  EXPECT_EQ(g.attr_real("t_start"), 3.0);
  std::vector<std::size_t> dims;
  g.read("tau", &dims);
  EXPECT_EQ(dims, (std::vector<std::size_t>{61, 56}));
  expect_bitwise_equal(f, read_fields(g));
}

/// A run file as the engine writes it: /parameters (Phi), /fields, and 4 snapshots at t = 0..3.
std::filesystem::path write_run(const std::string& name, bool with_snapshots) {
  const auto path = tmp_file(name);
  Series s;
  h5::Writer w(path);
  w.root().attr("scene", "split-bottom");
  w.root().attr("seed", 7LL);
  h5::Group p = w.root().create_group("parameters");
  p.attr("Phi", s.lat.phi, "rad");
  p.attr("d_p", 2.2e-3, "m");
  Accumulator acc(kGrid, {Options::Kernel::Gaussian, 4e-3, s.lat.phi});
  h5::Group snaps = w.root().create_group("snapshots");
  for (int k = 0; k < 4; ++k) {
    s.at(k);
    acc.add(s.lat.view(), s.contacts, k);
    if (with_snapshots) {
      h5::Group g = snaps.create_group(snapshot_name(static_cast<std::size_t>(k)));
      write_snapshot(g, s.lat.view(), s.contacts, k);
    }
  }
  h5::Group ts = w.root().create_group("timeseries");
  const std::vector<double> t{0, 1, 2, 3}, torque{0.5, -1.5, 2.5, 4.0};
  ts.write("t", t, "s");
  ts.write("torque_net", torque, "N m");
  h5::Group fg = w.root().create_group("fields");
  write_fields(fg, acc.finish());
  w.commit();
  return path;
}

TEST(Snapshots, RoundTrip) {
  Series s;
  s.at(2);
  const auto path = tmp_file("snapshot.h5");
  {
    h5::Writer w(path);
    h5::Group g = w.root().create_group("snapshots").create_group(snapshot_name(12));
    write_snapshot(g, s.lat.view(), s.contacts, 4.25);
    w.commit();
  }
  const h5::Reader r(path);
  const h5::Group snaps = r.root().open_group("snapshots");
  ASSERT_EQ(snapshot_names(snaps), std::vector<std::string>{"000012"});
  const Snapshot back = read_snapshot(snaps.open_group("000012"));
  EXPECT_EQ(back.time, 4.25);
  ASSERT_EQ(back.pos.size(), s.lat.pos.size());
  ASSERT_EQ(back.contacts.size(), s.contacts.size());
  for (std::size_t k = 0; k < back.pos.size(); ++k) {
    EXPECT_EQ(back.pos[k].z, s.lat.pos[k].z);
    EXPECT_EQ(back.vel[k].y, s.lat.vel[k].y);
    EXPECT_EQ(back.is_free[k], s.lat.is_free[k]);
    EXPECT_EQ(back.bridges[k], s.lat.bridges[k]);
  }
  for (std::size_t k = 0; k < back.contacts.size(); ++k) {
    EXPECT_EQ(back.contacts[k].j, s.contacts[k].j);
    EXPECT_EQ(back.contacts[k].xj.x, s.contacts[k].xj.x);
    EXPECT_EQ(back.contacts[k].force.z, s.contacts[k].force.z);
    EXPECT_EQ(back.contacts[k].touching, s.contacts[k].touching);
  }
  // The fields of the read-back snapshot are those of the original, bit for bit.
  Accumulator a(kGrid, {Options::Kernel::Gaussian, 4e-3, s.lat.phi}), b = a;
  a.add(s.lat.view(), s.contacts, 0);
  b.add(back.view(), back.contacts, 0);
  expect_bitwise_equal(a.finish(), b.finish());
}

TEST(Snapshots, RecomputeWindowWidthAndKernel) {
  const auto run = write_run("run-with-snapshots.h5", true);
  const auto out = tmp_file("recomputed.h5");
  std::filesystem::remove(out);
  // wedge angle 0: taken from /parameters Phi; grid: from the run's /fields.
  recompute(run, {Options::Kernel::Lucy, 3e-3, 0.0}, 0.5, 2.5, out);
  // The same by hand: snapshots 1 and 2 only.
  Series s;
  Accumulator acc(kGrid, {Options::Kernel::Lucy, 3e-3, s.lat.phi, 0.5, 2.5});
  for (int k = 1; k <= 2; ++k) {
    s.at(k);
    acc.add(s.lat.view(), s.contacts, k);
  }
  const h5::Reader r(out);
  const Fields f = read_fields(r.root().open_group("fields"));
  EXPECT_EQ(f.n_snapshots, 2);
  EXPECT_EQ(f.t_start, 0.5);
  EXPECT_EQ(f.t_end, 2.5);
  EXPECT_EQ(f.kernel, "lucy");
  EXPECT_EQ(f.width, 3e-3);
  expect_bitwise_equal(f, acc.finish());
  EXPECT_EQ(r.root().open_group("parameters").attr_real("d_p"), 2.2e-3);
  EXPECT_EQ(r.root().open_group("parameters").attr_string("d_p_unit"), "m");
  EXPECT_EQ(r.root().attr_int("seed"), 7);
  EXPECT_EQ(r.root().attr_string("recomputed_from"), run.string());
  // The time series travel along (calibration reads them).
  const h5::Group ts = r.root().open_group("timeseries");
  EXPECT_EQ(ts.read("torque_net"), (std::vector<double>{0.5, -1.5, 2.5, 4.0}));
  EXPECT_EQ(ts.dataset_unit("t"), "s");
}

TEST(Snapshots, RecomputeRefusesMissingSnapshotsAndEmptyWindow) {
  const auto bare = write_run("run-without-snapshots.h5", false);
  const auto with = write_run("run-with-snapshots-2.h5", true);
  const auto out = tmp_file("never-written.h5");
  std::filesystem::remove(out);
  const Options o{Options::Kernel::Gaussian, 4e-3, 0.0};
  EXPECT_THROW(recompute(bare, o, 0, 10, out), InputError);  // /snapshots is empty
  try {
    recompute(with, o, 10, 20, out);
    ADD_FAILURE() << "an empty window must throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no snapshot in the window"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace ws::dem::cg
