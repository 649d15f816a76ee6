// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/files.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string_view>

#include "common/checksum.hpp"
#include "common/error.hpp"

namespace ws {
namespace fs = std::filesystem;

namespace {

fs::path temporary_for(const fs::path& path) { return path.string() + ".partial-" + std::to_string(::getpid()); }

fs::path directory_of(const fs::path& path) { return path.has_parent_path() ? path.parent_path() : fs::path("."); }

/// The suffixes the programs append to an output name (".ckpt.partial-4194304" is the longest).
constexpr std::size_t kLongestSuffix = 24;

/// The JSON library's text without its code: "[json.exception.type_error.302] type must be
/// string, but is null" -> "type must be string, but is null".
std::string without_library_code(const std::exception& e) {
  std::string what = e.what();
  if (what.starts_with("[json.exception.")) {
    const auto close = what.find("] ");
    if (close != std::string::npos) what.erase(0, close + 2);
  }
  return what;
}

}  // namespace

std::string write_failure(const fs::path& path, int err) {
  std::string s = fmt::format("writing {} failed", path.string());
  if (err != 0) s += fmt::format(": {}", std::strerror(err));
  struct statvfs st {};
  const fs::path dir = directory_of(path);
  const bool full = err == ENOSPC || err == EDQUOT ||
                    (::statvfs(dir.c_str(), &st) == 0 && st.f_bavail * st.f_frsize < 64 * 1024);
  if (full) s += fmt::format(" (the file system holding {} is full)", dir.string());
  return s;
}

fs::path stage_text(const fs::path& path, const std::string& text) {
  const fs::path tmp = temporary_for(path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(write_failure(tmp, errno));
  errno = 0;
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0 &&
                  ::fsync(::fileno(f)) == 0;
  const int err = errno;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw std::runtime_error(write_failure(path, err != 0 ? err : errno));
  }
  return tmp;
}

void write_text_atomic(const fs::path& path, const std::string& text) {
  FileGroup g;
  g.add_text(path, text);
  g.commit();
}

namespace {

// The content checksum of a JSON document (docs/reliability.md): the second line of the file,
// the SHA-256 of the file's bytes without that line.
constexpr const char* kChecksumMember = "checksum";
constexpr std::string_view kFirstLine = "{\n";
constexpr std::string_view kChecksumStart = "  \"checksum\": \"sha256:";
constexpr std::string_view kChecksumEnd = "\",\n";
constexpr std::size_t kHexDigits = 64;

/// Why `text`, the file of `doc`, does not carry the checksum of its content ("" if it does).
std::string checksum_problem(const std::string& text, const nlohmann::json& doc) {
  const std::size_t hex = kFirstLine.size() + kChecksumStart.size(), end = hex + kHexDigits;
  const bool in_place = text.starts_with(kFirstLine) &&
                        text.compare(kFirstLine.size(), kChecksumStart.size(), kChecksumStart) == 0 &&
                        text.size() >= end + kChecksumEnd.size() &&
                        text.compare(end, kChecksumEnd.size(), kChecksumEnd) == 0;
  if (in_place) {
    const std::string body = std::string(kFirstLine) + text.substr(end + kChecksumEnd.size());
    if (sha256_hex(body) == text.substr(hex, kHexDigits)) return "";
    return "its content changed since it was written (its checksum does not match)";
  }
  if (doc.is_object() && doc.contains(kChecksumMember))
    return "its content changed since it was written (its checksum is not on the second line, where the "
           "programs write it: re-formatted or edited)";
  return "it has no content checksum (not written by the programs, or by a version before checksums)";
}

}  // namespace

std::string path_in_document(const std::filesystem::path& p, const std::filesystem::path& document) {
  if (document.empty()) return p.string();
  std::error_code e1, e2;
  const auto target = std::filesystem::weakly_canonical(std::filesystem::absolute(p), e1);
  const auto folder = std::filesystem::weakly_canonical(std::filesystem::absolute(document).parent_path(), e2);
  if (e1 || e2) return p.string();
  const auto rel = target.lexically_relative(folder);
  return rel.empty() ? p.string() : rel.generic_string();
}

std::filesystem::path path_from_document(const std::string& recorded, const std::filesystem::path& document) {
  const std::filesystem::path p(recorded);
  return p.is_absolute() || document.empty() ? p : document.parent_path() / p;
}

std::string json_text(const nlohmann::json& doc) {
  if (!doc.is_object() || doc.empty() || (doc.size() == 1 && doc.contains(kChecksumMember)))
    throw std::logic_error("json_text: a document is a non-empty object");
  std::string body;
  if (doc.contains(kChecksumMember)) {  // the checksum of a document read back: made anew
    nlohmann::json content = doc;
    content.erase(kChecksumMember);
    body = content.dump(2) + "\n";
  } else {
    body = doc.dump(2) + "\n";
  }
  return std::string(kFirstLine) + std::string(kChecksumStart) + sha256_hex(body) + std::string(kChecksumEnd) +
         body.substr(kFirstLine.size());
}

void write_json_atomic(const fs::path& path, const nlohmann::json& doc) { write_text_atomic(path, json_text(doc)); }

nlohmann::json read_json(const fs::path& path, const JsonTrust& trust) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open", path.string()));
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("{}: cannot read", path.string()));
  const std::string text = std::move(bytes).str();
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: not valid JSON: {}", path.string(), without_library_code(e)));
  }
  if (const std::string problem = checksum_problem(text, doc); !problem.empty()) {
    if (!trust.accept_edited)
      throw InputError(fmt::format("{}: {}; refused (check it, or pass {} to read it anyway)", path.string(), problem,
                                   kAcceptEditedJson));
    std::cerr << fmt::format("{}: warning: {}: {}; read anyway ({})\n", trust.program, path.string(), problem,
                             kAcceptEditedJson);
  }
  if (doc.is_object()) doc.erase(kChecksumMember);
  return doc;
}

