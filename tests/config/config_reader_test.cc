#include "omniform/config/config_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "config/config_test_util.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

namespace omniform::config {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using ::testing::Not;

using testing::ErrorOf;
using testing::kPi;

ConfigReader Parse(const std::string& body) {
  return ConfigReader::FromString("%YAML:1.0\n" + body, "t.yaml");
}

// A file of the test's own in a fresh temporary directory.
std::string WriteTempFile(const std::string& name, const std::string& text) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("omniform_config_reader_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

TEST(ConfigReader, ReadsTypedValuesAndAppliesDefaults) {
  const ConfigReader reader = Parse(
      "a: 1.5\nb: 3\nc: true\nd: hello\ne: [1, 2.5, 3]\nm: {x: 2}\n"
      "s:\n  - {k: 1}\n  - {k: 2}\n");
  const ConfigNode root = reader.Root();
  EXPECT_DOUBLE_EQ(root.Double("a", 0.0), 1.5);
  EXPECT_EQ(root.Int("b", 0), 3);
  EXPECT_TRUE(root.Bool("c", false));
  EXPECT_EQ(root.String("d", ""), "hello");
  const std::array<double, 3> e = root.Array<3>("e", {0, 0, 0});
  EXPECT_DOUBLE_EQ(e[1], 2.5);
  EXPECT_DOUBLE_EQ(root.Map("m").Double("x", 0.0), 2.0);
  const std::vector<ConfigNode> s = root.Sequence("s");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].Int("k", 0), 1);
  EXPECT_EQ(s[1].Int("k", 0), 2);
  EXPECT_EQ(s[1].path(), "s[1]");
  // Absent keys and absent maps give the defaults.
  EXPECT_DOUBLE_EQ(root.Double("absent", 7.0), 7.0);
  EXPECT_DOUBLE_EQ(root.Map("absent_map").Double("x", 4.0), 4.0);
  EXPECT_TRUE(root.Sequence("absent_seq").empty());
  EXPECT_NO_THROW(reader.CheckNoUnknownKeys());
}

TEST(ConfigReader, DropsATrailingCommentAfterAPlainString) {
  // OpenCV returns "triangle   # note" for the block-style value.
  const ConfigNode root = Parse("initial: triangle   # note\nflag: true # yes\n").Root();
  EXPECT_EQ(root.String("initial", ""), "triangle");
  EXPECT_TRUE(root.Bool("flag", false));
}

TEST(ConfigReader, AcceptsAnIntegerWhereANumberIsExpected) {
  EXPECT_DOUBLE_EQ(Parse("k1: 2\n").Root().Double("k1", 0.0, Range::Positive()), 2.0);
}

TEST(ConfigReader, ConvertsDegreesToRadians) {
  EXPECT_NEAR(Parse("psi_deg: 180\n").Root().Angle("psi_deg", 0.0), kPi, 1e-12);
  EXPECT_NEAR(Parse("x: 1\n").Root().Angle("psi_deg", 0.25), 0.25, 1e-12);
}

TEST(ConfigReader, AcceptsBooleansAsWordsAndZeroOne) {
  const ConfigNode root = Parse("a: false\nb: 1\nc: True\nd: 0\n").Root();
  EXPECT_FALSE(root.Bool("a", true));
  EXPECT_TRUE(root.Bool("b", false));
  EXPECT_TRUE(root.Bool("c", false));
  EXPECT_FALSE(root.Bool("d", true));
  EXPECT_THAT(ErrorOf([] { Parse("flag: yes\n").Root().Bool("flag", false); }),
              HasSubstr("t.yaml: flag: expected true, false, 1 or 0, got the string \"yes\""));
  EXPECT_THAT(ErrorOf([] { Parse("flag: 2\n").Root().Bool("flag", false); }),
              HasSubstr("flag: expected true, false, 1 or 0, got 2"));
}

TEST(ConfigReader, RejectsAStringWhereANumberIsExpected) {
  EXPECT_EQ(ErrorOf([] { Parse("gains: {k1: \"1\"}\n").Root().Map("gains").Double("k1", 1.0, Range::Positive()); }),
            "t.yaml: gains.k1: expected a number > 0, got the string \"1\"");
}

