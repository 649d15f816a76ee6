#pragma once
// JSON documents written atomically (temporary file + rename) and read back
// with errors that name the file.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "common/files.hpp"

namespace ws::calib {

using ws::read_json;          // common/files.hpp
using ws::write_json_atomic;  // common/files.hpp

/// A number, or null when not finite (JSON has no NaN / inf).
nlohmann::json number(double v);

}  // namespace ws::calib