std::string json_error_message(const fs::path& file, const std::exception& e) {
  std::string what = without_library_code(e);
  std::string where;
  if (what.starts_with("(")) {
    const auto close = what.find(") ");
    if (close != std::string::npos) {
      where = what.substr(1, close - 1);
      what.erase(0, close + 2);
    }
  }
  return fmt::format("{}: {}{} (not the document this program expects here)", file.string(),
                     where.empty() ? "" : "at " + where + ": ", what);
}

FileGroup::~FileGroup() {
  if (committed_) return;
  std::error_code ec;
  for (const auto& m : members_) fs::remove(m.first, ec);
}

void FileGroup::add_text(const fs::path& path, const std::string& text) {
  scratch_.emplace_back(temporary_for(path));  // before it exists: stage_text() may be where a signal lands
  members_.emplace_back(stage_text(path, text), path);
}

void FileGroup::add_staged(const fs::path& temporary, const fs::path& path) {
  scratch_.emplace_back(temporary);
  members_.emplace_back(temporary, path);
}

void FileGroup::commit() {
  if (committed_) throw std::logic_error("FileGroup committed twice");
  // Keep the earlier files under a second name until every rename has succeeded.
  std::vector<fs::path> backup(members_.size());
  std::error_code ec;
  for (std::size_t i = 0; i < members_.size(); ++i) {
    const fs::path& final = members_[i].second;
    if (!fs::exists(final, ec)) continue;
    backup[i] = final.string() + ".previous-" + std::to_string(::getpid());
    fs::remove(backup[i], ec);
    fs::create_hard_link(final, backup[i], ec);
    if (ec) backup[i].clear();  // no hard links here: a failure below can only remove the new file
  }
  std::size_t done = 0;
  std::string failure;
  for (std::size_t k = members_.size(); k-- > 0; ++done) {  // the first member last
    fs::rename(members_[k].first, members_[k].second, ec);
    if (ec) {
      failure = fmt::format("cannot rename {} to {}: {}", members_[k].first.string(), members_[k].second.string(),
                            ec.message());
      break;
    }
  }
  if (!failure.empty()) {
    for (std::size_t j = 0; j < done; ++j) {  // undo the renames made
      const std::size_t k = members_.size() - 1 - j;
      std::error_code e2;
      if (!backup[k].empty()) {
        fs::rename(backup[k], members_[k].second, e2);
      } else {
        fs::remove(members_[k].second, e2);
      }
      backup[k].clear();
    }
    for (const auto& b : backup)
      if (!b.empty()) fs::remove(b, ec);
    for (const auto& m : members_) fs::remove(m.first, ec);
    throw std::runtime_error(failure + "; no file of the group was changed");
  }
  for (const auto& b : backup)
    if (!b.empty()) fs::remove(b, ec);
  committed_ = true;
  scratch_.clear();
}

