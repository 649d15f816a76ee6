// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/cli.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <exception>
#include <new>
#include <iostream>

#include "common/config.hpp"
#include "common/error.hpp"
#include "common/files.hpp"
#include "common/h5.hpp"
#include "wetshear_version.hpp"

namespace ws::cli {

std::string version_string(const std::string& program) {
  return fmt::format("{} {} (git {})", program, kVersion, kGitDescribe);
}

int guarded_main(const std::string& program, const std::function<int()>& body) {
  try {
    const int rc = body();
    check_stdout();  // exit 0 only if standard output took everything
    return rc;
  } catch (const InputError& e) {
    const auto& msgs = e.messages();
    std::cerr << program << ": " << msgs.size() << (msgs.size() == 1 ? " error" : " errors") << " in the input:\n";
    for (const auto& m : msgs) std::cerr << "  " << m << '\n';
    return kExitBadInput;
  } catch (const h5::IncompleteFile& e) {
    std::cerr << program << ": " << e.what() << '\n';
    return kExitBadInput;
  } catch (const nlohmann::json::exception& e) {  // a document whose reader did not name the file
    std::cerr << program << ": error in an input document: " << json_error_message("input", e) << '\n';
    return kExitBadInput;
  } catch (const UnphysicalState& e) {
    std::cerr << program << ": the run became unphysical and was stopped (exit " << kExitUnphysical << "): " << e.what()
              << '\n';
    return kExitUnphysical;
  } catch (const std::bad_alloc&) {  // never a bare exception: say what ran out (docs/reliability.md)
    std::cerr << program << ": error: out of memory: an allocation failed; the problem needs more memory than this "
                            "machine gives the process\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << program << ": error: " << e.what() << '\n';
    return kExitFailure;
  }
}

std::string unknown_subcommand(const std::string& word, const std::vector<std::string>& names) {
  std::string list, best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;  // as for an unknown scene key
  for (const auto& n : names) {
    if (n == word) return "";
    list += (list.empty() ? "" : ", ") + n;
    if (const std::size_t d = config::edit_distance(word, n); d < best_d) best = n, best_d = d;
  }
  return fmt::format("unknown subcommand '{}'{}; the subcommands are: {}", word,
                     best.empty() ? "" : fmt::format(" (did you mean '{}'?)", best), list);
}

int report_parse_error(const std::string& program, const std::string& message) {
  std::cerr << program << ": " << message << "\nRun with --help for more information.\n";
  return kExitBadInput;
}

void note_deprecated(const std::string& program, int argc, char** argv,
                     const std::vector<std::pair<std::string, std::string>>& renamed) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    for (const auto& [old_name, new_name] : renamed)
      if (a == old_name || a.starts_with(old_name + "="))
        std::cerr << fmt::format("{}: note: {} is deprecated, use {} (the old spelling goes in the next release)\n",
                                 program, old_name, new_name);
  }
}

}  // namespace ws::cli
