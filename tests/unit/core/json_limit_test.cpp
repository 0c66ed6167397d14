#include <gtest/gtest.h>

#include "mvtf/core/error.hpp"
#include "mvtf/core/json_limit.hpp"

using namespace mvtf;
using nlohmann::json;

namespace {
std::string nested(int depth, char open, char close) {
  std::string s;
  for (int i = 0; i < depth; ++i) s += open == '{' ? "{\"a\":" : std::string(1, open);
  s += "1";
  for (int i = 0; i < depth; ++i) s += close;
  return s;
}
}  // namespace

TEST(JsonLimit, SixtyFourLevelsParseSixtyFiveAreAFormatErrorNamingTheFile) {
  for (const auto& [open, close] : {std::pair{'[', ']'}, std::pair{'{', '}'}}) {
    const json ok = json::parse(nested(kMaxJsonDepth, open, close), json_depth_limit("f.json", "body"));
    EXPECT_EQ(ok.dump().size(), nested(kMaxJsonDepth, open, close).size());
    try {
      const json j = json::parse(nested(kMaxJsonDepth + 1, open, close), json_depth_limit("f.json", "body"));
      FAIL() << j.size();
    } catch (const FormatError& e) {
      EXPECT_EQ(e.file(), "f.json");
      EXPECT_EQ(e.field(), "body");
      EXPECT_NE(e.message().find("deeper than 64"), std::string::npos) << e.message();
    }
  }
}

// The studio's crash: 100 000 brackets; refused while parsing, before anything recurses.
TEST(JsonLimit, HundredThousandLevels_RefusedWithoutRecursion) {
  const std::string body = "{\"name\":\"d\",\"view\":" + std::string(100000, '[') + std::string(100000, ']') + "}";
  EXPECT_THROW(json j = json::parse(body, json_depth_limit("", "body"), false), FormatError);
}