namespace {

/// `out` (a file or a directory the command writes) is `in` under any name, or `in` lies inside it.
bool harms(const fs::path& out, const fs::path& in) {
  std::error_code ec;
  const fs::path co = fs::weakly_canonical(out, ec);
  std::error_code e2;
  const fs::path ci = fs::weakly_canonical(in, e2);
  if (!ec && !e2) {
    if (co == ci) return true;
    const std::string o = co.string(), i = ci.string();
    if (i.size() > o.size() && i.starts_with(o) && i[o.size()] == '/') return true;  // inside a sidecar directory
  }
  std::error_code e3;
  if (fs::exists(out, e3) && fs::exists(in, e3) && fs::equivalent(in, out, e3)) return true;  // a hard link
  std::error_code e4;
  if (fs::is_directory(out, e4))
    for (const auto& entry : fs::directory_iterator(out, e4)) {
      std::error_code e5;
      if (fs::equivalent(entry.path(), in, e5)) return true;  // a hard link inside it
    }
  return false;
}

bool is_input(const fs::path& p, const std::vector<fs::path>& inputs) {
  for (const auto& in : inputs) {
    std::error_code ec;
    if (fs::equivalent(p, in, ec)) return true;
  }
  return false;
}

/// "NAME.partial-PID" of a process no longer alive (not this one).
bool dead_temporary(const std::string& n, const std::string& prefix) {
  if (!n.starts_with(prefix)) return false;
  const std::string pid = n.substr(prefix.size());
  if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos || pid.size() > 9) return false;
  const long p = std::stol(pid);
  return !(p == static_cast<long>(::getpid()) || ::kill(static_cast<pid_t>(p), 0) == 0 || errno == EPERM);
}

}  // namespace

void check_distinct_outputs(const std::vector<std::pair<std::string, fs::path>>& outputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i)
    for (std::size_t j = i + 1; j < outputs.size(); ++j)
      if (harms(outputs[i].second, outputs[j].second))
        throw InputError(fmt::format("{} {} and {} {}: the same file; the outputs of one command must differ",
                                     outputs[i].first, outputs[i].second.string(), outputs[j].first,
                                     outputs[j].second.string()));
}

