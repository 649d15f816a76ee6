// wetshear-dem: the DEM producer (SPEC §4-6).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <iostream>

#include "common/cli.hpp"
#include "common/error.hpp"
#include "dem/scene_schema.hpp"

int main(int argc, char** argv) {
  return ws::cli::guarded_main("wetshear-dem", [&]() -> int {
    CLI::App app{"wetshear-dem: discrete element simulations of wet granular materials in a split-bottom ring shear cell"};
    app.set_version_flag("--version", ws::cli::version_string("wetshear-dem"));
    app.require_subcommand(1);

    auto* schema_cmd = app.add_subcommand("schema", "print the scene configuration reference");
    bool markdown = false;
    schema_cmd->add_flag("--markdown", markdown, "Markdown table (as in docs/config-reference.md)");

    auto* run_cmd = app.add_subcommand("run", "run a scene file");
    std::string config_file, out_file;
    std::vector<std::string> sets;
    run_cmd->add_option("--config", config_file, "scene file (TOML)")->check(CLI::ExistingFile);
    run_cmd->add_option("--set", sets, "override a key: --set contact.k=150 (repeatable)");
    run_cmd->add_option("--out", out_file, "run file (HDF5) to write")->required();
    run_cmd->footer("\n" + ws::dem::scene_schema().help());

    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      const int rc = app.exit(e);
      return rc == 0 ? 0 : ws::kExitBadInput;
    }

    if (*schema_cmd) {
      std::cout << (markdown ? ws::dem::scene_schema().markdown() : ws::dem::scene_schema().help());
      return 0;
    }
    if (*run_cmd) {
      const auto cfg = ws::dem::scene_schema().load(
          config_file.empty() ? std::nullopt : std::optional<std::filesystem::path>(config_file), sets);
      (void)cfg;
      throw std::runtime_error("the split-bottom scene is not implemented yet");
    }
    return 0;
  });
}
