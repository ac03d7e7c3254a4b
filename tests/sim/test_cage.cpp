// Rattlers at their cage centres (sim/cage.hpp): the centre against closed-form and
// independently solved Apollonius points, and several rattlers in one cage. (That a
// rattler's place on a branch does not depend on the steps: test_branch.cpp.)
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include <Eigen/LU>

#include "sim/cage.hpp"

using namespace msfam::sim;

namespace {

/// Three walls around a small disk in a large sheared cell (no image is near).
struct ThreeWalls {
  Disks d;
  Cell cell{30.0, 0.3};
  Vec x = Vec::Zero(8);
  ThreeWalls(double s0, double s1, double s2, const double (&c)[3][2]) {
    d.diameter = {s0, s1, s2, 0.2};
    for (int k = 0; k < 3; ++k) {
      x[2 * k] = c[k][0];
      x[2 * k + 1] = c[k][1];
    }
  }
};

/// The point where three circles' clearances are equal, |p − c_k| − s_k = t, by Newton
/// on (p_x, p_y, t) from p0: an independent solve of the Apollonius problem.
std::array<double, 3> apollonius(const double (&c)[3][2], const double (&s)[3], double px, double py) {
  double t = 0;
  for (int it = 0; it < 60; ++it) {
    Eigen::Matrix3d J;
    Eigen::Vector3d r;
    for (int k = 0; k < 3; ++k) {
      const double dx = px - c[k][0], dy = py - c[k][1], dist = std::hypot(dx, dy);
      r[k] = dist - s[k] - t;
      J(k, 0) = dx / dist;
      J(k, 1) = dy / dist;
      J(k, 2) = -1;
    }
    const Eigen::Vector3d step = J.fullPivLu().solve(-r);
    px += step[0];
    py += step[1];
    t += step[2];
  }
  return {px, py, t};
}

}  // namespace

TEST(Cage, CentreOfAnEquilateralCageIsItsCentroid) {
  const double a = 1.6;  // side of the triangle of wall centres
  const double c[3][2] = {{10, 10}, {10 + a, 10}, {10 + 0.5 * a, 10 + a * std::sqrt(3.0) / 2}};
  ThreeWalls w(1.0, 1.0, 1.0, c);
  w.x[6] = 10.7;  // the rattler, off centre
  w.x[7] = 10.4;
  const double clearance = centre_in_cage(w.d, w.cell, w.x, 3);
  EXPECT_NEAR(w.x[6], 10 + 0.5 * a, 1e-12);
  EXPECT_NEAR(w.x[7], 10 + a / (2 * std::sqrt(3.0)), 1e-12);
  // distance to a vertex a/√3 less the contact distance (1 + 0.2)/2
  EXPECT_NEAR(clearance, a / std::sqrt(3.0) - 0.6, 1e-12);
}

TEST(Cage, CentreAmongUnequalWallsIsTheirApolloniusPoint) {
  const double c[3][2] = {{10, 10}, {11.9, 10.3}, {10.8, 11.7}};
  ThreeWalls w(1.4, 1.0, 1.4, c);
  w.x[6] = 10.9;
  w.x[7] = 10.5;
  const double clearance = centre_in_cage(w.d, w.cell, w.x, 3);
  const double s[3] = {0.8, 0.6, 0.8};  // contact distances with the 0.2 rattler
  const auto [px, py, t] = apollonius(c, s, 10.9, 10.5);
  EXPECT_NEAR(w.x[6], px, 1e-11);
  EXPECT_NEAR(w.x[7], py, 1e-11);
  EXPECT_NEAR(clearance, t, 1e-12);
  EXPECT_GT(clearance, 0);
}

TEST(Cage, ARattlerWhoseCageIsTooSmallHasNegativeClearance) {
  const double a = 1.0;  // walls of diameter 1 touching each other: the hole fits a disk of 0.155
  const double c[3][2] = {{10, 10}, {10 + a, 10}, {10 + 0.5 * a, 10 + a * std::sqrt(3.0) / 2}};
  ThreeWalls w(1.0, 1.0, 1.0, c);
  w.x[6] = 10.5;
  w.x[7] = 10.25;
  EXPECT_NEAR(centre_in_cage(w.d, w.cell, w.x, 3), a / std::sqrt(3.0) - 0.6, 1e-12);
  EXPECT_LT(centre_in_cage(w.d, w.cell, w.x, 3), 0);
}

TEST(Cage, TwoRattlersInOneCageSettleWhereNeitherCanGainRoom) {
  // A long cage of eight walls (two rows of three, one at each end) with two small disks
  // in it: after the sweeps each sits at the centre of what the walls and the other leave
  // it (moving either alone gains nothing), and they do not overlap.
  Disks d;
  d.diameter = {1, 1, 1, 1, 1, 1, 1, 1, 0.3, 0.3};
  const Cell cell{30.0, 0.0};
  const double at[10][2] = {{10, 10},   {11.3, 9.9}, {12.6, 10},  {10, 11.6},  {11.3, 11.7},
                            {12.6, 11.6}, {8.7, 10.8}, {13.9, 10.8}, {10.6, 10.7}, {11.0, 10.9}};
  Vec x(20);
  for (int k = 0; k < 10; ++k) {
    x[2 * k] = at[k][0];
    x[2 * k + 1] = at[k][1];
  }
  const double clearance = centre_rattlers(d, cell, x, {8, 9});
  EXPECT_GT(clearance, 0);
  for (int i : {8, 9}) {
    Vec y = x;
    centre_in_cage(d, cell, y, i);
    EXPECT_NEAR(y[2 * i], x[2 * i], 1e-10) << "rattler " << i;
    EXPECT_NEAR(y[2 * i + 1], x[2 * i + 1], 1e-10) << "rattler " << i;
  }
  EXPECT_GE(std::hypot(x[16] - x[18], x[17] - x[19]), 0.3 + clearance - 1e-12);
  // both still inside the cage
  for (int i : {8, 9}) {
    EXPECT_GT(x[2 * i], 8.7);
    EXPECT_LT(x[2 * i], 13.9);
    EXPECT_GT(x[2 * i + 1], 10.0);
    EXPECT_LT(x[2 * i + 1], 11.6);
  }
}
