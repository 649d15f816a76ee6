#pragma once
// Shared helpers for the stage programs' main(): one place turns exceptions
// into messages and exit codes (STYLE.md point 8).
#include <functional>
#include <string>

namespace ws::cli {

/// "wetshear-dem 0.1.0 (git abc123)"
std::string version_string(const std::string& program);

/// Run body(); InputError -> message on stderr, exit 2; other errors -> exit 1.
int guarded_main(const std::string& program, const std::function<int()>& body);

}  // namespace ws::cli
