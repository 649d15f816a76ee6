#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cstring>
#include <filesystem>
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
