// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// JSON documents written atomically (temporary file + rename) and read back
// with errors that name the file.
#include <filesystem>

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "common/files.hpp"

namespace ws::calib {

using ws::read_json;          // common/files.hpp
using ws::write_json_atomic;  // common/files.hpp

/// A number, or null when not finite (JSON has no NaN / inf).
nlohmann::json number(double v);

/// A fit's parameter covariance (p x p row-major, for the first p names) as
/// {"parameters", "matrix", "correlation"}, null when the sizes do not match.
nlohmann::json covariance_json(const std::vector<std::string>& names, const std::vector<double>& C);

}  // namespace ws::calib
