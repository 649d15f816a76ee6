// wetshear-calibrate: fits of the macroscopic laws (SPEC §7).
#include <CLI/CLI.hpp>

#include "common/cli.hpp"
#include "common/error.hpp"

int main(int argc, char** argv) {
  return ws::cli::guarded_main("wetshear-calibrate", [&]() -> int {
    CLI::App app{"wetshear-calibrate: fit the yield law and the cohesion and torque laws from DEM run files"};
    app.set_version_flag("--version", ws::cli::version_string("wetshear-calibrate"));
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      const int rc = app.exit(e);
      return rc == 0 ? 0 : ws::kExitBadInput;
    }
    return 0;
  });
}
