// SPDX-License-Identifier: GPL-3.0-or-later
// The generated configuration reference in docs/ must match the schema table.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/scene_schema.hpp"

namespace {
/// Output (stdout, plus stderr if the command redirects it) and exit status of a command.
std::pair<std::string, int> capture(const std::string& cmd) {
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return {"", -1};
  std::string out;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  return {out, ::pclose(pipe)};
}
}  // namespace

TEST(SchemaDoc, ConfigReferenceIsUpToDate) {
  const auto [generated, status] = capture(std::string(WS_BINARY_DIR) + "/bin/wetshear-dem schema --markdown");
  ASSERT_EQ(status, 0);
  std::ifstream in(std::string(WS_SOURCE_DIR) + "/docs/config-reference.md");
  std::stringstream committed;
  committed << in.rdbuf();
  EXPECT_EQ(committed.str(), generated) << "docs/config-reference.md is stale: run `make docs`";
  for (const auto& k : ws::scene_schema().keys()) EXPECT_NE(generated.find("`" + k.name + "`"), std::string::npos);
}

TEST(SchemaDoc, RunHelpListsEveryKeyWithUnitDefaultAndRange) {
  const auto [help, status] = capture(std::string(WS_BINARY_DIR) + "/bin/wetshear-dem run --help");
  EXPECT_EQ(status, 0);
  for (const auto& k : ws::scene_schema().keys()) EXPECT_NE(help.find(k.name), std::string::npos) << k.name;
  EXPECT_NE(help.find("[N/m] default 120 range (0, 1e+09]"), std::string::npos) << help;
}

TEST(SchemaDoc, ContactOptionsAreCheckedLikeTheirSceneKeys) {
  // `wetshear-dem contact`: each option that stands for a scene key gets that key's range (or
  // choices), all problems at once, exit 2.
  const std::string cmd = std::string(WS_BINARY_DIR) +
                          "/bin/wetshear-dem contact --diameter -1 --vb-nl -2 --gamma 11 --theta-deg 95 "
                          "--kc 0 --k 0 --gamma0 -1 --model linear --fmax -1 2>&1";
  const auto [msg, status] = capture(cmd);
  EXPECT_EQ(WEXITSTATUS(status), 2) << msg;
  for (const char* expected :
       {"--diameter -1: allowed [1e-06, 1] m (as particles.d_mean)", "--vb-nl -2: allowed [0, 100000] nl (as liquid.vb_nl)",
        "--gamma 11: allowed [0, 10] N/m (as liquid.gamma)", "--theta-deg 95: allowed [0, 90) deg (as liquid.theta_deg)",
        "--kc 0: allowed (0, inf) N/m (as linear.kc)", "--k 0: allowed (0, 1e+09] N/m (as contact.k)",
        "--gamma0 -1: allowed [0, 1000] kg/s (as contact.gamma0)", "--fmax -1: allowed [0, inf) N (as linear.fmax)"})
    EXPECT_NE(msg.find(expected), std::string::npos) << expected << "\n" << msg;
  const auto [wet, wet_status] = capture(std::string(WS_BINARY_DIR) + "/bin/wetshear-dem contact --model wet 2>&1");
  EXPECT_EQ(WEXITSTATUS(wet_status), 2) << wet;
  EXPECT_NE(wet.find("--model wet: expected one of dry, liquid, linear (as contact.model)"), std::string::npos) << wet;
}

TEST(SchemaDoc, BadSceneFileGivesAllErrorsExitCode2AndNoOutput) {
  const std::string dir = ::testing::TempDir();
  const std::string scene = dir + "/bad_scene.toml", out = dir + "/bad_run.h5";
  {
    std::ofstream f(scene);
    f << "[contact]\nmodle = \"dry\"\nk = -5\n[particles]\ndensity = \"heavy\"\n";
  }
  std::remove(out.c_str());
  const std::string cmd = std::string(WS_BINARY_DIR) + "/bin/wetshear-dem run --quiet --config " + scene +
                          " --out " + out + " 2>&1";
  const auto [msg, status] = capture(cmd);
  EXPECT_EQ(WEXITSTATUS(status), 2) << msg;
  EXPECT_NE(msg.find("3 errors"), std::string::npos) << msg;
  EXPECT_NE(msg.find("bad_scene.toml:2: unknown key 'contact.modle' (did you mean 'contact.model'?)"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("bad_scene.toml:3: contact.k = -5: out of range, allowed (0, 1e+09] N/m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("bad_scene.toml:5: particles.density = \"heavy\": expected a real number in kg/m^3"),
            std::string::npos)
      << msg;
  EXPECT_FALSE(std::ifstream(out).good()) << "no output file";
}

TEST(SchemaDoc, BenchPrintsItsRatesOnTheLastLine) {
  // `wetshear-dem bench` (issue 8) on the tiny preset: the line scripts parse comes last.
  const std::string bin = std::string(WS_BINARY_DIR) + "/bin/wetshear-dem bench --preset tiny --steps 40 --warmup 10 ";
  const auto [out, status] = capture(bin + "--model liquid --threads 2 --fast 2>&1");
  ASSERT_EQ(status, 0) << out;
  const std::string last = out.substr(out.rfind('\n', out.size() - 2) + 1);
  double ps = 0, cu = 0, ppp = 0;
  ASSERT_EQ(std::sscanf(last.c_str(), "particle_steps_per_s=%lf contact_updates_per_s=%lf pairs_per_particle=%lf", &ps,
                        &cu, &ppp),
            3)
      << last;
  EXPECT_GT(ps, 0.0);
  EXPECT_NEAR(cu / ps, ppp, 1e-3 * ppp) << "contact updates are pairs times particle steps over particles";
  EXPECT_GT(ppp, 2.0) << "a settled bed has several pairs per particle";
  EXPECT_LT(ppp, 20.0);
  EXPECT_NE(out.find("mode=fast model=liquid threads=2"), std::string::npos) << out;
  const auto [bad, bad_status] = capture(bin + "--model wet 2>&1");
  EXPECT_EQ(WEXITSTATUS(bad_status), 2) << bad;
  EXPECT_NE(bad.find("contact.model"), std::string::npos) << bad;
}
