#include "omniform/formation/formation_shape.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "omniform/config/scenario_config.h"

namespace omniform::formation {
namespace {

constexpr double kPi = 3.14159265358979323846;

config::ScenarioConfig PaperScenario() {
  return config::LoadScenarioConfig(std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml");
}

TEST(DesiredFromShape, FollowerBehindTheLeaderHasBearingPi) {
  const SeparationBearing behind = DesiredFromShape({0, 0}, {-1.0, 0.0}, 0.1);
  EXPECT_NEAR(0.9, behind.separation, 1e-12);  // to P_j, d ahead of the follower's centre
  EXPECT_NEAR(kPi, behind.bearing, 1e-12);
  const SeparationBearing left = DesiredFromShape({0, 0}, {-0.1, 1.0}, 0.1);
  EXPECT_NEAR(1.0, left.separation, 1e-12);
  EXPECT_NEAR(kPi / 2, left.bearing, 1e-12);
}

TEST(FormationShape, PaperTriangleGivesTheEdgesTheirShapeValues) {
  const config::ScenarioConfig scenario = PaperScenario();
  const double d = scenario.gains.d;
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), d);
  ASSERT_EQ(3, triangle.robot_count());
  const auto l12 = triangle.Target(1, 2);
  ASSERT_TRUE(l12.has_value());
  // r2 = (-0.866, 0.5): P2 = (-0.866 + d, 0.5).
  EXPECT_NEAR(std::hypot(-0.866 + d, 0.5), l12->separation, 1e-12);
  EXPECT_NEAR(std::atan2(0.5, -0.866 + d), l12->bearing, 1e-12);
  EXPECT_FALSE(triangle.Target(2, 1).has_value());
  // The in-line convoy's configured l_m / psi_deg win over its shape.
  const FormationShape line = FormationShape::FromConfig(*scenario.Formation("in_line"), d);
  EXPECT_NEAR(1.0, line.Target(2, 3)->separation, 1e-12);
  EXPECT_NEAR(kPi, line.Target(2, 3)->bearing, 1e-12);
}

TEST(Eq24, PaperFormulaIsExactForZeroOffset) {
  std::mt19937_64 rng(24);
  std::uniform_real_distribution<double> length(0.4, 2.0), angle(-kPi, kPi);
  for (int trial = 0; trial < 1000; ++trial) {
    const double l12 = length(rng), l13 = length(rng), psi12 = angle(rng);
    const double l23 = std::abs(l12 - l13) + (l12 + l13 - std::abs(l12 - l13)) * 0.5;  // inside the triangle bounds
    const auto paper = PaperEq24Psi13(l12, l13, l23, psi12);
    const auto exact = Psi13ForSeparations(l12, psi12, l13, l23, 0.0, true);
    ASSERT_TRUE(paper && exact);
    EXPECT_NEAR(0.0, std::remainder(*paper - *exact, 2 * kPi), 1e-9);
  }
}

TEST(Eq24, ExactFormPutsR3AtTheDesiredSeparationFromR2) {
  // The purpose of eq. 24 (§IV-B): with ψ13^d chosen so, SB13C alone drives
  // l23 to l23^d. Check it geometrically for random shapes and offsets d.
  std::mt19937_64 rng(2402);
  std::uniform_real_distribution<double> coordinate(-2.0, 2.0), offset(0.0, 0.3);
  int checked = 0;
  double worst_paper_error = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector2d r2(coordinate(rng), coordinate(rng)), r3(coordinate(rng), coordinate(rng));
    const double d = offset(rng);
    const SeparationBearing s12 = DesiredFromShape({0, 0}, r2, d);
    const SeparationBearing s13 = DesiredFromShape({0, 0}, r3, d);
    const SeparationBearing s23 = DesiredFromShape(r2, r3, d);
    if (s12.separation < 0.3 || s13.separation < 0.3 || s23.separation < 0.3) continue;
    // Which side of the line R1 -> P2 is P3 on?
    const Eigen::Vector2d p2 = r2 + Eigen::Vector2d(d, 0), p3 = r3 + Eigen::Vector2d(d, 0);
    const Eigen::Vector2d c2 = r2;
    const bool ccw = (c2.x() * p3.y() - c2.y() * p3.x()) > 0;
    const auto psi13 = Psi13ForSeparations(s12.separation, s12.bearing, s13.separation, s23.separation, d, ccw);
    ASSERT_TRUE(psi13.has_value());
    const Eigen::Vector2d placed = s13.separation * Eigen::Vector2d(std::cos(*psi13), std::sin(*psi13));
    EXPECT_NEAR(s23.separation, (placed - c2).norm(), 1e-9);
    EXPECT_NEAR(0.0, std::remainder(*psi13 - s13.bearing, 2 * kPi), 1e-9);  // and it is the shape's ψ13
    if (const auto paper = PaperEq24Psi13(s12.separation, s13.separation, s23.separation, s12.bearing)) {
      if (ccw == ((p2.x() * p3.y() - p2.y() * p3.x()) > 0)) {
        worst_paper_error = std::max(worst_paper_error, std::abs(std::remainder(*paper - s13.bearing, 2 * kPi)));
      }
    }
    ++checked;
  }
  EXPECT_GT(checked, 1000);
  // The printed formula ignores d: off by a visible amount when d > 0.
  EXPECT_GT(worst_paper_error, 1e-3);
}

TEST(Eq24, NothingWhenTheTriangleInequalityFails) {
  EXPECT_FALSE(PaperEq24Psi13(1.0, 1.0, 2.5, 0.0).has_value());
  EXPECT_FALSE(Psi13ForSeparations(1.0, kPi, 1.0, 3.0, 0.1, true).has_value());
  EXPECT_FALSE(PaperEq24Psi13(0.0, 1.0, 1.0, 0.0).has_value());
  EXPECT_FALSE(PaperEq24Psi13(std::nan(""), 1.0, 1.0, 0.0).has_value());
}

TEST(FormationShape, ScalingKeepsTheAnglesForZeroOffset) {
  const config::ScenarioConfig scenario = PaperScenario();
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), 0.0);
  const FormationShape wide = triangle.Scaled(1.5);
  for (const EdgeTarget& t : triangle.targets()) {
    const auto w = wide.Target(t.from, t.to);
    ASSERT_TRUE(w.has_value());
    EXPECT_NEAR(1.5 * t.desired.separation, w->separation, 1e-12);
    EXPECT_NEAR(t.desired.bearing, w->bearing, 1e-12);
  }
  EXPECT_THROW(triangle.Scaled(0.0), std::invalid_argument);
}

}  // namespace
}  // namespace omniform::formation
