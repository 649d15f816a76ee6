// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <cmath>

#include "common/config.hpp"
#include "common/error.hpp"

using namespace ws::config;

namespace {
Schema make_schema() {
  Schema s("test");
  s.real("contact.k", "N/m", "120", Range::positive(), "stiffness");
  s.real("contact.mu_p", "1", "0.01", Range::closed(0, 10), "friction");
  s.real("linear.kc", "N/m", "1.0", Range::positive(), "adhesive stiffness", {.allow_inf = true});
  s.real("linear.fmax", "N", "auto", Range::non_negative(), "max force", {.allow_auto = true});
  s.integer("run.seed", "1", Range::closed(0, 100), "seed");
  s.choice("contact.model", {"dry", "liquid", "linear"}, "liquid", "model");
  s.boolean("run.flag", "false", "a flag");
  return s;
}
}  // namespace

TEST(Config, DefaultsAreFilledIn) {
  const auto c = make_schema().defaults();
  EXPECT_DOUBLE_EQ(c.real("contact.k"), 120.0);
  EXPECT_EQ(c.integer("run.seed"), 1);
  EXPECT_EQ(c.str("contact.model"), "liquid");
  EXPECT_TRUE(c.is_auto("linear.fmax"));
  EXPECT_FALSE(c.boolean("run.flag"));
}

TEST(Config, FileValuesAndOverrides) {
  const auto c = make_schema().load_string("[contact]\nk = 150\nmodel = \"dry\"\n[linear]\nkc = inf\n", "a.toml",
                                           {"contact.mu_p=0.5", "run.seed=7"});
  EXPECT_DOUBLE_EQ(c.real("contact.k"), 150.0);
  EXPECT_EQ(c.value("contact.k").origin, "a.toml:2");
  EXPECT_DOUBLE_EQ(c.real("contact.mu_p"), 0.5);
  EXPECT_EQ(c.integer("run.seed"), 7);
  EXPECT_TRUE(std::isinf(c.real("linear.kc")));
  EXPECT_EQ(c.str("contact.model"), "dry");
}

TEST(Config, AllErrorsReportedTogetherWithLines) {
  // A misspelt key, a negative stiffness and a string where a number is expected.
  const std::string text = "[contact]\nmodle = \"dry\"\nk = -5\nmu_p = \"abc\"\n";
  try {
    make_schema().load_string(text, "bad.toml");
    FAIL() << "expected InputError";
  } catch (const ws::InputError& e) {
    ASSERT_EQ(e.messages().size(), 3u);
    EXPECT_NE(e.messages()[0].find("bad.toml:2: unknown key 'contact.modle'"), std::string::npos) << e.what();
    EXPECT_NE(e.messages()[0].find("did you mean 'contact.model'"), std::string::npos) << e.what();
    EXPECT_NE(e.messages()[1].find("bad.toml:3: contact.k = -5"), std::string::npos) << e.what();
    EXPECT_NE(e.messages()[1].find("(0, inf) N/m"), std::string::npos) << e.what();
    EXPECT_NE(e.messages()[2].find("bad.toml:4: contact.mu_p"), std::string::npos) << e.what();
    EXPECT_NE(e.messages()[2].find("expected a real number"), std::string::npos) << e.what();
  }
}

TEST(Config, InfinityOnlyWhereAllowed) {
  EXPECT_NO_THROW(make_schema().load_string("", "x", {"linear.kc=inf"}));
  EXPECT_THROW(make_schema().load_string("", "x", {"contact.k=inf"}), ws::InputError);
  EXPECT_THROW(make_schema().load_string("", "x", {"contact.k=nan"}), ws::InputError);
  EXPECT_THROW(make_schema().load_string("[contact]\nk = nan\n", "x"), ws::InputError);
}

TEST(Config, RangeBoundaries) {
  EXPECT_THROW(make_schema().load_string("", "x", {"contact.k=0"}), ws::InputError);  // open at 0
  EXPECT_NO_THROW(make_schema().load_string("", "x", {"contact.mu_p=0"}));         // closed at 0
  EXPECT_NO_THROW(make_schema().load_string("", "x", {"contact.mu_p=10"}));
  EXPECT_THROW(make_schema().load_string("", "x", {"contact.mu_p=10.0001"}), ws::InputError);
  EXPECT_THROW(make_schema().load_string("", "x", {"run.seed=1.5"}), ws::InputError);
  EXPECT_THROW(make_schema().load_string("", "x", {"contact.model=wet"}), ws::InputError);
  EXPECT_THROW(make_schema().load_string("", "x", {"nonsense"}), ws::InputError);
}

TEST(Config, SuggestionsAndEditDistance) {
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  const auto s = make_schema();
  EXPECT_EQ(s.suggest("contact.mu"), "contact.mu_p");
  EXPECT_EQ(s.suggest("kc"), "linear.kc");  // right leaf, wrong table
  EXPECT_EQ(s.suggest("totally.unrelated.thing"), "");
}

TEST(Config, HelpAndMarkdownListEveryKeyWithUnitAndRange) {
  const auto s = make_schema();
  const std::string h = s.help();
  const std::string m = s.markdown();
  for (const auto& k : s.keys()) {
    EXPECT_NE(h.find(k.name), std::string::npos);
    EXPECT_NE(m.find("`" + k.name + "`"), std::string::npos);
  }
  EXPECT_NE(h.find("[N/m] default 120 range (0, inf)"), std::string::npos) << h;
}

TEST(Config, BadDefaultInSchemaIsAProgrammingError) {
  Schema s("t");
  EXPECT_THROW(s.real("a.b", "m", "-1", Range::positive(), "x"), std::logic_error);
}
