// Family graph: event counts on edges, inflow of distinct jumping trajectories per unit
// family length, and the correlation helper.
#include <gtest/gtest.h>

#include <cmath>

#include "graph/family_graph.hpp"

namespace msfam::graph {
namespace {

TEST(FamilyGraph, CountsEventsAndInflow) {
  FamilyGraph g({{0.0, 0.5, 0.80}, {0.1, 0.3, 0.82}, {0.2, 0.6, 0.84}, {0.4, 0.4, 0.85}});
  // trajectory 0: 0 -jump-> 1 -kink-> 2; trajectory 1: 0 -jump-> 1 twice (counts once as
  // a trajectory); trajectory 2: 2 -jump-> 1, 0 -jump-> 2.
  g.add_event({0, 1, SwitchType::jump, 0.2, 0});
  g.add_event({1, 2, SwitchType::kink, 0.25, 0});
  g.add_event({0, 1, SwitchType::jump, 0.3, 1});
  g.add_event({0, 1, SwitchType::jump, 0.35, 1});
  g.add_event({2, 1, SwitchType::jump, 0.5, 2});
  g.add_event({0, 2, SwitchType::jump, 0.22, 2});
  EXPECT_EQ(g.families(), 4);
  EXPECT_EQ(g.edges(), 4);
  EXPECT_EQ(g.events(0, 1).jumps, 3);
  EXPECT_EQ(g.events(0, 1).kinks, 0);
  EXPECT_EQ(g.events(1, 2).kinks, 1);
  EXPECT_EQ(g.events(2, 0).jumps, 0);
  const auto in = g.inflow();
  ASSERT_EQ(in.size(), 4u);
  EXPECT_EQ(in[1].jump_events, 4);
  EXPECT_EQ(in[1].trajectories, 3);  // 0, 1, 2
  EXPECT_DOUBLE_EQ(in[1].per_unit_length, 3 / 0.2);
  EXPECT_EQ(in[2].jump_events, 1);
  EXPECT_EQ(in[2].kink_events, 1);
  EXPECT_EQ(in[2].trajectories, 1);  // the kink does not count
  EXPECT_DOUBLE_EQ(in[2].per_unit_length, 1 / 0.4);
  EXPECT_EQ(in[0].trajectories, 0);
  EXPECT_DOUBLE_EQ(in[0].per_unit_length, 0.0);
  EXPECT_TRUE(std::isnan(in[3].per_unit_length));  // zero length
  EXPECT_THROW(g.add_event({0, 4, SwitchType::jump, 0.1, 0}), std::invalid_argument);
}

TEST(FamilyGraph, PearsonCorrelation) {
  const std::vector<double> x{1, 2, 3, 4}, y{3, 5, 7, 9}, z{4, 3, 2, 1};
  EXPECT_NEAR(pearson_correlation(x, y), 1.0, 1e-14);
  EXPECT_NEAR(pearson_correlation(x, z), -1.0, 1e-14);
  const std::vector<double> w{1, 0, 1, 0};  // by hand: Σdxdw = -1, Σdx² = 5, Σdw² = 1 -> -1/√5
  EXPECT_NEAR(pearson_correlation(x, w), -0.4472135954999579, 1e-14);
  const std::vector<double> with_nan{1, 2, NAN, 4}, y2{2, 4, 100, 8};
  EXPECT_NEAR(pearson_correlation(with_nan, y2), 1.0, 1e-14);
  EXPECT_TRUE(std::isnan(pearson_correlation(std::vector<double>{1, 1}, std::vector<double>{2, 3})));
}

}  // namespace
}  // namespace msfam::graph
