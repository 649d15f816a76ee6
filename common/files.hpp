#pragma once
// Whole-file text and JSON I/O: written atomically ("<path>.partial-<pid>", then rename),
// so a failed or killed writer never leaves a file that looks complete; read back with
// errors that name the file.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace ws {

/// Write `text` to a temporary file beside `path`, then rename it into place.
void write_text_atomic(const std::filesystem::path& path, const std::string& text);

/// `doc` indented, atomically.
void write_json_atomic(const std::filesystem::path& path, const nlohmann::json& doc);

/// Parse a JSON file; InputError naming the file if it is missing or malformed.
nlohmann::json read_json(const std::filesystem::path& path);

}  // namespace ws
