// SPDX-License-Identifier: GPL-3.0-or-later
// Faults of writing and reading files (docs/reliability.md): group commits, output checks,
// checksums. The command-line regressions of issue 22 are in tests/fuzz/regressions.py.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "common/checksum.hpp"
#include "common/error.hpp"
#include "common/files.hpp"
#include "common/h5.hpp"

namespace fs = std::filesystem;

namespace {
fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ws_reliability_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
void spit(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
std::vector<std::string> names(const fs::path& d) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(d)) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}
}  // namespace

TEST(FileGroup, CommitsEveryMemberIncludingAStagedHdf5File) {
  const fs::path d = scratch("group_ok");
  spit(d / "laws.json", "earlier json");
  {
    ws::FileGroup g;
    g.add_text(d / "laws.json", "new json");
    ws::h5::Writer w(d / "laws.h5");
    w.root().attr("x", 2.5);
    w.stage();
    EXPECT_FALSE(fs::exists(d / "laws.h5")) << "staged, not yet renamed";
    g.add_staged(w.temporary_path(), d / "laws.h5");
    EXPECT_EQ(slurp(d / "laws.json"), "earlier json") << "nothing changes before commit()";
    g.commit();
  }
  EXPECT_EQ(slurp(d / "laws.json"), "new json");
  EXPECT_DOUBLE_EQ(ws::h5::Reader(d / "laws.h5").root().attr_real("x"), 2.5);
  EXPECT_EQ(names(d), (std::vector<std::string>{"laws.h5", "laws.json"})) << "no temporary or backup left";
}

TEST(FileGroup, AFailedRenamePutsBackTheMembersAlreadyRenamed) {
  const fs::path d = scratch("group_fail");
  spit(d / "b.csv", "earlier b");
  fs::create_directories(d / "a.json" / "occupied");  // renaming a file onto a non-empty directory fails
  ws::FileGroup g;
  g.add_text(d / "a.json", "new a");  // renamed last
  g.add_text(d / "b.csv", "new b");   // renamed first, then put back
  EXPECT_THROW(g.commit(), std::runtime_error);
  EXPECT_EQ(slurp(d / "b.csv"), "earlier b") << "the group is committed together or not at all";
  EXPECT_TRUE(fs::is_directory(d / "a.json" / "occupied"));
  EXPECT_EQ(names(d), (std::vector<std::string>{"a.json", "b.csv"}));
}

TEST(FileGroup, WithoutCommitNothingChangesAndTemporariesGo) {
  const fs::path d = scratch("group_abandon");
  {
    ws::FileGroup g;
    g.add_text(d / "x.json", "never");
  }
  EXPECT_TRUE(names(d).empty());
}

TEST(OutputLock, RefusesEmptyDirectoryAndInputUnderAnyName) {
  const fs::path d = scratch("lock_checks");
  spit(d / "in.h5", "input");
  fs::create_hard_link(d / "in.h5", d / "alias.h5");
  EXPECT_THROW(ws::OutputLock("--out", ""), ws::InputError);
  EXPECT_THROW(ws::OutputLock("--out", d), ws::InputError);
  EXPECT_THROW(ws::OutputLock("--out", d / "in.h5", {d / "in.h5"}), ws::InputError);
  EXPECT_THROW(ws::OutputLock("--out", d / "." / "in.h5", {d / "in.h5"}), ws::InputError);
  EXPECT_THROW(ws::OutputLock("--out", d / "alias.h5", {d / "in.h5"}), ws::InputError) << "hard link";
  EXPECT_THROW(ws::OutputLock("--out", d / std::string(250, 'n'), {}), ws::InputError) << "name too long";
  EXPECT_EQ(slurp(d / "in.h5"), "input");
}

TEST(OutputLock, ASecondWriterIsRefusedWhileTheFirstHoldsTheLock) {
  const fs::path d = scratch("lock_two");
  {
    const ws::OutputLock first("--out", d / "run.h5");
    EXPECT_TRUE(fs::exists(d / "run.h5.lock"));
    EXPECT_THROW(ws::OutputLock("--out", d / "run.h5"), ws::InputError);
  }
  EXPECT_FALSE(fs::exists(d / "run.h5.lock")) << "released and removed";
  EXPECT_NO_THROW(ws::OutputLock("--out", d / "run.h5"));
}

