// robot_<i>.csv: the contract's columns with their units in the names, angles
// in degrees, one line per truth sample, empty fields for what is not
// available.
#include "omniform/report/csv_export.h"

#include <gtest/gtest.h>

#include <algorithm>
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
  EXPECT_EQ(r1[0], "t_s,x_m,y_m,theta_deg,v_cmd_mps,omega_cmd_deg_s,mode");
  const auto r2 = Lines(dir + "/robot_2.csv");
  ASSERT_EQ(r2.size(), 401u);
  EXPECT_EQ(r2[0],
            "t_s,x_m,y_m,theta_deg,v_cmd_mps,omega_cmd_deg_s,mode,"
            "l_1_m,psi_1_deg,l_1_est_m,psi_1_est_deg,l_1_des_m,psi_1_des_deg");
  const auto early = Fields(r2[21]);  // t = 1.0 s
  ASSERT_EQ(early.size(), 13u);
  EXPECT_DOUBLE_EQ(std::stod(early[0]), 1.0);
  EXPECT_DOUBLE_EQ(std::stod(early[4]), testing::kLeaderSpeed);
  EXPECT_EQ(early[6], "SB12C");
  EXPECT_NEAR(std::stod(early[7]), 0.6, 1e-8);             // 9 significant digits
  EXPECT_NEAR(std::abs(std::stod(early[8])), 180.0, 1e-6);  // behind its leader, in degrees
  EXPECT_NEAR(std::stod(early[9]), 0.63, 1e-8);
  EXPECT_NEAR(std::stod(early[11]), 0.6, 1e-8);
  const auto late = Fields(r2[301]);  // t = 15 s: no estimate any more
  ASSERT_EQ(late.size(), 13u);
  EXPECT_EQ(late[9], "");
  EXPECT_EQ(late[10], "");
  EXPECT_NE(late[7], "");
  std::filesystem::remove_all(dir);
}

TEST(CsvExport, AnglesAndTurnRatesAreInDegreesAsTheirColumnsSay) {
  // The circle run's leader turns at ω = v / R: its heading at t is ω t.
  const std::string log_path = testing::TempPath("csv_degrees.lcm");
  testing::WriteCircleRun(log_path);
  const RunLog log = ReadRunLog(log_path);
  std::filesystem::remove(log_path);
  const std::string dir = testing::TempPath("csv_degrees");
  std::filesystem::create_directories(dir);
  WriteRobotCsvFiles(BuildRunSeries(log, 0.1), dir);
  const auto lines = Lines(dir + "/robot_1.csv");
  ASSERT_GT(lines.size(), 201u);
  const std::vector<std::string> header = Fields(lines[0]);
  const auto column = [&header, &lines](const std::string& name) {
    const auto at = std::find(header.begin(), header.end(), name);
    if (at == header.end()) ADD_FAILURE() << "no column " << name << " in " << lines[0];
    return static_cast<size_t>(at - header.begin());
  };
  const size_t t = column("t_s"), theta = column("theta_deg"), omega = column("omega_cmd_deg_s");
  ASSERT_LT(std::max({t, theta, omega}), header.size());
  const double omega_deg_s = testing::kLeaderSpeed / testing::kLeaderRadius * 180.0 / testing::kPi;  // 21.8 °/s
  for (const size_t row : {21u, 101u, 201u}) {  // t = 1, 5, 10 s
    const std::vector<std::string> fields = Fields(lines[row]);
    ASSERT_EQ(fields.size(), header.size());
    const double at = std::stod(fields[t]);
    EXPECT_NEAR(std::stod(fields[theta]), testing::LeaderPoseAt(at).theta * 180.0 / testing::kPi, 1e-6) << at;
    EXPECT_NEAR(std::stod(fields[omega]), omega_deg_s, 1e-6) << at;
  }
  EXPECT_NEAR(std::stod(Fields(lines[201])[theta]), 10.0 * omega_deg_s, 1e-6);  // 218°: not wrapped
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
