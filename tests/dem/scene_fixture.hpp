#pragma once
// Shared by the scene tests: the `tiny` preset and a per-process scratch folder.
#include <unistd.h>

#include <filesystem>
#include <set>
#include <string>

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

}  // namespace ws::dem::test