TEST(ConfigReader, RejectsARealWhereAnIntegerIsExpected) {
  EXPECT_THAT(ErrorOf([] { Parse("seed: 1.5\n").Root().Int("seed", 0, Range::NonNegative()); }),
              HasSubstr("t.yaml: seed: expected an integer >= 0, got 1.5"));
}

TEST(ConfigReader, RejectsAMapWhereANumberIsExpected) {
  EXPECT_THAT(ErrorOf([] { Parse("k1: {a: 1}\n").Root().Double("k1", 0.0); }),
              HasSubstr("t.yaml: k1: expected a number, got a map"));
}

TEST(ConfigReader, RejectsAnOutOfRangeValue) {
  EXPECT_EQ(ErrorOf([] { Parse("gains: {k1: -1}\n").Root().Map("gains").Double("k1", 1.0, Range::Positive()); }),
            "t.yaml: gains.k1: expected a number > 0, got -1");
  EXPECT_THAT(ErrorOf([] { Parse("f: 1.5\n").Root().Double("f", 0.0, Range::Fraction()); }),
              HasSubstr("f: expected a number in [0, 1], got 1.5"));
  EXPECT_THAT(ErrorOf([] { Parse("f: .nan\n").Root().Double("f", 0.0); }),
              HasSubstr("f: expected a number, got"));
}

TEST(ConfigReader, RejectsAValueOutsideTheAllowedSet) {
  const EnumNames<int> names = {{"lockstep", 0}, {"realtime", 1}, {"fast", 2}};
  EXPECT_EQ(Parse("run: {time_mode: realtime}\n").Root().Map("run").Enum("time_mode", 0, names), 1);
  EXPECT_EQ(ErrorOf([&] { Parse("run: {time_mode: stepwise}\n").Root().Map("run").Enum("time_mode", 0, names); }),
            "t.yaml: run.time_mode: expected one of lockstep|realtime|fast, got \"stepwise\"");
  EXPECT_THAT(ErrorOf([] { Parse("c: blue\n").Root().String("c", "", {"red", "green"}); }),
              HasSubstr("c: expected one of red|green, got \"blue\""));
}

TEST(ConfigReader, ChecksArrayLengthAndElements) {
  EXPECT_THAT(ErrorOf([] { Parse("distortion: [0, 0, 0]\n").Root().Array<4>("distortion", {}); }),
              HasSubstr("distortion: expected a sequence of 4 numbers, got 3 elements"));
  EXPECT_THAT(ErrorOf([] { Parse("distortion: [0, 0, x, 0]\n").Root().Array<4>("distortion", {}); }),
              HasSubstr("t.yaml: distortion[2]: expected a number, got the string \"x\""));
  EXPECT_THAT(ErrorOf([] { Parse("u: [0, 300]\n").Root().IntArray<2>("u", {}, Range::Closed(0, 255)); }),
              HasSubstr("u[1]: expected an integer in [0, 255], got 300"));
  EXPECT_THAT(ErrorOf([] { Parse("distortion: 0\n").Root().Array<4>("distortion", {}); }),
              HasSubstr("distortion: expected a sequence of 4 numbers, got 0"));
}

TEST(ConfigReader, RejectsAMapWhereASequenceIsExpected) {
  EXPECT_THAT(ErrorOf([] { Parse("robots: {id: 1}\n").Root().Sequence("robots"); }),
              HasSubstr("t.yaml: robots: expected a sequence of maps, got a map"));
  EXPECT_THAT(ErrorOf([] { Parse("robots: [1, 2]\n").Root().Sequence("robots"); }),
              HasSubstr("t.yaml: robots[0]: expected a map, got 1"));
  EXPECT_THAT(ErrorOf([] { Parse("gains: [1, 2]\n").Root().Map("gains"); }),
              HasSubstr("t.yaml: gains: expected a map, got a sequence"));
}

TEST(ConfigReader, ReportsAMissingRequiredKey) {
  EXPECT_EQ(ErrorOf([] { Parse("robots:\n  - {color: red}\n").Root().Sequence("robots")[0].RequiredInt("id", Range::AtLeast(1)); }),
            "t.yaml: robots[0].id: required key is missing (expected an integer >= 1)");
  EXPECT_THAT(ErrorOf([] { Parse("a: 1\n").Root().RequiredSequence("robots"); }),
              HasSubstr("robots: required key is missing (expected a sequence of at least 1 maps)"));
}

