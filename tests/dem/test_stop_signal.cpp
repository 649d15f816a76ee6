// SPDX-License-Identifier: GPL-3.0-or-later
// SIGTERM and SIGINT during `wetshear-dem run` (issue 18): the run writes its checkpoint at the
// step it has reached, exits with kExitInterrupted (75), and the same command then ends bitwise
// identical to an uninterrupted run. This is what a Slurm time limit or preemption sends.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "common/h5.hpp"
#include "dem/scene/fill.hpp"
#include "dem/scene/run.hpp"
#include "common/scene_schema.hpp"
#include "scene_fixture.hpp"

namespace fs = std::filesystem;
using namespace ws::dem;

namespace {

const std::string kBin = std::string(WS_BINARY_DIR) + "/bin/wetshear-dem";
// Long enough (about 2.7 s on an idle core) that the signal below always lands in the shear loop.
constexpr const char* kEnd = "time.t_end=1.5";

/// `wetshear-dem run` on the tiny scene in a child; returns its pid.
pid_t start_run(const fs::path& pack, const fs::path& out) {
  const pid_t child = ::fork();
  if (child == 0) {
    ::execl(kBin.c_str(), kBin.c_str(), "run", "--config", test::kTiny.c_str(), "--set", kEnd, "--packing",
            pack.c_str(), "--out", out.c_str(), "--quiet", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return child;
}

int wait_exit(pid_t child) {
  int status = 0;
  ::waitpid(child, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

class StopSignal : public ::testing::TestWithParam<int> {};

TEST_P(StopSignal, CheckpointsExitsWithTheDocumentedCodeAndResumesBitwise) {
  const int sig = GetParam();
  const fs::path dir = test::scratch_dir(std::string("stop_") + std::to_string(sig));
  const fs::path pack = dir / "pack.h5", whole = dir / "uninterrupted.h5", cut = dir / "stopped.h5";
  const auto cfg = ws::scene_schema().load(fs::path(test::kTiny), {kEnd});
  scene::fill_split_bottom(cfg, pack, false);
  ASSERT_EQ(wait_exit(start_run(pack, whole)), 0);
  const auto n_end = static_cast<long long>(scene::plan_run(cfg, pack).steps);

  // Default checkpoint cadence (600 s of wall time): the only checkpoint is the one the signal
  // asks for. Signal once the run is in its shear loop, i.e. some steps are done.
  const pid_t child = start_run(pack, cut);
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  ASSERT_EQ(::kill(child, sig), 0);
  ASSERT_EQ(wait_exit(child), scene::kExitInterrupted) << "the documented exit code (run finished too early?)";
  const fs::path ckpt = scene::checkpoint_path(cut);
  ASSERT_TRUE(fs::exists(ckpt)) << "the signal writes a checkpoint";
  EXPECT_FALSE(fs::exists(cut)) << "no run file from an interrupted run";
  const long long k = ws::h5::Reader(ckpt).root().open_group("state").attr_int("steps");
  EXPECT_GT(k, 0) << "stopped inside the shear loop";
  EXPECT_LT(k, n_end);

  ASSERT_EQ(wait_exit(start_run(pack, cut)), 0) << "the same command resumes";
  EXPECT_FALSE(fs::exists(ckpt));
  test::expect_same_run_bits(whole, cut);
}

INSTANTIATE_TEST_SUITE_P(TermAndInt, StopSignal, ::testing::Values(SIGTERM, SIGINT),
                         [](const auto& info) { return info.param == SIGTERM ? "SIGTERM" : "SIGINT"; });

TEST(StopSignal, RequestBeforeTheLoopCheckpointsTheStartAndReturnsInterrupted) {
  const fs::path dir = test::scratch_dir("stop_request");
  const auto cfg = ws::scene_schema().load(fs::path(test::kTiny), {"time.t_end=0.05", "cg.t_start=0.02"});
  const fs::path pack = dir / "pack.h5", out = dir / "run.h5";
  scene::fill_split_bottom(cfg, pack, false);
  scene::RunOptions ro;
  ro.out = out;
  ro.packing = pack;
  ro.progress = false;
  scene::request_stop(SIGTERM);
  EXPECT_EQ(scene::run_split_bottom(cfg, ro), scene::RunStatus::Interrupted);
  scene::request_stop(0);
  EXPECT_EQ(ws::h5::Reader(scene::checkpoint_path(out)).root().open_group("state").attr_int("steps"), 0);
  EXPECT_EQ(scene::run_split_bottom(cfg, ro), scene::RunStatus::Complete);
  EXPECT_TRUE(fs::exists(out));
}

}  // namespace