OutputLock::OutputLock(const std::string& option, const fs::path& path, const std::vector<fs::path>& inputs,
                       const std::vector<fs::path>& sidecars) {
  if (path.empty()) throw InputError(option + " \"\": an output file name is needed");
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw InputError(fmt::format("{} {}: is a directory; give the name of the file to write", option, path.string()));
  if (!path.has_filename())
    throw InputError(fmt::format("{} {}: names a directory; give the name of the file to write", option, path.string()));
  const std::string name = path.filename().string();
  if (name.size() + kLongestSuffix > NAME_MAX)
    throw InputError(fmt::format("{} {}...: the file name has {} characters; allowed at most {} (the file system's "
                                 "limit of {} less the temporary suffixes)", option, name.substr(0, 40), name.size(),
                                 NAME_MAX - kLongestSuffix, NAME_MAX));
  const fs::path dir = directory_of(path);
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec))
    throw InputError(fmt::format("{} {}: the directory {} does not exist and cannot be created", option,
                                 path.string(), dir.string()));
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw InputError(fmt::format("{} {}: cannot write in the directory {}: {}", option, path.string(), dir.string(),
                                 std::strerror(errno)));
  lock_ = path.string() + ".lock";
  std::vector<fs::path> written{path, lock_};
  written.insert(written.end(), sidecars.begin(), sidecars.end());
  for (const auto& in : inputs)
    for (const auto& w : written)
      if (harms(w, in))
        throw InputError(fmt::format(
            "{} {}: {} is also an input of this command ({}); writing it would destroy the input (choose another "
            "output name)", option, path.string(), w == path ? "the output" : "the file written beside it, " + w.string(),
            in.string()));
  const char* delay = std::getenv("WETSHEAR_TEST_LOCK_DELAY_MS");
  for (int attempt = 0;; ++attempt) {
    fd_ = ::open(lock_.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw InputError(fmt::format("{} {}: cannot create {}: {}", option, path.string(), lock_.string(),
                                   std::strerror(errno)));
    if (delay && attempt == 0) ::usleep(static_cast<useconds_t>(std::strtoul(delay, nullptr, 10) * 1000));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      fd_ = -1;
      throw InputError(fmt::format("{} {}: another process is writing this output now (it holds {}); wait for it or "
                                   "choose another output name", option, path.string(), lock_.string()));
    }
    // The lock counts only on the file that is at lock_ now: its holder may have removed it
    // (and another process created a new one) between our open and our flock.
    struct stat held {}, now {};
    if (::fstat(fd_, &held) == 0 && ::stat(lock_.c_str(), &now) == 0 && held.st_dev == now.st_dev &&
        held.st_ino == now.st_ino)
      break;
    ::close(fd_);
    fd_ = -1;
    if (attempt == 100)
      throw InputError(fmt::format("{} {}: cannot take the lock {}: other processes keep replacing it", option,
                                   path.string(), lock_.string()));
  }
  scratch_ = ScratchPath(lock_);  // held: exit_now() removes it as the destructor would
  // Under the lock, temporaries of this output and its sidecars are those of writers that died.
  std::vector<fs::path> mine{path};
  mine.insert(mine.end(), sidecars.begin(), sidecars.end());
  for (const auto& m : mine) {
    const fs::path mdir = directory_of(m);
    const std::string prefix = m.filename().string() + ".partial-";
    for (const auto& entry : fs::directory_iterator(mdir, ec)) {
      if (!dead_temporary(entry.path().filename().string(), prefix) || is_input(entry.path(), inputs)) continue;
      std::error_code e2;
      fs::remove(entry.path(), e2);
    }
    std::error_code e3;
    if (m != path && fs::is_directory(m, e3))
      for (const auto& entry : fs::directory_iterator(m, e3)) {
        const std::string n = entry.path().filename().string();
        const auto at = n.rfind(".partial-");
        if (at == std::string::npos || !dead_temporary(n, n.substr(0, at) + ".partial-") ||
            is_input(entry.path(), inputs))
          continue;
        std::error_code e2;
        fs::remove(entry.path(), e2);
      }
  }
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  std::error_code ec;
  fs::remove(lock_, ec);
  ::close(fd_);
}

void check_stdout() {
  std::cout.flush();
  errno = 0;
  const bool flushed = std::fflush(stdout) == 0;
  if (!std::cout || !flushed || std::ferror(stdout)) {
    const int err = errno;
    std::cout.clear();
    std::clearerr(stdout);
    throw std::runtime_error(fmt::format("writing to standard output failed{}{}; the output is incomplete",
                                         err ? ": " : "", err ? std::strerror(err) : ""));
  }
}

}  // namespace ws
