#pragma once
// JSON documents written atomically (temporary file + rename) and read back
// with errors that name the file.
#include <filesystem>

#include <nlohmann/json.hpp>

namespace ws::calib {

/// Write `doc` (indented) to "<path>.partial-<pid>", then rename to path.
void write_json_atomic(const std::filesystem::path& path, const nlohmann::json& doc);

/// Parse a JSON file; InputError naming the file if missing or malformed.
nlohmann::json read_json(const std::filesystem::path& path);

/// A number, or null when not finite (JSON has no NaN / inf).
nlohmann::json number(double v);

}  // namespace ws::calib
