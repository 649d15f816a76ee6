// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Shared by the scene tests: the `tiny` preset and a per-process scratch folder.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <set>
#include <string>

#include "common/h5.hpp"

namespace ws::dem::test {

inline const std::string kTiny = std::string(WS_SOURCE_DIR) + "/pipelines/scenes/tiny.toml";

/// A scratch folder of this test process: temp/ws_<tag>_<pid>, emptied on first use (a
/// folder left by an earlier process with the same pid may hold files of an older build).
inline std::filesystem::path scratch_dir(const std::string& tag) {
  static std::set<std::string> fresh;  // tags already emptied by this process
  const auto d = std::filesystem::temp_directory_path() / ("ws_" + tag + "_" + std::to_string(::getpid()));
  if (fresh.insert(tag).second) std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// Two run files agree bit for bit in the time series, the fields and the final state.
inline void expect_same_run_bits(const std::filesystem::path& a, const std::filesystem::path& b) {
  ws::h5::Reader ra(a), rb(b);
  for (const char* group : {"timeseries", "fields", "final"}) {
    const auto ga = ra.root().open_group(group), gb = rb.root().open_group(group);
    for (const char* name : {"t", "torque_outer", "torque_inner", "kinetic_energy", "n_bridges", "density", "tau",
                             "gammadot", "pos", "vel", "omega"}) {
      if (!ga.has(name)) continue;
      const auto va = ga.read(name), vb = gb.read(name);
      ASSERT_EQ(va.size(), vb.size()) << group << "/" << name;
      for (std::size_t i = 0; i < va.size(); ++i)
        ASSERT_EQ(std::memcmp(&va[i], &vb[i], sizeof(double)), 0) << group << "/" << name << "[" << i << "]";
    }
  }
}

}  // namespace ws::dem::test
