#include "leapcast/params.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "leapcast/volume.hpp"

namespace leapcast {
namespace {

std::vector<ParamSpec> specs() {
  return {int_param("lanes", 1, 1, 8, "rays in flight"),
          number_param("alpha", 1.0, 0.0, 1.0, "threshold", true),
          switch_param("fast", true, "go fast"),
          choice_param("mode", {"a", "b", "on", "off"}, "which"), text_param("path", "", "a file")};
}

std::string error_of(const std::map<std::string, std::string>& values, const std::string& name) {
  try {
    const ParamDict d("demo", specs(), values);
    if (name == "lanes") d.get_int(name);
    if (name == "alpha") d.get_number(name);
    if (name == "fast") d.get_switch(name);
    if (name == "mode") d.get_choice(name);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ParamDict, DefaultsAndGivenValues) {
  const ParamDict none("demo", specs(), {});
  EXPECT_EQ(none.get_int("lanes"), 1);
  EXPECT_EQ(none.get_number("alpha"), 1.0);
  EXPECT_TRUE(none.get_switch("fast"));
  EXPECT_EQ(none.get_choice("mode"), "a");
  EXPECT_FALSE(none.has("path"));
  const ParamDict some("demo", specs(), {{"lanes", "8"}, {"alpha", "0.25"}, {"path", "x.vcd"}});
  EXPECT_EQ(some.get_int("lanes"), 8);
  EXPECT_EQ(some.get_number("alpha"), 0.25);
  EXPECT_EQ(some.get_text("path"), "x.vcd");
}

TEST(ParamDict, SwitchesTakeTheSameSpellingsEverywhere) {
  for (const char* on : {"on", "1", "true"}) {
    EXPECT_TRUE(ParamDict("demo", specs(), {{"fast", on}}).get_switch("fast")) << on;
  }
  for (const char* off : {"off", "0", "false"}) {
    EXPECT_FALSE(ParamDict("demo", specs(), {{"fast", off}}).get_switch("fast")) << off;
  }
  // A choice with on and off takes the switch spellings for them.
  EXPECT_EQ(ParamDict("demo", specs(), {{"mode", "1"}}).get_choice("mode"), "on");
  EXPECT_EQ(ParamDict("demo", specs(), {{"mode", "false"}}).get_choice("mode"), "off");
  // The rule itself, for callers outside a dictionary (the sweep's switch axes): exact words only.
  EXPECT_EQ(parse_switch("true"), true);
  EXPECT_EQ(parse_switch("0"), false);
  for (const char* bad : {"", "On", "yes", " on", "01", "2"}) {
    EXPECT_EQ(parse_switch(bad), std::nullopt) << bad;
  }
}

TEST(ParamDict, OneErrorFormatNamingBackendParameterAndValidValues) {
  EXPECT_EQ(error_of({{"lane", "2"}}, ""),
            "demo: unknown parameter 'lane' (valid: lanes, alpha, fast, mode, path)");
  EXPECT_EQ(error_of({{"lanes", "9"}}, "lanes"),
            "demo: lanes must be an integer in [1, 8], got '9'");
  EXPECT_EQ(error_of({{"lanes", "2x"}}, "lanes"),
            "demo: lanes must be an integer in [1, 8], got '2x'");
  EXPECT_EQ(error_of({{"alpha", "0"}}, "alpha"), "demo: alpha must be a number in (0, 1], got '0'");
  EXPECT_EQ(error_of({{"alpha", "nan"}}, "alpha"),
            "demo: alpha must be a number in (0, 1], got 'nan'");
  EXPECT_EQ(error_of({{"fast", "maybe"}}, "fast"),
            "demo: fast must be on or off (or 1/0, true/false), got 'maybe'");
  EXPECT_EQ(error_of({{"mode", "c"}}, "mode"), "demo: mode must be a, b, on, or off, got 'c'");
}

TEST(ParamDict, ReportsAGivenParameterNothingRead) {
  const ParamDict d("demo", specs(), {{"lanes", "2"}, {"fast", "off"}});
  d.get_int("lanes");
  EXPECT_THROW(d.report_unused(), std::logic_error);
  d.get_switch("fast");
  EXPECT_NO_THROW(d.report_unused());
}

TEST(ParamDict, MarkdownListsEveryDeclaration) {
  const std::string md = params_markdown(specs());
  for (const char* n : {"`lanes`", "`alpha`", "`fast`", "`mode`", "`path`"}) {
    EXPECT_NE(md.find(n), std::string::npos) << n;
  }
  EXPECT_NE(md.find("an integer in [1, 8]"), std::string::npos) << md;
}

}  // namespace
}  // namespace leapcast
