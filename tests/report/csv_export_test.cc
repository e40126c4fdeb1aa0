// robot_<i>.csv: the contract's columns, one line per truth sample, empty
// fields for what is not available.
#include "omniform/report/csv_export.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "report_test_util.h"

namespace omniform::report {
namespace {

std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(CsvExport, OneFilePerRobotWithTheContractColumns) {
  const std::string log_path = testing::TempPath("csv.lcm");
  testing::WriteCircleRun(log_path);
  RunLog log = ReadRunLog(log_path);
  std::filesystem::remove(log_path);
  log.estimates.resize(100);  // estimates for t < 5 s only
  const RunSeries series = BuildRunSeries(log, 0.1);
  const std::string dir = testing::TempPath("csv_dir");
  std::filesystem::create_directories(dir);
  const auto written = WriteRobotCsvFiles(series, dir);
  ASSERT_EQ(written.size(), 2u);
  EXPECT_EQ(written[0], dir + "/robot_1.csv");

  const auto r1 = Lines(dir + "/robot_1.csv");
  ASSERT_EQ(r1.size(), 401u);
  EXPECT_EQ(r1[0], "t,x,y,theta,v_cmd,omega_cmd,mode");
  const auto r2 = Lines(dir + "/robot_2.csv");
  ASSERT_EQ(r2.size(), 401u);
  EXPECT_EQ(r2[0], "t,x,y,theta,v_cmd,omega_cmd,mode,l_1,psi_1,l_1_est,psi_1_est,l_1_des,psi_1_des");
  const auto early = Fields(r2[21]);  // t = 1.0 s
  ASSERT_EQ(early.size(), 13u);
  EXPECT_DOUBLE_EQ(std::stod(early[0]), 1.0);
  EXPECT_DOUBLE_EQ(std::stod(early[4]), testing::kLeaderSpeed);
  EXPECT_EQ(early[6], "SB12C");
  EXPECT_NEAR(std::stod(early[7]), 0.6, 1e-8);             // 9 significant digits
  EXPECT_NEAR(std::abs(std::stod(early[8])), testing::kPi, 1e-8);
  EXPECT_NEAR(std::stod(early[9]), 0.63, 1e-8);
  EXPECT_NEAR(std::stod(early[11]), 0.6, 1e-8);
  const auto late = Fields(r2[301]);  // t = 15 s: no estimate any more
  ASSERT_EQ(late.size(), 13u);
  EXPECT_EQ(late[9], "");
  EXPECT_EQ(late[10], "");
  EXPECT_NE(late[7], "");
  std::filesystem::remove_all(dir);
}

TEST(CsvExport, AModeWithACommaIsQuoted) {
  RunSeries series;
  RobotSeries robot;
  robot.id = 4;
  RobotRow row;
  row.mode = "formation,SBC";
  robot.rows.push_back(row);
  series.robots.push_back(robot);
  const std::string dir = testing::TempPath("csv_quote");
  std::filesystem::create_directories(dir);
  WriteRobotCsvFiles(series, dir);
  const auto lines = Lines(dir + "/robot_4.csv");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[1], "0,0,0,0,,,\"formation,SBC\"");
  EXPECT_THROW(WriteRobotCsvFiles(series, dir + "/missing/sub"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace omniform::report
