// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Shared helpers for the stage programs' main(): one place turns exceptions
// into messages and exit codes (validate once, throw, exit only in main).
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace ws::cli {

/// "wetshear-dem 0.1.0 (git abc123)"
std::string version_string(const std::string& program);

/// Run body(); InputError -> message on stderr, exit 2; other errors -> exit 1.
int guarded_main(const std::string& program, const std::function<int()>& body);

/// -q/--quiet and -v/--verbose, the same in the three programs.
struct Verbosity {
  bool quiet = false;    ///< errors only: no progress, no warnings, no list of written files
  bool verbose = false;  ///< also what is done: inputs, derived parameters, results
};
/// The start of every program's command line (App a CLI::App; call before adding the
/// subcommands): --version, exactly one subcommand, and -q/--quiet, -v/--verbose into v, which
/// are accepted after the subcommand too (`wetshear-dem run ... -q`).
template <class App>
void add_program_options(App& app, const std::string& program, Verbosity& v) {
  app.set_version_flag("--version", version_string(program));
  app.require_subcommand(1);
  app.fallthrough();
  app.add_flag("-q,--quiet", v.quiet, "print only errors: no progress, warnings or list of written files");
  app.add_flag("-v,--verbose", v.verbose, "also print inputs, derived parameters and results");
}

/// A subcommand and what it does: the function that adds a subcommand declares its options
/// beside the code that reads them and returns this (the action holding the options' storage);
/// main() runs the one the command line chose (run_chosen). App is a CLI::App.
template <class App>
struct Subcommand {
  App* app;
  std::function<int()> run;
};

/// The exit code of the chosen subcommand's action (add_program_options requires exactly one).
template <class App>
int run_chosen(const std::vector<Subcommand<App>>& subcommands) {
  for (const auto& s : subcommands)
    if (s.app->parsed()) return s.run();
  return 0;
}

/// --accept-edited-json (common/files.hpp kAcceptEditedJson) on a subcommand that reads JSON
/// documents the programs wrote: read one whose content checksum is missing or does not
/// match, with a warning. App is a CLI::App.
template <class App>
void add_accept_edited_json_flag(App& sub, bool& accept) {
  sub.add_flag("--accept-edited-json", accept,
               "read a JSON input whose content checksum is missing or does not match (edited by hand, "
               "or written before checksums), with a warning for each such file");
}

/// What an unknown subcommand WORD gets: "unknown subcommand 'rnu' (did you mean 'run'?); the
/// subcommands are: a, b, c" ("" when WORD is one of them).
std::string unknown_subcommand(const std::string& word, const std::vector<std::string>& names);

/// "PROGRAM: MESSAGE" and the pointer to --help on stderr; returns kExitBadInput.
int report_parse_error(const std::string& program, const std::string& message);

/// app.parse(argc, argv) (App a CLI::App, ParseError CLI::ParseError) with the errors named:
/// PROGRAM [SUBCOMMAND]: MESSAGE on stderr, and for an unknown subcommand the word, the closest
/// one and the list. Returns -1 to go on, else the exit code (0 after --help or --version,
/// kExitBadInput on an error).
template <class ParseError, class App>
int parse(const std::string& program, App& app, int argc, char** argv) {
  std::vector<std::string> names;
  for (const auto* sub : app.get_subcommands([](const auto*) { return true; })) names.push_back(sub->get_name());
  if (argc > 1 && argv[1][0] != '-' && !names.empty()) {
    const std::string msg = unknown_subcommand(argv[1], names);
    if (!msg.empty()) return report_parse_error(program, msg);
  }
  try {
    app.parse(argc, argv);
  } catch (const ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::string where = program;
    for (const auto* sub : app.get_subcommands()) where += " " + sub->get_name();
    return report_parse_error(where, e.what());
  }
  return -1;
}

/// A program's main(): an App (a CLI::App) with the description, add_program_options, the
/// subcommands `commands(app, verbosity)` adds (returning a std::vector<Subcommand<App>>), the
/// parse (ParseError: CLI::ParseError) and the chosen one's action, exceptions as guarded_main.
template <class App, class ParseError, class Commands>
int program_main(const std::string& program, const std::string& description, int argc, char** argv,
                 Commands&& commands) {
  return guarded_main(program, [&]() -> int {
    App app{description};
    Verbosity verb;
    add_program_options(app, program, verb);
    const std::vector<Subcommand<App>> subcommands = commands(app, static_cast<const Verbosity&>(verb));
    if (const int rc = parse<ParseError>(program, app, argc, argv); rc >= 0) return rc;
    return run_chosen(subcommands);
  });
}

/// Options renamed to kebab-case: {old, new} pairs. Each old spelling found in argv (alone or
/// as old=VALUE) gets a note on stderr; the old spellings stay accepted for one release.
void note_deprecated(const std::string& program, int argc, char** argv,
                     const std::vector<std::pair<std::string, std::string>>& renamed);

}  // namespace ws::cli
