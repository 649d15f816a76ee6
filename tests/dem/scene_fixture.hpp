#pragma once
// Shared by the scene tests: the `tiny` preset and a per-process scratch folder.
#include <unistd.h>

#include <filesystem>
#include <string>

namespace ws::dem::test {

inline const std::string kTiny = std::string(WS_SOURCE_DIR) + "/pipelines/scenes/tiny.toml";

/// A scratch folder of this test process, created on first use: temp/ws_<tag>_<pid>.
inline std::filesystem::path scratch_dir(const std::string& tag) {
  const auto d = std::filesystem::temp_directory_path() / ("ws_" + tag + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace ws::dem::test
