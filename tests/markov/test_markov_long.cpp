// Long validation runs of markov/ (ctest label `long`, left out of the default suite):
// the default tapping run against its recorded metrics, the seed-to-seed spread, and the
// 10^5-state sparse chain of the benchmarks.
#include <cmath>

#include <gtest/gtest.h>

#include "markov/chain.hpp"
#include "markov/sweep.hpp"
#include "markov/tapping.hpp"

namespace mk = msfam::markov;

// Golden values: `msfam master tap` with the defaults, seed 1, msfam 0.1.0, g++ 12.2 -O3
// (tiled kernel of commit "markov: tiled matrix-vector kernel"),
// AVX-512 clone, 2026-12-13 (bench/notes/2026-12-lab-notebook.md "## markov"). The tolerance (1e-9 relative)
// allows for a different vector clone (FMA contraction) on another CPU; anything larger is
// a change of the model or of the kernel.
TEST(MarkovLong, DefaultRunReproducesRecordedMetrics) {
  const auto r = mk::TapModel(mk::TapParams{}).run(2);
  EXPECT_NEAR(r.metrics.gap, 0.015420154293529373, 1e-9 * 0.0154);
  EXPECT_NEAR(r.metrics.hysteresis_area, 0.000876138511721307, 1e-9 * 8.8e-4);
  EXPECT_NEAR(r.metrics.reversible_slope, -0.0667714489771033, 1e-9 * 0.067);
  EXPECT_EQ(r.metrics.steps_to_reversible, 6000);
  EXPECT_EQ(r.metrics.steps, 100000);
  EXPECT_LT(r.max_step_mass_change, 1e-14);
  EXPECT_LT(r.max_mass_error, 1e-11);
  EXPECT_GE(r.min_probability, 0.0);
}

TEST(MarkovLong, BranchesAreRobustAcrossDisorderSeeds) {
  const auto spec = mk::sweep_grid(mk::TapParams{}, {mk::parse_axis("seed=1:8:8")});
  const auto res = mk::run_sweep(spec, 2);
  for (const auto& m : res.metrics) {
    EXPECT_GT(m.gap, 0.0150);
    EXPECT_LT(m.gap, 0.0158);
    EXPECT_GT(m.hysteresis_area, 8.0e-4);
    EXPECT_LT(m.hysteresis_area, 1.0e-3);
    EXPECT_LT(m.reversible_slope, -0.063);
    EXPECT_GT(m.reversible_slope, -0.069);
  }
}

TEST(MarkovLong, HundredThousandStateChainDirectSolve) {
  const auto c = mk::random_chain(100000, 8, 2026, 50);
  EXPECT_GT(c.P.nonZeros(), 900000);
  const auto d = mk::stationary_direct(c);
  EXPECT_LT(d.residual, 1e-13);
  EXPECT_NEAR(d.pi.sum(), 1.0, 1e-13);
  EXPECT_GT(d.pi.minCoeff(), 0.0);  // irreducible: every state has positive weight
  EXPECT_GT(mk::significant_states(d.pi, 1e-7), 99900);  // and almost all near 1/K = 1e-5
}

TEST(MarkovLong, ExpanderChainLuIsRefusedAboveTheMemoryLimit) {
  const auto c = mk::random_chain(10000, 4, 11);  // global jumps: nearly dense LU
  EXPECT_THROW((void)mk::stationary_direct(c, {}, 1e8), mk::DirectSolveTooLarge);
  const auto p = mk::stationary_power(c, 1e-14);
  EXPECT_TRUE(p.converged);
  EXPECT_LT(p.iterations, 1000);
  EXPECT_LT(p.residual, 1e-13);
}
