// Speed of the simulator's inner kernels on packings near the jamming onset (where an
// enumeration trial spends its time). Run:
//   build/bench/sim/bench_sim --benchmark_min_time=0.5
// Every benchmark works on the packing that trial 0 of seed 1 of the fast protocol
// reaches at γ = 0 (inside the target window, so ~2N contacts), compressed by
// Δφ = 1e-4 for the minimizer benchmarks (the reference protocol's step, docs/methods.md §2).
// Figures in bench/RESULTS.md ("Kernels and graphs").
#include <benchmark/benchmark.h>

#include <map>

#include "sim/jamming.hpp"
#include "sim/packing.hpp"
#include "sim/packing_objective.hpp"
#include "sim/potential.hpp"

namespace {

using namespace msfam::sim;

struct Fixture {
  Potential pot;
  Cell cell;
  Vec x;
};

/// The jammed packing of trial 0, seed 1 (fast protocol, γ = 0), cached per N.
const Fixture& jammed(int n) {
  static std::map<int, Fixture> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  Potential pot(Disks::bidisperse(n));
  const ProtocolOptions protocol = ProtocolOptions::named("fast");
  const Packing p = run_trial(pot, 0.0, protocol, 1, 0);
  Fixture f{pot, p.cell, p.x};
  return cache.emplace(n, std::move(f)).first->second;
}

void BM_EnergyGradient(benchmark::State& state) {
  const Fixture& f = jammed(static_cast<int>(state.range(0)));
  Vec g;
  for (auto _ : state) benchmark::DoNotOptimize(f.pot.energy_gradient(f.cell, f.x, g));
  state.counters["contacts"] = static_cast<double>(f.pot.contacts(f.cell, f.x).size());
}

void BM_EnergyGradientTerms(benchmark::State& state) {
  const Fixture& f = jammed(static_cast<int>(state.range(0)));
  Vec g;
  std::vector<PairTerm> terms;
  for (auto _ : state) benchmark::DoNotOptimize(f.pot.energy_gradient(f.cell, f.x, g, terms));
}

void BM_EnergyGradientRows(benchmark::State& state) {
  const Fixture& f = jammed(static_cast<int>(state.range(0)));
  Vec g;
  std::vector<GaussNewtonRow> rows;
  for (auto _ : state) benchmark::DoNotOptimize(f.pot.energy_gradient_rows(f.cell, f.x, g, rows));
}

void BM_ClosestApproach(benchmark::State& state) {
  const Fixture& f = jammed(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(f.pot.closest_approach(f.cell, f.x, 1.2));
}

/// One minimization of the reference protocol: the jammed packing compressed by 1e-4,
/// relaxed by CG (or LM on the Gauss–Newton rows, as the fast protocols do).
void minimize_compressed(benchmark::State& state, MinimizerKind kind, bool gauss_newton) {
  const Fixture& f = jammed(static_cast<int>(state.range(0)));
  Cell c = f.cell;
  Vec x0 = f.x;
  rescale(f.pot.disks(), c, x0, f.pot.disks().phi(c.L) + 1e-4);
  MinimizeOptions opt;
  opt.gauss_newton = gauss_newton;
  PackingObjective obj(f.pot, c);
  std::int64_t evaluations = 0;
  for (auto _ : state) {
    Vec x = x0;
    evaluations += minimize(kind, obj, x, opt).evaluations;
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["evaluations"] = benchmark::Counter(static_cast<double>(evaluations), benchmark::Counter::kAvgIterations);
}

void BM_MinimizeCG(benchmark::State& state) { minimize_compressed(state, MinimizerKind::CG, false); }
void BM_MinimizeLM(benchmark::State& state) { minimize_compressed(state, MinimizerKind::LM, true); }

/// A whole enumeration trial (random start to analysed packing), per protocol.
void trial(benchmark::State& state, const char* name) {
  const int n = static_cast<int>(state.range(0));
  Potential pot(Disks::bidisperse(n));
  const ProtocolOptions protocol = ProtocolOptions::named(name);
  std::int64_t t = 0;
  for (auto _ : state) benchmark::DoNotOptimize(run_trial(pot, 0.0, protocol, 1, t++).phi_j);
}
void BM_TrialReference(benchmark::State& state) { trial(state, "reference"); }
void BM_TrialFast(benchmark::State& state) { trial(state, "fast"); }
void BM_TrialFastAdaptive(benchmark::State& state) { trial(state, "fast-adaptive"); }

}  // namespace

BENCHMARK(BM_EnergyGradient)->Arg(6)->Arg(10)->Arg(16)->Arg(32);
BENCHMARK(BM_EnergyGradientTerms)->Arg(6)->Arg(10)->Arg(16)->Arg(32);
BENCHMARK(BM_EnergyGradientRows)->Arg(6)->Arg(10)->Arg(16)->Arg(32);
BENCHMARK(BM_ClosestApproach)->Arg(6)->Arg(10)->Arg(16)->Arg(32);
BENCHMARK(BM_MinimizeCG)->Arg(6)->Arg(10)->Arg(16)->Arg(32);
BENCHMARK(BM_MinimizeLM)->Arg(6)->Arg(10)->Arg(16)->Arg(32);
BENCHMARK(BM_TrialReference)->Arg(6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrialFast)->Arg(6)->Arg(10)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TrialFastAdaptive)->Arg(6)->Arg(10)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
