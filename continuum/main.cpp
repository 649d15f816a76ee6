// wetshear-continuum: the shear-band model that predicts the torque (SPEC §8).
#include <CLI/CLI.hpp>

#include "common/cli.hpp"
#include "common/error.hpp"

int main(int argc, char** argv) {
  return ws::cli::guarded_main("wetshear-continuum", [&]() -> int {
    CLI::App app{"wetshear-continuum: predict the shear band and the torque from fitted laws"};
    app.set_version_flag("--version", ws::cli::version_string("wetshear-continuum"));
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      const int rc = app.exit(e);
      return rc == 0 ? 0 : ws::kExitBadInput;
    }
    return 0;
  });
}
