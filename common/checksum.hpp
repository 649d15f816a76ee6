// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// SHA-256 (FIPS 180-4) of bytes and of files: the packing a run started from (recorded in the
// run file and its checkpoint's fingerprint) and the content checksum of the JSON documents
// the programs write (docs/reliability.md).
#include <filesystem>
#include <string>
#include <string_view>

namespace ws {

/// Lower-case hex SHA-256 of `data`.
std::string sha256_hex(std::string_view data);

/// Lower-case hex SHA-256 of a file's bytes; InputError naming the file if it cannot be read.
std::string sha256_file(const std::filesystem::path& path);

}  // namespace ws