TEST(OutputLock, RemovesTemporariesOfDeadWritersOnly) {
  const fs::path d = scratch("lock_stale");
  spit(d / "run.h5.partial-999999999", "");       // no such process
  spit(d / "run.h5.ckpt.partial-999999998", "");  // no such process
  const std::string alive = "run.h5.partial-" + std::to_string(::getppid());
  spit(d / alive, "");
  spit(d / "other.h5.partial-999999999", "");  // another output's
  fs::create_directories(d / "run.h5_vtu");
  spit(d / "run.h5_vtu" / "snap_0000001.vtu.partial-999999999", "");  // in a sidecar folder
  spit(d / "run.h5_vtu" / "snap_0000000.vtu", "");
  spit(d / "run.h5.xmf.partial-999999997", "");
  spit(d / "run.h5.pvd.partial-999999996", "");  // not a sidecar named here: stays
  const ws::OutputLock lock("--out", d / "run.h5", {}, {d / "run.h5.ckpt", d / "run.h5.xmf", d / "run.h5_vtu"});
  EXPECT_EQ(names(d), (std::vector<std::string>{"other.h5.partial-999999999", "run.h5.lock", alive,
                                                "run.h5.pvd.partial-999999996", "run.h5_vtu"}));
  EXPECT_EQ(names(d / "run.h5_vtu"), (std::vector<std::string>{"snap_0000000.vtu"}));
}

TEST(OutputLock, NoFileWrittenBesideTheOutputMayBeAnInput) {
  const fs::path d = scratch("lock_sidecar");
  spit(d / "R.h5.ckpt", "input");
  fs::create_directories(d / "R.h5_vtu");
  spit(d / "R.h5_vtu" / "p.h5", "input");
  fs::create_hard_link(d / "R.h5.ckpt", d / "hard");
  const std::vector<fs::path> sidecars{d / "R.h5.ckpt", d / "R.h5_vtu"};
  EXPECT_THROW(ws::OutputLock("--out", d / "R.h5", {d / "R.h5.ckpt"}, sidecars), ws::InputError);
  EXPECT_THROW(ws::OutputLock("--out", d / "R.h5", {d / "." / "hard"}, sidecars), ws::InputError);
  EXPECT_THROW(ws::OutputLock("--out", d / "R.h5", {d / "R.h5_vtu" / "p.h5"}, sidecars), ws::InputError);
  EXPECT_THROW(ws::OutputLock("--out", d / "R.h5", {d / "R.h5.lock"}), ws::InputError);
  EXPECT_NO_THROW(ws::OutputLock("--out", d / "S.h5", {d / "R.h5.ckpt", d / "R.h5_vtu" / "p.h5"},
                                 {d / "S.h5.ckpt", d / "S.h5_vtu"}));
  EXPECT_EQ(slurp(d / "R.h5.ckpt"), "input");
  EXPECT_THROW(ws::check_distinct_outputs({{"--out", d / "X.band.csv"}, {"--csv", d / "." / "X.band.csv"}}),
               ws::InputError);
  EXPECT_NO_THROW(ws::check_distinct_outputs({{"--out", d / "X.json"}, {"--csv", d / "X.band.csv"}}));
}

TEST(Checksum, EveryDatasetIsCheckedAndAFlippedBitIsRefused) {
  const fs::path d = scratch("checksum");
  const fs::path p = d / "data.h5";
  std::vector<double> v(1000);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = 0.5 * static_cast<double>(i);
  {
    ws::h5::Writer w(p);
    w.root().write("v", v, "m");
    w.commit();
  }
  haddr_t offset = 0;
  {
    const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t ds = H5Dopen2(f, "v", H5P_DEFAULT);
    const hid_t dcpl = H5Dget_create_plist(ds);
    unsigned flags = 0;
    EXPECT_GE(H5Pget_filter_by_id2(dcpl, H5Z_FILTER_FLETCHER32, &flags, nullptr, nullptr, 0, nullptr, nullptr), 0)
        << "the Fletcher32 filter is on the dataset";
    hsize_t origin[1] = {0};
    EXPECT_GE(H5Dget_chunk_info_by_coord(ds, origin, nullptr, &offset, nullptr), 0);
    H5Pclose(dcpl);
    H5Dclose(ds);
    H5Fclose(f);
  }
  EXPECT_EQ(ws::h5::Reader(p).root().read("v"), v) << "undamaged: read back exactly";
  {
    std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(offset + 800));
    char c = 0;
    f.read(&c, 1);
    c = static_cast<char>(c ^ 0x04);
    f.seekp(static_cast<std::streamoff>(offset + 800));
    f.write(&c, 1);
  }
  const ws::h5::Reader r(p);
  EXPECT_THROW(r.root().read("v"), ws::h5::CorruptFile) << "a flipped bit in the raw data is not read silently";
}

TEST(Writer, TheRenamedFileIsClosedEvenWhileTheCallerHoldsAGroup) {
  // A process killed between commit() and the destruction of its groups must not leave a
  // file marked "open for writing" (HDF5 1.10 format): another process must read it now.
  const fs::path p = scratch("closed") / "run.h5";
  ws::h5::Writer w(p);
  ws::h5::Group g = w.root().create_group("timeseries");
  g.write("t", std::vector<double>{0.0, 1.0}, "s");
  w.commit();  // g is still alive here
  const std::string cmd = "/usr/bin/python3 -c \"import h5py, sys; h5py.File(sys.argv[1], 'r')\" " + p.string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << "another process can open the committed file";
}

