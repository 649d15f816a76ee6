#pragma once
// The shear protocol of the split-bottom cell (docs/physics.md §4.3): start the rotation from a
// settled packing, run to t_end, write the time series (E9 torques) and the coarse-grained
// fields into one HDF5 run file. Checkpoints let a killed run resume bitwise identically.
#include <filesystem>
#include <optional>

#include "common/config.hpp"

namespace ws::dem::scene {

struct RunOptions {
  std::filesystem::path out;                      ///< run file (HDF5)
  std::optional<std::filesystem::path> packing;   ///< settled packing (else fill first)
  bool resume = true;                             ///< continue from OUT.ckpt if it exists
  bool progress = true;
  /// Testing aid: checkpoint every N steps (0: by output.checkpoint_interval wall time).
  std::uint64_t checkpoint_every_steps = 0;
};

/// Checkpoint path for a run file.
std::filesystem::path checkpoint_path(const std::filesystem::path& out);

/// Run the scene; writes opts.out atomically at the end and removes the checkpoint.
void run_split_bottom(const config::Config& cfg, const RunOptions& opts);

/// Fill and settle, write the packing (wetshear-dem fill).
void fill_split_bottom(const config::Config& cfg, const std::filesystem::path& out, bool progress);

}  // namespace ws::dem::scene
