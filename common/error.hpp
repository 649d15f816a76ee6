// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Typed exceptions. Library code throws; only main() turns them into exit codes
// (only main turns them into exit codes): InputError -> 2, UnphysicalState -> 3, everything else -> 1.
#include <stdexcept>
#include <string>
#include <vector>

namespace ws {

/// Bad user input (configuration, command line, input files). Carries every
/// problem found, so a user can fix them all at once.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message), messages_{message} {}
  explicit InputError(std::vector<std::string> messages)
      : std::runtime_error(join(messages)), messages_(std::move(messages)) {}
  const std::vector<std::string>& messages() const { return messages_; }

 private:
  static std::string join(const std::vector<std::string>& m) {
    std::string s;
    for (const auto& x : m) {
      if (!s.empty()) s += '\n';
      s += x;
    }
    return s;
  }
  std::vector<std::string> messages_;
};

/// A numerical method failed (no convergence, degenerate data).
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The simulated system left the physically possible (the run's sanity guard: kinetic
/// energy above what the drive, gravity and adhesion can supply, a particle outside the
/// cell, a non-finite value). The parameters, although each in its range, do not give a
/// stable run together; the run file is not written (exit 3).
class UnphysicalState : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Exit codes shared by all stage programs.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitUnphysical = 3;

}  // namespace ws
