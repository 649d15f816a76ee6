// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Scene presets (`--preset NAME`): the TOML files of pipelines/scenes, found beside the
// program: PREFIX/share/wetshear/scenes for an installed wetshear-dem (PREFIX/bin, `cmake
// --install`), else the source tree's pipelines/scenes (a build tree's binary).
#include <filesystem>
#include <string>
#include <vector>

namespace ws::dem {

/// The folder of the presets for the program at `exe` (its path) built from `source_dir`:
/// exe/../share/wetshear/scenes where it exists, else source_dir/pipelines/scenes.
std::filesystem::path preset_dir(const std::filesystem::path& exe, const std::filesystem::path& source_dir);

/// The preset names of a folder (its *.toml files without the extension), sorted.
std::vector<std::string> preset_names(const std::filesystem::path& dir);

/// The scene file of preset `name` in `dir`; an unknown name is an InputError that lists the
/// presets and the closest one.
std::filesystem::path preset_path(const std::string& name, const std::filesystem::path& dir);

/// "paper, quick, reference, tiny": the names for a help text.
std::string preset_list(const std::filesystem::path& dir);

/// This program's own path (/proc/self/exe), or `argv0` where that cannot be read.
std::filesystem::path self_path(const char* argv0);

}  // namespace ws::dem
