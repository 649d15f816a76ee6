// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "common/h5.hpp"

namespace fs = std::filesystem;

namespace {
fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("ws_h5_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST(H5, RoundTripWithUnits) {
  const fs::path p = temp_dir() / "round.h5";
  {
    ws::h5::Writer w(p);
    w.root().attr("k", 120.0, "N/m");
    w.root().attr("name", "tiny");
    w.root().attr("seed", 42LL);
    auto g = w.root().create_group("timeseries");
    std::vector<double> t{0.0, 0.5, 1.0, 1.5, 2.0, 2.5};
    g.write("t", t, "s", "simulated time");
    g.write_nd("grid", t, {2, 3}, "m");
    EXPECT_FALSE(fs::exists(p)) << "final file must not exist before commit";
    w.commit();
  }
  ASSERT_TRUE(fs::exists(p));
  ws::h5::Reader r(p);
  EXPECT_DOUBLE_EQ(r.root().attr_real("k"), 120.0);
  EXPECT_EQ(r.root().attr_string("k_unit"), "N/m");
  EXPECT_EQ(r.root().attr_string("name"), "tiny");
  EXPECT_EQ(r.root().attr_int("seed"), 42);
  auto g = r.root().open_group("timeseries");
  std::vector<std::size_t> dims;
  const auto grid = g.read("grid", &dims);
  ASSERT_EQ(dims.size(), 2u);
  EXPECT_EQ(dims[0], 2u);
  EXPECT_EQ(dims[1], 3u);
  EXPECT_DOUBLE_EQ(grid[5], 2.5);
  EXPECT_EQ(g.dataset_unit("t"), "s");
}

TEST(H5, UncommittedWriterLeavesNothing) {
  const fs::path p = temp_dir() / "uncommitted.h5";
  fs::path tmp;
  {
    ws::h5::Writer w(p);
    tmp = w.temporary_path();
    w.root().attr("x", 1.0);
    EXPECT_TRUE(fs::exists(tmp));
  }  // destroyed without commit (e.g. an exception unwound the run)
  EXPECT_FALSE(fs::exists(p));
  EXPECT_FALSE(fs::exists(tmp));
}

TEST(H5, ReaderRefusesFileOfWriterKilledMidWrite) {
  const fs::path p = temp_dir() / "killed.h5";
  int pipefd[2];
  ASSERT_EQ(::pipe(pipefd), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipefd[0]);
    ws::h5::Writer w(p);
    std::vector<double> big(1 << 16, 1.0);
    for (int i = 0;; ++i) {
      std::string name = fmt::format("d{}", i);
      w.root().write(name, big, "m");
      H5Fflush(w.root().id(), H5F_SCOPE_GLOBAL);
      if (i == 4) {
        const char* tmp = w.temporary_path().c_str();
        (void)!::write(pipefd[1], tmp, std::strlen(tmp));
        ::close(pipefd[1]);
      }
    }
  }
  ::close(pipefd[1]);
  char buf[4096] = {};
  const ssize_t n = ::read(pipefd[0], buf, sizeof buf - 1);
  ::close(pipefd[0]);
  ASSERT_GT(n, 0);
  ::kill(child, SIGKILL);  // mid-write: the child is in its endless write loop
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  const fs::path tmp = fs::path(static_cast<const char*>(buf));
  EXPECT_FALSE(fs::exists(p)) << "a killed writer must not leave the final file";
  ASSERT_TRUE(fs::exists(tmp)) << "the partial file stays for inspection";
  EXPECT_THROW(ws::h5::Reader{tmp}, ws::h5::IncompleteFile);
  fs::remove(tmp);
}

