// Minimizers: monotone energy, honest stop reasons, convergence on both sides of jamming.
#include <gtest/gtest.h>

#include <cstdio>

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

/// The packing objective with its Gauss–Newton rows hidden: LM then assembles the dense
/// 2N×2N Gauss–Newton matrix, the reference for the contact-space solve.
class DenseOnly final : public Objective {
 public:
  explicit DenseOnly(PackingObjective& f) : f_(f) {}
  [[nodiscard]] int dimension() const override { return f_.dimension(); }
  [[nodiscard]] int particles() const override { return f_.particles(); }
  double value_gradient(const Vec& x, Vec& g) override { return f_.value_gradient(x, g); }
  double value_gradient_hessian(const Vec& x, Vec& g, Mat& H, bool gn) override {
    return f_.value_gradient_hessian(x, g, H, gn);
  }
  double force_scale(const Vec& x) override { return f_.force_scale(x); }

 private:
  PackingObjective& f_;
};

TEST(Minimizers, GaussNewtonFromRowsEqualsTheDenseGaussNewtonMatrix) {
  // (J̃ᵀJ̃ + μI)⁻¹J̃ᵀ = J̃ᵀ(J̃J̃ᵀ + μI)⁻¹: the contact-space step (fewer overlaps than
  // coordinates, φ = 0.6) and the row-assembled dense step (more, φ = 0.9) must be the
  // dense LM step to rounding. "Rounding" is set by the conditioning: μ starts at 1e-8
  // of the largest diagonal entry and the floppy modes of an unjammed state have no
  // curvature, so both solves carry errors of ~ε/1e-8 ≈ 1e-8 relative (measured ≤ 4e-8);
  // the tolerance is 1e-6 of the displacement, a wrong row or sign is O(1). Compared over the first 1–4 iterations from random
  // starts: whole runs from such starts end in different minima once rounding
  // differences have grown through hundreds of steps (measured: 171 against 255
  // iterations at φ = 0.9), so only the early steps can be compared.
  const Potential pot(Disks::bidisperse(6));
  for (double phi : {0.6, 0.9}) {
    const Cell cell{pot.disks().side_for_phi(phi), 0.1};
    for (std::uint64_t seed = 11; seed < 15; ++seed) {
      Stream rng(seed, 0);
      const Vec x0 = random_positions(6, cell, rng);
      PackingObjective f(pot, cell);
      ASSERT_TRUE(f.has_gauss_newton_rows());
      DenseOnly dense(f);
      for (int iterations = 1; iterations <= 4; ++iterations) {
        MinimizeOptions opt;
        opt.gauss_newton = true;
        opt.max_iterations = iterations;
        Vec xr = x0, xd = x0;
        const MinimizeSummary sr = minimize_lm(f, xr, opt);
        const MinimizeSummary sd = minimize_lm(dense, xd, opt);
        const double moved = (xd - x0).cwiseAbs().maxCoeff();
        EXPECT_EQ(sr.iterations, sd.iterations);
        EXPECT_LE((xr - xd).cwiseAbs().maxCoeff(), 1e-6 * moved)
            << "phi " << phi << " seed " << seed << " iterations " << iterations;
        // Energy to 1e-5: the two factorisations differ by rounding, which a path of
        // 0.6 σ_s through contact changes (φ = 0.6, seed 14) grows to 1.0e-6 of V; a
        // wrong Gram entry changes the steps themselves (the position test above).
        EXPECT_NEAR(sr.energy, sd.energy, 1e-5 * sd.energy)
            << "phi " << phi << " seed " << seed << " iterations " << iterations << " moved " << moved;
      }
    }
  }
  // The rows themselves: Σ b·row is the gradient, Σ rowᵀrow the Gauss–Newton matrix.
  const Cell cell{pot.disks().side_for_phi(0.9), 0.3};
  Stream rng(12, 0);
  const Vec x = random_positions(6, cell, rng);
  Vec g, gh;
  std::vector<GaussNewtonRow> rows;
  Mat H;
  const double e = pot.energy_gradient_rows(cell, x, g, rows);
  EXPECT_DOUBLE_EQ(e, pot.hessian(cell, x, gh, H, true));
  ASSERT_FALSE(rows.empty());
  Vec g_rows = Vec::Zero(12);
  Mat H_rows = Mat::Zero(12, 12);
  for (const auto& r : rows) {
    Vec j = Vec::Zero(12);
    j[2 * r.j] = r.ax, j[2 * r.j + 1] = r.ay, j[2 * r.i] = -r.ax, j[2 * r.i + 1] = -r.ay;
    g_rows += r.b * j;
    H_rows += j * j.transpose();
  }
  EXPECT_LT((g_rows - g).cwiseAbs().maxCoeff(), 1e-14 * g.cwiseAbs().maxCoeff());
  EXPECT_LT((H_rows - H).cwiseAbs().maxCoeff(), 1e-12 * H.cwiseAbs().maxCoeff());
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
  // docs/methods.md §10.2: near the onset, Newton-type steps converge where CG creeps.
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

TEST(Minimizers, RejectionDampingEndsTheRunOfRejectedFirstSteps) {
  // Relaxing random N = 6 starts at φ = 0.5 (the first minimization of every trial) is a
  // rearrangement: for about one start in ten the first Gauss–Newton step is rejected. With plain doubling
  // from μ = 1e-8 of the diagonal it took 6–7 rejections in a row; jumping to
  // lm_rejection_damping = 1e-2 of it after the first (MinimizeOptions) cuts the
  // rejected steps by more than half, and the relaxations still reach zero energy.
  const Potential pot(Disks::bidisperse(6));
  const Cell cell{pot.disks().side_for_phi(0.5), 0.0};
  auto rejected_steps = [&](double damping) {
    int rejected = 0, relaxations_with_rejections = 0;
    for (std::uint64_t t = 0; t < 100; ++t) {
      Stream rng(7, t);
      Vec x = random_positions(6, cell, rng);
      PackingObjective f(pot, cell);
      MinimizeOptions opt = ProtocolOptions::named("fast-adaptive").minimize;
      opt.lm_rejection_damping = damping;
      int accepted = 0;
      opt.observer = [&](int, double) { ++accepted; };
      const MinimizeSummary s = minimize(MinimizerKind::LM, f, x, opt);
      EXPECT_EQ(s.reason, StopReason::ZeroEnergy) << "start " << t << ": " << s.brief();
      // Every LM iteration evaluates one trial step (the first evaluation is the start).
      const int r = s.evaluations - 1 - accepted;
      rejected += r;
      relaxations_with_rejections += r > 0 ? 1 : 0;
    }
    EXPECT_GT(relaxations_with_rejections, 5);  // the case exists in this sample
    return rejected;
  };
  const int plain = rejected_steps(0.0), jump = rejected_steps(1e-2);
  std::printf("rejected steps over 100 relaxations: %d with plain doubling, %d with the jump\n", plain, jump);
  EXPECT_LT(2 * jump, plain) << "rejected steps: plain doubling " << plain << ", with the jump " << jump;
}