TEST(ConfigReader, ReportsAnUnknownKeyWithItsPathAndAHint) {
  const ConfigReader reader = Parse("gains: {k1: 1, kk2: 2}\n");
  const ConfigNode gains = reader.Root().Map("gains");
  gains.Double("k1", 1.0);
  gains.Double("k2", 1.0);
  const std::string message = ErrorOf([&] { reader.CheckNoUnknownKeys(); });
  EXPECT_THAT(message, HasSubstr("t.yaml: gains.kk2: unknown key"));
  EXPECT_THAT(message, HasSubstr("did you mean k2?"));
  EXPECT_THAT(message, HasSubstr("known keys here: k1, k2"));
}

TEST(ConfigReader, ReportsAnUnknownKeyInsideASequence) {
  const ConfigReader reader = Parse("robots:\n  - {id: 1}\n  - {id: 2, camera: {xii: 1}}\n");
  for (const ConfigNode& robot : reader.Root().Sequence("robots")) {
    robot.Int("id", 0);
    robot.Map("camera").Double("xi", 1.0);
  }
  EXPECT_THAT(ErrorOf([&] { reader.CheckNoUnknownKeys(); }),
              HasSubstr("t.yaml: robots[1].camera.xii: unknown key (did you mean xi?)"));
}

TEST(ConfigReader, ReportsAnUnknownTopLevelSection) {
  const ConfigReader reader = Parse("gains: {k1: 1}\nobstacels: []\n");
  reader.Root().Map("gains").Double("k1", 1.0);
  reader.Root().Sequence("obstacles");
  EXPECT_THAT(ErrorOf([&] { reader.CheckNoUnknownKeys(); }),
              HasSubstr("t.yaml: obstacels: unknown key (did you mean obstacles?)"));
}

TEST(ConfigReader, ReportsADuplicateKey) {
  EXPECT_THAT(ErrorOf([] { Parse("gains:\n  k1: 1\n  k1: 2\n"); }),
              HasSubstr("t.yaml: gains.k1: duplicate key"));
}

TEST(ConfigReader, ReportsAMissingFile) {
  const std::string path = "/nonexistent/omniform/none.yaml";
  EXPECT_EQ(ErrorOf([&] { ConfigReader::FromFile(path); }),
            path + ": cannot read the configuration: no such file");
}

TEST(ConfigReader, ReportsASyntaxErrorWithFileAndLine) {
  const std::string path = WriteTempFile("bad_indent.yaml", "%YAML:1.0\ngains:\n  k1: 1\n   k2: 2\n");
  const std::string message = ErrorOf([&] { ConfigReader::FromFile(path); });
  EXPECT_THAT(message, HasSubstr(path + ": line 4: YAML syntax error"));
  EXPECT_THAT(message, Not(HasSubstr("\n")));
  EXPECT_THAT(ErrorOf([] { Parse("a: [1, 2\nb: 3\n"); }), MatchesRegex("t\\.yaml: line [0-9]+: YAML syntax error: .*"));
}

TEST(ConfigReader, ReportsAMissingYamlHeader) {
  EXPECT_THAT(ErrorOf([] { ConfigReader::FromString("gains: {k1: 1}\n", "h.yaml"); }),
              HasSubstr("h.yaml: line 1: expected the first line to be %YAML:1.0"));
}

TEST(ConfigReader, ReportsATopLevelThatIsNotAMap) {
  EXPECT_THAT(ErrorOf([] { Parse("- 1\n- 2\n"); }),
              HasSubstr("t.yaml: expected a map of keys at the top level, got a sequence"));
  EXPECT_THAT(ErrorOf([] { Parse(""); }), HasSubstr("got an empty document"));
}

TEST(ConfigReader, ErrorsMapToExitCodeTwo) {
  const ConfigError error("f.yaml", "gains.k1", "expected a number > 0, got -1");
  EXPECT_EQ(ExitCodeFor(error), 2);
  EXPECT_EQ(error.file(), "f.yaml");
  EXPECT_EQ(error.key_path(), "gains.k1");
  EXPECT_STREQ(ConfigError("f.yaml", "", "no such\nfile").what(), "f.yaml: no such file");
}

}  // namespace
}  // namespace omniform::config