TEST(H5, ReaderRefusesFileWithoutCompletionMark) {
  const fs::path p = temp_dir() / "nomark.h5";
  const hid_t f = H5Fcreate(p.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  H5Fclose(f);
  EXPECT_THROW(ws::h5::Reader{p}, ws::h5::IncompleteFile);
  EXPECT_THROW(ws::h5::Reader{temp_dir() / "missing.h5"}, ws::h5::Error);
}

// What h5py and xarray see (issue 20): variable-length UTF-8 strings, booleans as the enum
// h5py maps to numpy.bool_, integers as integers, and dimension scales on the axes.
TEST(H5, TypesForOtherClients) {
  const fs::path p = temp_dir() / "types.h5";
  {
    ws::h5::Writer w(p);
    w.root().attr("unit_text", "Pa · s");  // UTF-8 survives
    w.root().attr("flag", true);
    w.root().attr("off", false);
    w.root().attr("n", 7LL);
    // A fixed-length string as earlier versions wrote it must still read.
    ws::h5::Handle t(H5Tcopy(H5T_C_S1), H5Tclose, "copy");
    H5Tset_size(t.get(), 6);
    ws::h5::Handle sp(H5Screate(H5S_SCALAR), H5Sclose, "space");
    ws::h5::Handle a(H5Acreate2(w.root().id(), "old", t.get(), sp.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "attr");
    H5Awrite(a.get(), t.get(), "fixed");
    w.commit();
  }
  ws::h5::Reader r(p);
  EXPECT_EQ(r.root().attr_string("unit_text"), "Pa · s");
  EXPECT_EQ(r.root().attr_string("old"), "fixed");
  EXPECT_TRUE(r.root().attr_bool("flag"));
  EXPECT_FALSE(r.root().attr_bool("off"));
  EXPECT_EQ(r.root().attr_int("flag"), 1);
  EXPECT_EQ(r.root().attr_int("n"), 7);
  EXPECT_DOUBLE_EQ(r.root().attr_real("n"), 7.0);  // integers still read as reals (HDF5 converts)
  ws::h5::Handle a(H5Aopen(r.root().id(), "unit_text", H5P_DEFAULT), H5Aclose, "open");
  ws::h5::Handle t(H5Aget_type(a.get()), H5Tclose, "type");
  EXPECT_GT(H5Tis_variable_str(t.get()), 0);
  EXPECT_EQ(H5Tget_cset(t.get()), H5T_CSET_UTF8);
  ws::h5::Handle b(H5Aopen(r.root().id(), "flag", H5P_DEFAULT), H5Aclose, "open");
  ws::h5::Handle bt(H5Aget_type(b.get()), H5Tclose, "type");
  EXPECT_EQ(H5Tget_class(bt.get()), H5T_ENUM);
}

TEST(H5, DimensionScalesAttachByShape) {
  const fs::path p = temp_dir() / "scales.h5";
  {
    ws::h5::Writer w(p);
    auto g = w.root().create_group("fields");
    const std::vector<double> r{1, 2, 3}, z{0, 1}, f(6, 1.0), other(4, 0.0);
    g.write("r", r, "m");
    g.write("z", z, "m");
    g.write_nd("f", f, {3, 2}, "Pa");
    g.write_nd("square", other, {2, 2}, "1");  // (nz, nz): does not match (nr, nz), left alone
    g.attach_scales({"r", "z"});
    g.attach_scales({"r", "z"});  // again: replaces, does not duplicate
    w.commit();
  }
  ws::h5::Reader rd(p);
  const auto g = rd.root().open_group("fields");
  EXPECT_EQ(g.attached_scales("f", 0), std::vector<std::string>{"r"});
  EXPECT_EQ(g.attached_scales("f", 1), std::vector<std::string>{"z"});
  EXPECT_TRUE(g.attached_scales("square", 0).empty());
  EXPECT_EQ(g.dataset_names(), (std::vector<std::string>{"f", "r", "square", "z"}));
}

// The global heap collections (where variable-length strings live) have no checksum: a zeroed
// object header made libhdf5 loop for ever in H5Aread, a high bit flipped in an object's size
// made it copy past the collection, SIGSEGV (issue 32, second round). The read guard ends the
// process with exit 2 naming the file, and removes the files registered as scratch.
namespace {
/// A file whose one string attribute "name" is the first object of its global heap, read back,
/// then `damage`d at the object's header (16 bytes, the size in its last 8).
fs::path damaged_heap_file(const std::string& name, void (*damage)(char* header)) {
  const fs::path p = temp_dir() / name;
  {
    ws::h5::Writer w(p);
    w.root().attr("name", "a string in the global heap");
    w.commit();
  }
  EXPECT_EQ(ws::h5::Reader(p).root().attr_string("name"), "a string in the global heap");
  std::string bytes;
  {
    std::ifstream in(p, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto heap = bytes.find("GCOL");
  EXPECT_NE(heap, std::string::npos);
  if (heap != std::string::npos) damage(bytes.data() + heap + 16);
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
  return p;
}

/// Reading "name" of `p` in a child exits 2 saying `why`, and the child's scratch file goes.
void expect_refused(const fs::path& p, const std::string& why) {
  const fs::path lock = p.string() + ".lock";
  std::ofstream(lock) << "";
  EXPECT_EXIT(
      {
        const ws::ScratchPath held(lock);
        (void)ws::h5::Reader(p).root().attr_string("name");
      },
      ::testing::ExitedWithCode(2), p.string() + ": cannot be read \\(a damaged file: " + why + "\\)");
  EXPECT_FALSE(fs::exists(lock)) << "exit_now() removes the scratch files";
}
}  // namespace

TEST(H5, ReadOfAStringInAZeroedGlobalHeapObjectEndsWithExit2NamingTheFile) {
  expect_refused(damaged_heap_file("zeroed.h5", [](char* header) { std::fill_n(header, 16, '\0'); }), "reading hangs");
}

TEST(H5, ReadOfAStringOfAHugeSizeInTheGlobalHeapEndsWithExit2NamingTheFile) {
#ifdef __SANITIZE_ADDRESS__
  // What this tests is the guard catching libhdf5's own fault (H5HG_read copying past the
  // collection); AddressSanitizer's memcpy check stops that copy first (memcpy-param-overlap)
  // and aborts, so the guard cannot be reached in an instrumented build. The release build runs it.
  GTEST_SKIP() << "AddressSanitizer stops libhdf5's overrun before the fault the guard handles";
#endif
  expect_refused(damaged_heap_file("huge.h5", [](char* header) { header[15] ^= 0x20; }),
                 "reading it crashed the HDF5 library");
}
