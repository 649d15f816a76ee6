// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Whole-file text and JSON I/O: written atomically ("<path>.partial-<pid>", then rename),
// so a failed or killed writer never leaves a file that looks complete; read back with
// errors that name the file. Also the checks every stage program makes on its outputs
// before any compute (OutputLock), groups of files committed together (FileGroup), and
// the check that standard output took what was written to it.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/scratch.hpp"

namespace ws {

/// Write `text` to a temporary file beside `path`, then rename it into place.
void write_text_atomic(const std::filesystem::path& path, const std::string& text);

/// Write `text` completely to the temporary file "<path>.partial-<pid>" and return its name
/// (for FileGroup); throws naming the file and the reason (e.g. a full disk).
std::filesystem::path stage_text(const std::filesystem::path& path, const std::string& text);

/// The text of a JSON document as the programs write it: indented, with a final newline, and
/// the content checksum on its second line, `  "checksum": "sha256:HEX",`, HEX being the
/// SHA-256 of the file's bytes without that line (docs/reliability.md: a Python writer
/// produces the same line with pipelines/json_checksum.py). `doc` is a non-empty object; a
/// "checksum" member it has is replaced.
std::string json_text(const nlohmann::json& doc);

/// `doc` as json_text(), atomically.
void write_json_atomic(const std::filesystem::path& path, const nlohmann::json& doc);

/// The option that makes a program read a JSON document whose checksum is missing or does
/// not match its content.
inline constexpr const char* kAcceptEditedJson = "--accept-edited-json";

/// What read_json() does with a document whose checksum is missing or does not match.
struct JsonTrust {
  std::string program;         ///< names the warning ("PROGRAM: warning: ...")
  bool accept_edited = false;  ///< kAcceptEditedJson given: read it, one warning line on stderr
};

/// Parse a JSON file the programs wrote and verify its content checksum; return the
/// document without its "checksum" member. InputError (exit 2) naming the file if it is
/// missing or malformed, and, unless `trust.accept_edited`, if its content changed since it
/// was written or it has no checksum (the message names kAcceptEditedJson); with it, the
/// same as a warning on stderr.
nlohmann::json read_json(const std::filesystem::path& path, const JsonTrust& trust = {});

/// How a JSON document at `document` records the path `p`: relative to the document's own folder,
/// so that a results folder moved or copied elsewhere keeps its references (docs/calibration-
/// output.md, "Paths"); as given when the document goes to standard output (`document` empty).
std::string path_in_document(const std::filesystem::path& p, const std::filesystem::path& document);

/// A path that the document at `document` recorded, usable from the working directory: a relative
/// one is relative to the document's folder.
std::filesystem::path path_from_document(const std::string& recorded, const std::filesystem::path& document);

/// "FILE: what (...)" for a JSON library error met while interpreting the document of FILE
/// (a value of the wrong type or a missing member), without the library's error code.
std::string json_error_message(const std::filesystem::path& file, const std::exception& e);

/// Why writing `path` failed, for messages: the errno text, and whether the file system
/// holding it is full.
std::string write_failure(const std::filesystem::path& path, int err);

/// Files that are committed together or not at all (LAWS.json with LAWS.h5). Each member
/// is first written completely to its temporary file; commit() then renames them into
/// place, the first member added last (readers look for it). If a rename fails, the
/// members already renamed are put back as they were (the earlier files, or none), so a
/// failure leaves either every earlier file or every new one. Without commit() the
/// temporary files are removed.
class FileGroup {
 public:
  FileGroup() = default;
  FileGroup(const FileGroup&) = delete;
  FileGroup& operator=(const FileGroup&) = delete;
  ~FileGroup();
  /// Write `text` for `path` now (to its temporary file).
  void add_text(const std::filesystem::path& path, const std::string& text);
  /// A member written elsewhere to `temporary` (h5::Writer::stage()), to become `path`.
  void add_staged(const std::filesystem::path& temporary, const std::filesystem::path& path);
  void commit();

 private:
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> members_;  // temporary, final
  std::vector<ScratchPath> scratch_;  // the temporaries, for exit_now()
  bool committed_ = false;
};

/// The checks on an output path made before any compute, and the claim on it while the
/// program writes. The constructor refuses (InputError, exit 2, naming `option`) an empty
/// path, an existing directory, a directory that cannot be created or written, a name too
/// long for the file system, and a path that is one of `inputs` (the same file under any
/// name: path, `./`, symbolic or hard link). The same holds for every file written beside
/// the output (`sidecars`: OUT.xmf, OUT.ckpt, OUT_vtu/, ...; and the lock file itself): none
/// may be an input, nor may an input lie inside a sidecar directory. It then takes an
/// exclusive lock on "<path>.lock", so that a second command writing the same output fails
/// at once instead of both reporting success, and removes the temporaries that writers
/// killed earlier left: "<path>.partial-PID", "<sidecar>.partial-PID" and, inside a sidecar
/// directory, "*.partial-PID", of processes no longer alive (never an input). The lock
/// cannot race: the holder removes the lock file before it closes it, and a process whose
/// flock succeeded on a lock file that is no longer the one at "<path>.lock" (removed or
/// replaced between its open and its flock) starts again. The destructor releases the
/// lock and removes the lock file. For the test of that race, the environment variable
/// WETSHEAR_TEST_LOCK_DELAY_MS puts a delay between the open and the flock.
class OutputLock {
 public:
  OutputLock(const std::string& option, const std::filesystem::path& path,
             const std::vector<std::filesystem::path>& inputs = {},
             const std::vector<std::filesystem::path>& sidecars = {});
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  OutputLock(OutputLock&& o) noexcept : lock_(std::move(o.lock_)), fd_(o.fd_), scratch_(std::move(o.scratch_)) {
    o.fd_ = -1;
  }
  ~OutputLock();

 private:
  std::filesystem::path lock_;
  int fd_ = -1;
  ScratchPath scratch_;  // the lock file, for exit_now()
};

/// Refuse (InputError, exit 2) two outputs of one command that are the same file under any
/// name (e.g. `predict --out X.band.csv --csv X`).
void check_distinct_outputs(const std::vector<std::pair<std::string, std::filesystem::path>>& outputs);

/// Flush standard output and throw (exit 1) if any write to it failed (/dev/full, a full
/// disk): a program must not exit 0 having lost its output.
void check_stdout();

}  // namespace ws
