// The repository stands on its own (docs/DESIGN.md, first section): the
// design is docs/DESIGN.md, and nothing a reader gets with the sources
// points outside them — no link to a sibling folder of the checkout, no
// citation of an issue tracker's number, which a reader cannot open. Code
// comments cite the paper's equations and docs/DESIGN.md instead.
#include <gtest/gtest.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace omniform::testing {
namespace {

namespace fs = std::filesystem;

const fs::path kSource = fs::path(OMNIFORM_SOURCE_DIR);
// What a reader gets: the code, its tests, the configs and the front page.
const std::vector<std::string> kChecked = {"include", "src", "tools", "tests", "configs", "README.md"};

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The tracked files under kChecked (git ls-files); without git (a source
// tarball), every regular file there.
std::vector<fs::path> CheckedFiles() {
  std::vector<fs::path> files;
  std::string command = "git -C '" + kSource.string() + "' ls-files -z --";
  for (const std::string& entry : kChecked) command += " '" + entry + "'";
  command += " 2>/dev/null";
  if (FILE* pipe = popen(command.c_str(), "r")) {
    std::string name;
    for (int c = std::fgetc(pipe); c != EOF; c = std::fgetc(pipe)) {
      if (c != '\0') {
        name += static_cast<char>(c);
        continue;
      }
      if (fs::is_regular_file(kSource / name)) files.push_back(kSource / name);
      name.clear();
    }
    if (pclose(pipe) == 0 && !files.empty()) return files;
    files.clear();
  }
  for (const std::string& entry : kChecked) {
    const fs::path path = kSource / entry;
    if (fs::is_regular_file(path)) files.push_back(path);
    if (!fs::is_directory(path)) continue;
    for (const auto& item : fs::recursive_directory_iterator(path)) {
      if (item.is_regular_file()) files.push_back(item.path());
    }
  }
  return files;
}

// The word, optionally plural, a space, an optional '#' and a digit: a
// tracker's number, in any case.
bool CitesAnIssueNumber(const std::string& line) {
  std::string lower = line;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const std::string word = "issue";
  for (size_t at = lower.find(word); at != std::string::npos; at = lower.find(word, at + 1)) {
    size_t next = at + word.size();
    if (next < lower.size() && lower[next] == 's') ++next;
    if (next >= lower.size() || lower[next] != ' ') continue;
    ++next;
    if (next < lower.size() && lower[next] == '#') ++next;
    if (next < lower.size() && std::isdigit(static_cast<unsigned char>(lower[next]))) return true;
  }
  return false;
}

bool PointsOutsideTheRepository(const std::string& line) {
  // Written in two pieces so that this file does not match itself.
  static const std::string sibling = std::string("..") + "/shared";
  return line.find(sibling) != std::string::npos;
}

TEST(SourceHygiene, MatchersRecogniseWhatTheyLookFor) {
  EXPECT_TRUE(CitesAnIssueNumber(std::string("// (iss") + "ue 7 item 4)"));
  EXPECT_TRUE(CitesAnIssueNumber(std::string("// Iss") + "ue 5's remaining work"));
  EXPECT_TRUE(CitesAnIssueNumber(std::string("# iss") + "ues 3 and 4"));
  EXPECT_TRUE(CitesAnIssueNumber(std::string("see iss") + "ue #12"));
  EXPECT_FALSE(CitesAnIssueNumber("// opencv/opencv#24538, an upstream report"));
  EXPECT_FALSE(CitesAnIssueNumber("// a known issue: the mirror is not at xi = 1"));
  EXPECT_TRUE(PointsOutsideTheRepository(std::string("The design is in `..") + "/shared/DESIGN.md`."));
  EXPECT_FALSE(PointsOutsideTheRepository("[docs/DESIGN.md](../docs/DESIGN.md)"));
}

TEST(SourceHygiene, TheDesignIsInTheRepository) {
  const std::string design = ReadFile(kSource / "docs" / "DESIGN.md");
  ASSERT_FALSE(design.empty()) << "docs/DESIGN.md is missing";
  EXPECT_NE(std::string::npos, design.find("owned and kept current by the project"));
  EXPECT_EQ(std::string::npos, design.find("original brief"));
  // The contract that scripts outside the code rely on.
  EXPECT_NE(std::string::npos, design.find("## Contract of the tools"));
  EXPECT_NE(std::string::npos, design.find("t_s,x_m,y_m,theta_deg,v_cmd_mps,omega_cmd_deg_s,mode"));
  EXPECT_NE(std::string::npos, design.find("`R<i>.<NAME>`"));
  EXPECT_NE(std::string::npos, design.find("\"separation_estimate_error_mean_pct\""));
}

TEST(SourceHygiene, NothingPointsOutsideTheRepositoryOrCitesAnIssueNumber) {
  const std::vector<fs::path> files = CheckedFiles();
  ASSERT_GT(files.size(), 100u) << "the source tree was not found at " << kSource;
  std::string offenders;
  for (const fs::path& path : files) {
    std::istringstream text(ReadFile(path));
    std::string line;
    for (int number = 1; std::getline(text, line); ++number) {
      const bool outside = PointsOutsideTheRepository(line);
      if (!outside && !CitesAnIssueNumber(line)) continue;
      offenders += fs::relative(path, kSource).string() + ":" + std::to_string(number) + ": " +
                   (outside ? "points outside the repository (use docs/DESIGN.md): " : "cites an issue number: ") +
                   line + "\n";
    }
  }
  EXPECT_TRUE(offenders.empty()) << "cite the paper or docs/DESIGN.md instead:\n" << offenders;
}

}  // namespace
}  // namespace omniform::testing
