// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/scratch.hpp"

#include <unistd.h>

#include <atomic>
#include <climits>
#include <cstring>
#include <mutex>
#include <string>

namespace ws {
namespace fs = std::filesystem;

namespace {

/// The table of ScratchPath: a slot's path is written while the slot is free and read by
/// exit_now() only while it is in use (`used`, release/acquire), so the signal handler reads no
/// half-written path and frees nothing. Slots are taken under a mutex (never in a handler);
/// the programs register from their main thread, which is also where Linux delivers a signal
/// sent to the process (kill, a timer), so a slot is not reused while the handler reads it.
struct ScratchSlot {
  std::atomic<bool> used{false};
  char path[PATH_MAX];
};
std::atomic<ScratchSlot*> g_scratch[ScratchPath::kMaxScratchPaths];  // allocated once each, never freed
std::mutex g_scratch_mutex;

}  // namespace

ScratchPath::ScratchPath(const fs::path& path) {
  const std::string& s = path.native();
  if (s.size() >= PATH_MAX) return;
  const std::lock_guard<std::mutex> hold(g_scratch_mutex);
  for (int i = 0; i < kMaxScratchPaths; ++i) {
    ScratchSlot* slot = g_scratch[i].load(std::memory_order_acquire);
    if (slot == nullptr) {
      slot = new ScratchSlot;
      g_scratch[i].store(slot, std::memory_order_release);
    } else if (slot->used.load(std::memory_order_relaxed)) {
      continue;
    }
    std::memcpy(slot->path, s.c_str(), s.size() + 1);
    slot->used.store(true, std::memory_order_release);
    slot_ = i;
    return;
  }
}

ScratchPath& ScratchPath::operator=(ScratchPath&& o) noexcept {
  if (this != &o) {
    release();
    slot_ = o.slot_;
    o.slot_ = -1;
  }
  return *this;
}

void ScratchPath::release() noexcept {
  if (slot_ < 0) return;
  const std::lock_guard<std::mutex> hold(g_scratch_mutex);
  g_scratch[slot_].load(std::memory_order_relaxed)->used.store(false, std::memory_order_release);
  slot_ = -1;
}

void exit_now(const char* message, std::size_t length, int code) noexcept {
  for (auto& entry : g_scratch) {
    const ScratchSlot* slot = entry.load(std::memory_order_acquire);
    if (slot != nullptr && slot->used.load(std::memory_order_acquire)) ::unlink(slot->path);
  }
  while (length > 0) {
    const ssize_t n = ::write(STDERR_FILENO, message, length);
    if (n <= 0) break;
    message += n;
    length -= static_cast<std::size_t>(n);
  }
  ::_exit(code);
}

}  // namespace ws