TEST(Checksum, Sha256OfTheStandardVectors) {  // FIPS 180-4 examples
  EXPECT_EQ(ws::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(ws::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(ws::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(ws::sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  const fs::path d = scratch("sha_file");
  spit(d / "f", std::string(100000, 'a'));
  EXPECT_EQ(ws::sha256_file(d / "f"), ws::sha256_hex(std::string(100000, 'a')));
  EXPECT_THROW(ws::sha256_file(d / "missing"), ws::InputError);
}

// Issue 32 item 9: the content checksum of the JSON documents the programs write.
TEST(JsonChecksum, KnownAnswerOverTheBytesWithoutTheChecksumLine) {
  // sha256 of "{\n  \"a\": 1,\n  \"b\": [\n    0.5,\n    \"x\"\n  ]\n}\n" (sha256sum; the same in
  // pipelines/json_checksum.py, checked by reliability_regressions 32.9)
  const std::string want =
      "{\n  \"checksum\": \"sha256:c072ba557fc68e54c0a9140b941a989d701b3fd9cd25c8888bbcb55cb0bf2760\",\n"
      "  \"a\": 1,\n  \"b\": [\n    0.5,\n    \"x\"\n  ]\n}\n";
  const nlohmann::json doc = {{"b", {0.5, "x"}}, {"a", 1}};
  EXPECT_EQ(ws::json_text(doc), want);
  nlohmann::json read_back = doc;  // a document read back carries a checksum member: made anew
  read_back["checksum"] = "sha256:0000";
  EXPECT_EQ(ws::json_text(read_back), want);
  EXPECT_EQ(ws::json_text(nlohmann::json{{"a", 1}, {"b", {0.5, "x"}}}), want) << "members in key order";
  EXPECT_THROW(ws::json_text(nlohmann::json::object()), std::logic_error);
  EXPECT_THROW(ws::json_text(nlohmann::json::array({1})), std::logic_error);
  EXPECT_THROW(ws::json_text(nlohmann::json{{"checksum", "x"}}), std::logic_error);
}

TEST(JsonChecksum, AnEditedOrUncheckedDocumentIsRefusedUnlessAccepted) {
  const fs::path d = scratch("json_checksum");
  const nlohmann::json doc = {{"mu", {{"value", 0.16}, {"stderr", 0.005}}}, {"schema", "s/1"}};
  ws::write_json_atomic(d / "good.json", doc);
  EXPECT_EQ(ws::read_json(d / "good.json"), doc) << "verified, returned without its checksum";
  const std::string text = slurp(d / "good.json");
  std::string digit = text;
  digit.replace(digit.find("0.16"), 4, "0.17");
  std::string hex = text;
  hex[40] = hex[40] == 'a' ? 'b' : 'a';
  std::string moved = text;  // the checksum member elsewhere: re-formatted
  const std::size_t line = moved.find('\n') + 1, end = moved.find('\n', line) + 1;
  const std::string checksum_line = moved.substr(line, end - line);
  moved.erase(line, end - line);
  moved.insert(moved.rfind('}'), ",\n" + checksum_line.substr(0, checksum_line.size() - 2) + "\n");
  std::string none = text;
  none.erase(line, end - line);
  for (const auto& [name, body, why] :
       {std::tuple{"digit", digit, "content changed since it was written"},
        std::tuple{"hex", hex, "content changed since it was written"},
        std::tuple{"crlf", std::string("{\r\n") + text.substr(2), "content changed since it was written"},
        std::tuple{"moved", moved, "not on the second line"}, std::tuple{"none", none, "no content checksum"}}) {
    const fs::path f = d / (std::string(name) + ".json");
    spit(f, body);
    ASSERT_TRUE(nlohmann::json::accept(body)) << name << " is still valid JSON";
    try {
      (void)ws::read_json(f);
      ADD_FAILURE() << name << ": read without complaint";
    } catch (const ws::InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(f.string()), std::string::npos) << what;
      EXPECT_NE(what.find(why), std::string::npos) << what;
      EXPECT_NE(what.find("--accept-edited-json"), std::string::npos) << what;
    }
    testing::internal::CaptureStderr();
    const nlohmann::json got = ws::read_json(f, {"wetshear-test", true});
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_FALSE(got.contains("checksum"));
    EXPECT_EQ(got["mu"]["value"].get<double>(), std::string(name) == "digit" ? 0.17 : 0.16);
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_TRUE(err.starts_with("wetshear-test: warning: " + f.string() + ": ")) << err;
    EXPECT_NE(err.find(why), std::string::npos) << err;
  }
  testing::internal::CaptureStderr();
  (void)ws::read_json(d / "good.json", {"wetshear-test", true});
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "") << "no warning for an intact document";
}
