// Minimizers: monotone energy, honest stop reasons, convergence on both sides of jamming.
#include <gtest/gtest.h>

#include "sim/jamming.hpp"
#include "sim/packing_objective.hpp"
#include "sim/rng.hpp"

using namespace msfam::sim;

namespace {

class Minimizers : public ::testing::TestWithParam<MinimizerKind> {};

TEST_P(Minimizers, EnergyNeverRises) {
  const Potential pot(Disks::bidisperse(6));
  for (double phi : {0.6, 0.9}) {
    const Cell cell{pot.disks().side_for_phi(phi), 0.2};
    Stream rng(4, 0);
    Vec x = random_positions(6, cell, rng);
    PackingObjective f(pot, cell);
    MinimizeOptions opt;
    double last = pot.energy(cell, x);
    int steps = 0, rises = 0;
    // Rounding noise of V is ~1e-16·sqrt(V·N) (minimize.cpp); at these energies (≥ 1e-6)
    // a relative 1e-12 is far above it, so any larger rise is a real uphill step.
    opt.observer = [&](int, double e) {
      ++steps;
      if (e > last * (1 + 1e-12)) ++rises;
      last = e;
    };
    opt.zero_energy_per_particle = 1e-14;
    const MinimizeSummary s = minimize(GetParam(), f, x, opt);
    EXPECT_GT(steps, 0);
    EXPECT_EQ(rises, 0) << to_string(GetParam()) << " at phi " << phi;
    EXPECT_NE(s.reason, StopReason::MaxIterations) << s.brief();
  }
}

TEST_P(Minimizers, UnjammedStateReachesZeroEnergy) {
  const Potential pot(Disks::bidisperse(6));
  const Cell cell{pot.disks().side_for_phi(0.6), 0.0};
  Stream rng(2, 0);
  Vec x = random_positions(6, cell, rng);
  PackingObjective f(pot, cell);
  const MinimizeSummary s = minimize(GetParam(), f, x, MinimizeOptions{});
  EXPECT_EQ(s.reason, StopReason::ZeroEnergy) << s.brief();
  EXPECT_LT(pot.energy(cell, x) / 6, 1e-16);
}

TEST_P(Minimizers, JammedStateConvergesOnForce) {
  const Potential pot(Disks::bidisperse(6));
  const Cell cell{pot.disks().side_for_phi(0.9), 0.0};
  Stream rng(3, 0);
  Vec x = random_positions(6, cell, rng);
  PackingObjective f(pot, cell);
  MinimizeOptions opt;
  opt.max_iterations = 200000;
  const MinimizeSummary s = minimize(GetParam(), f, x, opt);
  ASSERT_EQ(s.reason, StopReason::ForceConverged) << s.brief();
  Vec g;
  const double e = pot.energy_gradient(cell, x, g);
  EXPECT_GT(e, 0);
  EXPECT_LT(max_particle_force(g), opt.force_tolerance * pot.typical_force(cell, x) + opt.force_floor);
  EXPECT_GT(s.evaluations, 1);  // the summary counts the work it did
  EXPECT_GT(s.iterations, 0);
}

INSTANTIATE_TEST_SUITE_P(All, Minimizers,
                         ::testing::Values(MinimizerKind::CG, MinimizerKind::FIRE, MinimizerKind::LM),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(Minimizers, NamesRoundTripAndUnknownIsRejected) {
  for (auto k : {MinimizerKind::CG, MinimizerKind::FIRE, MinimizerKind::LM})
    EXPECT_EQ(minimizer_from_string(to_string(k)), k);
  EXPECT_THROW(minimizer_from_string("bfgs"), std::invalid_argument);
  MinimizeOptions bad;
  bad.force_tolerance = -1;
  EXPECT_FALSE(bad.validate().empty());
}

TEST(Minimizers, NewtonConvergesWhereCGNeedsManyMoreEvaluations) {
  // SPEC §10.2: near the onset, Newton-type steps converge where CG creeps.
  const Potential pot(Disks::bidisperse(6));
  const Cell cell{pot.disks().side_for_phi(0.8), 0.0};
  Stream rng(8, 0);
  const Vec x0 = random_positions(6, cell, rng);
  PackingObjective f(pot, cell);
  Vec a = x0, b = x0;
  MinimizeOptions opt;
  opt.max_iterations = 200000;
  const auto lm = minimize_lm(f, a, opt);
  const auto cg = minimize_cg(f, b, opt);
  ASSERT_EQ(lm.reason, StopReason::ForceConverged) << lm.brief();
  EXPECT_LT(lm.evaluations, cg.evaluations) << lm.brief() << " / " << cg.brief();
}

}  // namespace
