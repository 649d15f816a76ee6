// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The shear protocol of the split-bottom cell (docs/physics.md §4.3): start the rotation from a
// settled packing, run to t_end, write the time series (E9 torques) and the coarse-grained
// fields into one HDF5 run file. Checkpoints let a killed run resume bitwise identically.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "common/config.hpp"

namespace ws::h5 {
class Group;
}

namespace ws::dem::scene {

struct RunOptions {
  std::filesystem::path out;                      ///< run file (HDF5)
  std::optional<std::filesystem::path> packing;   ///< settled packing (else fill first)
  bool resume = true;                             ///< continue from OUT.ckpt if it exists
  bool progress = true;
  /// Testing aid: checkpoint every N steps (0: by output.checkpoint_interval wall time).
  std::uint64_t checkpoint_every_steps = 0;
};

/// The root attributes of every run file (docs/run-file.md): version, git, scene type and name,
/// seed, wall and CPU time of all attempts, threads, run.deterministic, throughput.
void write_run_attributes(h5::Group& root, const config::Config& cfg, const std::string& scene, double wall,
                          double cpu, double particle_steps_per_s);
/// One attribute per scene key with its value and unit (a run file's /parameters, docs/run-file.md).
void write_scene_keys(h5::Group& g, const config::Config& cfg);
/// The same keys and values as JSON (`wetshear-dem plan --keys`): what a run of this
/// configuration would write to /parameters, so that a run file can be matched to a run not yet
/// made (pipelines/share.py).
nlohmann::json scene_keys_json(const config::Config& cfg);
/// The run file's `packing` and `packing_sha256` of a run without --packing.
inline constexpr const char* kNoPacking = "none (filled by the run from the scene)";

/// Checkpoint path for a run file.
std::filesystem::path checkpoint_path(const std::filesystem::path& out);
/// Every file and folder a run writes beside its run file OUT: OUT.ckpt, OUT.xmf, OUT.pvd,
/// OUT_vtu/, OUT_snapshots/ (checked against the inputs before the run starts, ws::OutputLock).
std::vector<std::filesystem::path> run_sidecars(const std::filesystem::path& out);

/// Exit status of `wetshear-dem run` stopped by SIGTERM or SIGINT: the checkpoint is written,
/// the run file is not; the same command resumes (EX_TEMPFAIL of sysexits.h; docs/cluster.md).
inline constexpr int kExitInterrupted = 75;

enum class RunStatus { Complete, Interrupted };

/// SIGTERM (Slurm's time limit and preemption) and SIGINT (Ctrl-C): before start_compute(),
/// while the program reads and checks its inputs, the process ends at once with
/// kExitInterrupted, nothing written (the output lock removed, ws::exit_now); from then on they
/// go to request_stop(). One-shot (SA_RESETHAND): a second signal of the same kind ends the
/// process as before.
void install_stop_handlers();
/// The run starts computing (its own fill, or the time loop): from now on a SIGTERM or SIGINT
/// asks for a checkpoint (request_stop()) instead of ending the process.
void start_compute();
/// Ask a running shear loop to write its checkpoint and return RunStatus::Interrupted before
/// its next step; async-signal-safe (the handler's body). `sig` names the cause in messages.
void request_stop(int sig);
/// The signal of the pending stop request, 0 if none.
int stop_requested();

/// Run the scene; writes opts.out atomically at the end and removes the checkpoint. On a stop
/// request it writes the checkpoint instead and returns RunStatus::Interrupted.
RunStatus run_split_bottom(const config::Config& cfg, const RunOptions& opts);

/// The clocks of a scene's time loop (the split-bottom cell's and the shear box's): wall and
/// CPU time since it started, with those of earlier attempts (a resumed run), and its
/// checkpoint cadence: every RunOptions::checkpoint_every_steps steps (a testing aid), else
/// every 1024 steps the wall time since the last checkpoint against output.checkpoint_interval.
class LoopClock {
 public:
  using Clock = std::chrono::steady_clock;
  /// wall_before, cpu_before: of the earlier attempts [s]; interval: output.checkpoint_interval [s].
  LoopClock(const RunOptions& opts, double interval, double wall_before, double cpu_before);
  /// Step k looks at the clock: a checkpoint may be due, the progress line is updated.
  bool tick(std::uint64_t k) const { return every_ ? k % every_ == 0 : (k & 1023) == 0; }
  /// At a tick: a checkpoint is due now (the interval restarts).
  bool checkpoint_due();
  double wall() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }  ///< this attempt's [s]
  double cpu() const;  ///< this attempt's, all threads [s]
  double wall_total() const { return wall_before_ + wall(); }
  double cpu_total() const { return cpu_before_ + cpu(); }

 private:
  std::uint64_t every_;
  double interval_, wall_before_, cpu_before_, cpu0_;
  Clock::time_point t0_, last_;
};

/// A time loop stopped by signal `sig` at time t, step `step` of `steps`, its checkpoint
/// written: says so on stderr (the same command resumes) and returns RunStatus::Interrupted.
RunStatus report_stop(int sig, const RunOptions& opts, double t, std::uint64_t step, std::uint64_t steps);

/// What a run or a fill will cost, for a scheduler's request (`wetshear-dem plan`,
/// pipelines/slurm/): particle counts and steps, from the packing where one is given.
struct Plan {
  std::size_t free = 0, wall = 0;  ///< particles of the run: the packing's, or the fill's insert count
  bool from_packing = false;       ///< counts read from a packing (else estimated from the scene)
  std::uint64_t steps = 0;         ///< shear steps to time.t_end
  std::size_t fill_free = 0;       ///< free particles the fill inserts
  std::uint64_t fill_steps_max = 0;  ///< settling steps up to the cap fill.t_max
  int threads = 1;                 ///< run.threads (0: all cores)
  double checkpoint_interval = 0;  ///< output.checkpoint_interval [s]
};
Plan plan_run(const config::Config& cfg, const std::optional<std::filesystem::path>& packing);

/// What a run or a fill needs, estimated before it starts (docs/reliability.md "Resources"):
/// memory for the particles with their neighbour list and pair history, the field grid's
/// accumulators and the time series; disk for the output, the kept snapshots and the VTU
/// series.
struct Resources {
  double memory = 0, disk = 0;  ///< [bytes]
  std::string detail;           ///< what the estimate counts, for messages
};
Resources estimate_resources(const config::Config& cfg, const Plan& plan, bool fill);

/// Refuse (InputError, exit 2) a run or fill whose estimate exceeds the memory of this machine
/// (physical memory, or the cgroup's limit when lower) or the free space at `out`, giving the
/// estimate. `memory_gib` / `disk_gib` replace what this machine has (e.g. for a bigger one).
void check_resources(const config::Config& cfg, const std::optional<std::filesystem::path>& packing,
                     const std::filesystem::path& out, bool fill, std::optional<double> memory_gib,
                     std::optional<double> disk_gib);

/// Fill and settle, write the packing (wetshear-dem fill).
void fill_split_bottom(const config::Config& cfg, const std::filesystem::path& out, bool progress);

}  // namespace ws::dem::scene
