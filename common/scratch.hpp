// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Files a process must remove when it ends at once from a signal handler (a read that hangs
// or crashes in a damaged file, a stop before any compute; docs/reliability.md): its output locks and
// its writers' temporaries, registered while they exist, and exit_now(), which removes them.
#include <cstddef>
#include <filesystem>

namespace ws {

/// A file that exists only while this process works on it (an output lock, a writer's
/// temporary): registered for as long as the object lives, so that exit_now() removes it.
/// Registration is best effort (at most kMaxScratchPaths at once, each shorter than PATH_MAX).
class ScratchPath {
 public:
  static constexpr int kMaxScratchPaths = 1024;
  ScratchPath() = default;
  explicit ScratchPath(const std::filesystem::path& path);
  ScratchPath(const ScratchPath&) = delete;
  ScratchPath& operator=(const ScratchPath&) = delete;
  ScratchPath(ScratchPath&& o) noexcept : slot_(o.slot_) { o.slot_ = -1; }
  ScratchPath& operator=(ScratchPath&& o) noexcept;
  ~ScratchPath() { release(); }
  /// No longer removed by exit_now() (the file was renamed into place or removed).
  void release() noexcept;

 private:
  int slot_ = -1;
};

/// End the process at once from a signal handler: remove every registered ScratchPath, write
/// `message` (`length` bytes) to standard error and _exit(code), without destructors or exit
/// handlers. Async-signal-safe (unlink, write, _exit): for a read that hangs or crashes in a
/// damaged file (common/h5.cpp) and a stop before any compute (dem/scene/run.cpp; docs/reliability.md).
[[noreturn]] void exit_now(const char* message, std::size_t length, int code) noexcept;

}  // namespace ws
