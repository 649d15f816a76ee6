// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/presets.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <system_error>

#include "common/config.hpp"
#include "common/error.hpp"

namespace ws::dem {

namespace fs = std::filesystem;

fs::path preset_dir(const fs::path& exe, const fs::path& source_dir) {
  std::error_code ec;
  const fs::path installed = exe.parent_path().parent_path() / "share" / "wetshear" / "scenes";
  if (fs::is_directory(installed, ec)) return installed;
  return source_dir / "pipelines" / "scenes";
}

std::vector<std::string> preset_names(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".toml") names.push_back(it->path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string preset_list(const fs::path& dir) {
  std::string out;
  for (const auto& n : preset_names(dir)) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "none found in " + dir.string() : out;
}

fs::path preset_path(const std::string& name, const fs::path& dir) {
  const auto names = preset_names(dir);
  if (std::find(names.begin(), names.end(), name) != names.end()) return dir / (name + ".toml");
  std::string msg = fmt::format("--preset {}: no such preset; the presets are {} (in {})", name, preset_list(dir),
                                dir.string());
  // The closest name, as for an unknown scene key (common/config.cpp): within a third of its length.
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, name.size() / 3) + 1;
  for (const auto& n : names)
    if (const std::size_t d = ws::config::edit_distance(name, n); d < best_d) best = n, best_d = d;
  if (!best.empty()) msg += fmt::format(" (did you mean '{}'?)", best);
  throw ws::InputError(msg);
}

fs::path self_path(const char* argv0) {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::absolute(argv0, ec) : p;
}

}  // namespace ws::dem
