// JsonWriter (json_writer.h): RFC 8259 JSON by the strict parser of
// strict_json.h — escaping, booleans, exact integers, round-tripping doubles,
// null for non-finite numbers — and read back by cv::FileStorage, which
// formation_sweep reads the metrics JSON with. Then the strict parser itself
// on what it must refuse, so that its acceptance means something.
#include "omniform/report/json_writer.h"

#include <gtest/gtest.h>
#include <opencv2/core/persistence.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>

#include "report/strict_json.h"
#include "report_test_util.h"

namespace omniform::report {
namespace {

using testing::JsonValue;
using testing::ParseStrictJson;

JsonValue Parse(const std::string& text) {
  JsonValue value;
  std::string error;
  EXPECT_TRUE(ParseStrictJson(text, &value, &error)) << error << "\n" << text;
  return value;
}

bool Refused(const std::string& text) {
  JsonValue value;
  std::string error;
  const bool parsed = ParseStrictJson(text, &value, &error);
  EXPECT_FALSE(error.empty() && !parsed);
  return !parsed;
}

TEST(JsonWriter, EscapesEveryStringSoThatAStrictParserReadsItBack) {
  std::string every_control;
  for (int c = 1; c < 0x20; ++c) every_control += static_cast<char>(c);
  const std::string text = "the simulator's \"pool\" \\ / " + every_control + " \x7f \xcf\x88 (psi)";
  JsonWriter json;
  json.BeginObject().Member("unit", text).Member(text, 1).EndObject();
  const JsonValue value = Parse(json.Text());
  ASSERT_EQ(value.members.size(), 2u);
  EXPECT_EQ(value.Find("unit")->text, text);
  EXPECT_EQ(value.members[1].first, text);  // keys are escaped too
  EXPECT_EQ(json.Text().find("\\'"), std::string::npos);
  EXPECT_NE(json.Text().find("\\u0001"), std::string::npos);
  EXPECT_NE(json.Text().find("\\n"), std::string::npos);
}

TEST(JsonWriter, ReplacesBytesThatAreNotUtf8) {
  // A lone continuation byte, a truncated sequence, an overlong '/', a surrogate.
  const std::string bad = "a\x80 b\xcf c\xc0\xaf d\xed\xa0\x80 e";
  const JsonValue value = Parse(JsonString(bad));
  EXPECT_EQ(value.text.substr(0, 5), "a\xef\xbf\xbd ");
  EXPECT_EQ(value.text.back(), 'e');
  EXPECT_EQ(value.text.find('\x80'), std::string::npos);
}

TEST(JsonWriter, BooleansIntegersAndNumbers) {
  JsonWriter json;
  json.BeginObject()
      .Member("yes", true)
      .Member("no", false)
      .Member("int64_max", std::numeric_limits<int64_t>::max())
      .Member("int64_min", std::numeric_limits<int64_t>::min())
      .Member("uint64_max", std::numeric_limits<uint64_t>::max())
      .Member("tenth", 0.1)
      .Member("tiny", 1e-300)
      .Member("huge", -1.5e300)
      .Member("whole", 5.0)
      .Member("minus_zero", -0.0)
      .Member("nan", std::nan(""))
      .Member("inf", std::numeric_limits<double>::infinity())
      .Member("minus_inf", -std::numeric_limits<double>::infinity())
      .EndObject();
  const JsonValue value = Parse(json.Text());
  EXPECT_EQ(value.Find("yes")->type, JsonValue::Type::kBool);
  EXPECT_TRUE(value.Find("yes")->boolean);
  EXPECT_FALSE(value.Find("no")->boolean);
  EXPECT_EQ(value.Find("int64_max")->number_text, "9223372036854775807");
  EXPECT_EQ(value.Find("int64_min")->number_text, "-9223372036854775808");
  EXPECT_EQ(value.Find("uint64_max")->number_text, "18446744073709551615");
  EXPECT_EQ(value.Find("tenth")->number, 0.1);  // the shortest form reads back to the same double
  EXPECT_EQ(value.Find("tenth")->number_text, "0.1");
  EXPECT_EQ(value.Find("tiny")->number, 1e-300);
  EXPECT_EQ(value.Find("huge")->number, -1.5e300);
  EXPECT_FALSE(value.Find("whole")->IsInteger());  // a real stays a real
  EXPECT_EQ(value.Find("whole")->number, 5.0);
  EXPECT_TRUE(std::signbit(value.Find("minus_zero")->number));
  for (const char* key : {"nan", "inf", "minus_inf"}) {
    EXPECT_EQ(value.Find(key)->type, JsonValue::Type::kNull) << key;
  }
}

TEST(JsonWriter, NestedAndEmptyContainersAndOpenCvReadsItBack) {
  JsonWriter json;
  json.BeginObject().Member("scenario", "paper\tswitching\n").Key("robots").BeginArray();
  for (int id = 1; id <= 2; ++id) json.BeginObject().Member("id", id).Member("error_pct", 0.25 * id).EndObject();
  json.EndArray().Key("none").BeginArray().EndArray().Key("empty").BeginObject().EndObject();
  json.Member("success", true).Member("fault_recovered", false).EndObject();
  ASSERT_TRUE(json.Complete());
  const JsonValue value = Parse(json.Text());
  ASSERT_EQ(value.Find("robots")->items.size(), 2u);
  EXPECT_EQ(value.Find("robots")->items[1].Find("id")->number_text, "2");
  EXPECT_TRUE(value.Find("none")->items.empty());
  EXPECT_TRUE(value.Find("empty")->members.empty());

  const std::string path = testing::TempPath("writer.json");
  ASSERT_TRUE(WriteJsonFile(json, path));
  cv::FileStorage fs(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(static_cast<std::string>(fs["scenario"]), "paper\tswitching\n");
  ASSERT_EQ(fs["robots"].size(), 2u);
  EXPECT_TRUE(fs["robots"][1]["id"].isInt());
  EXPECT_EQ(static_cast<int>(fs["robots"][1]["id"]), 2);
  EXPECT_TRUE(fs["robots"][1]["error_pct"].isReal());
  EXPECT_DOUBLE_EQ(static_cast<double>(fs["robots"][1]["error_pct"]), 0.5);
  EXPECT_EQ(static_cast<int>(fs["success"]), 1);  // OpenCV reads a boolean as 1 / 0
  EXPECT_EQ(static_cast<int>(fs["fault_recovered"]), 0);
  fs.release();
  std::filesystem::remove(path);
  EXPECT_FALSE(WriteJsonFile(json, testing::TempPath("missing_dir") + "/sub/writer.json"));
}

TEST(JsonWriter, ATopLevelScalarIsADocument) {
  JsonWriter json;
  EXPECT_FALSE(json.Complete());
  json.Value(3);
  EXPECT_TRUE(json.Complete());
  EXPECT_EQ(json.Text(), "3");
}

TEST(JsonWriterDeathTest, MisuseAbortsWithAMessage) {
  EXPECT_DEATH(JsonWriter().Key("x"), "a key outside an object");
  EXPECT_DEATH(JsonWriter().BeginObject().Value(1), "an integer without its key");
  EXPECT_DEATH(JsonWriter().BeginArray().EndObject(), "EndObject outside an object");
  EXPECT_DEATH(JsonWriter().BeginObject().Text(), "unfinished document");
  EXPECT_DEATH(JsonWriter().Value(1).Value(2), "after the document's end");
}

TEST(StrictJson, AcceptsWhatRfc8259Allows) {
  const JsonValue value =
      Parse(" {\"a\": [1, -0, 0.5, -1.25e-3, 2E+8, true, false, null], \"b\": \"\\u00e9\\ud83d\\ude00\\/\"} \n");
  EXPECT_EQ(value.Find("a")->items.size(), 8u);
  EXPECT_EQ(value.Find("b")->text, "\xc3\xa9\xf0\x9f\x98\x80/");
}

TEST(StrictJson, RefusesWhatRfc8259DoesNot) {
  EXPECT_TRUE(Refused("{\"unit\": \"simulator\\'s\"}"));  // cv::FileStorage's escape of an apostrophe
  EXPECT_TRUE(Refused("{\"x\": .Nan}"));
  EXPECT_TRUE(Refused("{\"x\": .Inf}"));
  EXPECT_TRUE(Refused("{\"x\": NaN}"));
  EXPECT_TRUE(Refused("{\"x\": \"a\x01\"}"));  // a raw control character
  EXPECT_TRUE(Refused("{\"x\": \"a\nb\"}"));
  EXPECT_TRUE(Refused("[1, 2,]"));
  EXPECT_TRUE(Refused("{\"x\": 1,}"));
  EXPECT_TRUE(Refused("[01]"));
  EXPECT_TRUE(Refused("[+1]"));
  EXPECT_TRUE(Refused("[1.]"));
  EXPECT_TRUE(Refused("[.5]"));
  EXPECT_TRUE(Refused("[0x10]"));
  EXPECT_TRUE(Refused("[True]"));
  EXPECT_TRUE(Refused("{\"x\": 1, \"x\": 2}"));
  EXPECT_TRUE(Refused("[\"\\ud800\"]"));  // a lone surrogate
  EXPECT_TRUE(Refused("[\"\xff\"]"));     // not UTF-8
  EXPECT_TRUE(Refused("[\"\xc0\xaf\"]"));  // overlong
  EXPECT_TRUE(Refused("{} {}"));
  EXPECT_TRUE(Refused("{'x': 1}"));
  EXPECT_TRUE(Refused(""));
  EXPECT_TRUE(Refused("[\"unterminated]"));
}

}  // namespace
}  // namespace omniform::report
