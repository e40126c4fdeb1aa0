#include "omniform/formation/control_graph.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "omniform/formation/controller_choice.h"

namespace omniform::formation {
namespace {

using ::testing::HasSubstr;
using config::EdgeConfig;
using config::EdgeController;

EdgeConfig Edge(int from, int to, EdgeController controller = EdgeController::kSeparationBearing) {
  EdgeConfig edge;
  edge.from = from;
  edge.to = to;
  edge.controller = controller;
  return edge;
}

std::string ErrorOf(int n, std::vector<EdgeConfig> edges) {
  try {
    ControlGraph::Create(n, std::move(edges));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<accepted>";
}

TEST(ControlGraph, AcceptsThePapersThreeModes) {
  // Fig. 5: q1 = SB12C + SB13C, q2 = SB12C + SB23C, q3 = SB12C + S13S23C.
  const ControlGraph q1 = ControlGraph::Create(3, {Edge(1, 2), Edge(1, 3)});
  const ControlGraph q2 = ControlGraph::Create(3, {Edge(1, 2), Edge(2, 3)});
  const ControlGraph q3 = ControlGraph::Create(
      3, {Edge(1, 2), Edge(1, 3, EdgeController::kSeparationSeparation),
          Edge(2, 3, EdgeController::kSeparationSeparation)});
  EXPECT_EQ(std::vector<int>{1}, q1.Leaders(3));
  EXPECT_EQ(std::vector<int>{2}, q2.Leaders(3));
  EXPECT_EQ((std::vector<int>{1, 2}), q3.Leaders(3));
  EXPECT_EQ(EdgeController::kSeparationSeparation, q3.ControllerOf(3));
  EXPECT_EQ((std::vector<int>{2, 3}), q3.Followers(1));
  EXPECT_EQ(1, q1.Depth(3));
  EXPECT_EQ(2, q2.Depth(3));
  EXPECT_TRUE(q1.Leaders(1).empty());
}

TEST(ControlGraph, RefusesBackwardEdgesCyclesAndThreeParents) {
  // A cycle needs an edge back to a lower id: refused as such.
  EXPECT_THAT(ErrorOf(3, {Edge(1, 2), Edge(2, 3), Edge(3, 2)}), HasSubstr("expected from < to"));
  EXPECT_THAT(ErrorOf(3, {Edge(1, 2), Edge(2, 3), Edge(3, 1)}), HasSubstr("edge 2 (3 -> 1)"));
  EXPECT_THAT(ErrorOf(4, {Edge(1, 2), Edge(1, 3), Edge(1, 4, EdgeController::kSeparationSeparation),
                          Edge(2, 4, EdgeController::kSeparationSeparation),
                          Edge(3, 4, EdgeController::kSeparationSeparation)}),
              HasSubstr("at most two incoming edges"));
  EXPECT_THAT(ErrorOf(3, {Edge(1, 2), Edge(1, 2), Edge(1, 3)}), HasSubstr("each edge once"));
  EXPECT_THAT(ErrorOf(3, {Edge(1, 2)}), HasSubstr("robot 3 has none"));
  EXPECT_THAT(ErrorOf(3, {Edge(1, 2), Edge(1, 3), Edge(2, 3)}), HasSubstr("expects one incoming edge"));
  EXPECT_THAT(ErrorOf(3, {Edge(1, 2), Edge(1, 3, EdgeController::kSeparationSeparation)}),
              HasSubstr("expects two incoming edges"));
  EXPECT_THAT(ErrorOf(3, {Edge(1, 2), Edge(1, 3, EdgeController::kSeparationSeparation),
                          Edge(2, 3, EdgeController::kDilation)}),
              HasSubstr("same controller"));
  EXPECT_THAT(ErrorOf(2, {Edge(1, 5)}), HasSubstr("existing robot id in 1..2"));
  EXPECT_THAT(ErrorOf(0, {}), HasSubstr("at least one robot"));
}

TEST(ControlGraph, ConvoyOfTenIsAChain) {
  const ControlGraph convoy = ControlGraph::Convoy(10);
  EXPECT_EQ(9u, convoy.edges().size());
  for (int j = 2; j <= 10; ++j) EXPECT_EQ(std::vector<int>{j - 1}, convoy.Leaders(j));
  EXPECT_EQ(9, convoy.Depth(10));
}

TEST(ControllerPalette, EnumeratesUjForAnyTeamSize) {
  EXPECT_TRUE(ControllerPalette(1).empty());
  const auto u2 = ControllerPalette(2);
  ASSERT_EQ(1u, u2.size());
  EXPECT_EQ("SB12C", ToString(u2[0]));
  std::vector<std::string> u3;
  for (const auto& c : ControllerPalette(3)) u3.push_back(ToString(c));
  // §IV-A: U3 = {SB13C, SB23C, S13S23C}, plus R3's part of the dilation SB12B123.
  EXPECT_EQ((std::vector<std::string>{"SB13C", "SB23C", "S13S23C", "B13B23C"}), u3);
  for (int j = 2; j <= 12; ++j) {
    const size_t pairs = static_cast<size_t>((j - 1) * (j - 2) / 2);
    EXPECT_EQ(static_cast<size_t>(j - 1) + 2 * pairs, ControllerPalette(j).size()) << j;
  }
}

TEST(ControllerChoice, FromEdgesChecksTheLeaderCount) {
  EXPECT_EQ("S13S23C",
            ToString(ChoiceFromEdges(3, EdgeController::kSeparationSeparation, {1, 2})));
  EXPECT_EQ("SD12oC", ToString(ChoiceFromEdges(2, EdgeController::kSeparationObstacle, {1})));
  EXPECT_THROW(ChoiceFromEdges(3, EdgeController::kSeparationSeparation, {1}), std::invalid_argument);
}

}  // namespace
}  // namespace omniform::formation
