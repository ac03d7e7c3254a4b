// bench_markov — see bench/markov/CMakeLists.txt. Run:
//   build/bench/markov/bench_markov --benchmark_min_time=1x   (one repetition each)
#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <benchmark/benchmark.h>

#include "markov/chain.hpp"
#include "markov/tapping.hpp"

namespace mk = msfam::markov;

// The default `msfam master tap` run (no file output), threads = state.range(0).
static void BM_TapDefault(benchmark::State& state) {
  const mk::TapModel model{mk::TapParams{}};
  const auto& p = model.params();
  double gap = 0;
  for (auto _ : state) {
    auto r = model.run(static_cast<int>(state.range(0)));
    gap = r.metrics.gap;
    benchmark::DoNotOptimize(r.phi.data());
  }
  const double steps = static_cast<double>(p.total_steps());
  state.counters["steps"] = steps;
  state.counters["gap"] = gap;
  state.counters["ns_per_step"] =
      benchmark::Counter(steps, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["ns_per_subdomain_step"] = benchmark::Counter(
      steps * p.subdomains, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_TapDefault)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same master equation written the obvious way: per step and subdomain an Eigen
// MatrixXd (m×m) times VectorXd, then Σ V P and −Σ P ln P with std::log; serial. Runs the
// first state.range(0) steps of the default protocol's first plateau (fixed λ).
static void BM_TapNaiveEigen(benchmark::State& state) {
  const mk::TapModel model{mk::TapParams{}};
  const auto& p = model.params();
  const int m = p.m, n = p.subdomains;
  std::vector<Eigen::MatrixXd> M(n);
  std::vector<Eigen::VectorXd> vol(n);
  for (int j = 0; j < n; ++j) {
    const auto s = model.step_matrix(j, p.lambda_min);
    M[j] = Eigen::Map<const Eigen::MatrixXd>(s.data(), m, m);
    vol[j].resize(m);
    for (int k = 0; k < m; ++k) vol[j][k] = model.volume(j, k);
  }
  const auto steps = state.range(0);
  for (auto _ : state) {
    std::vector<Eigen::VectorXd> P(n, Eigen::VectorXd::Zero(m)), Q(n);
    for (auto& v : P) v[0] = 1;
    double V = 0, H = 0;
    for (std::int64_t t = 0; t < steps; ++t) {
      V = H = 0;
      for (int j = 0; j < n; ++j) {
        Q[j].noalias() = M[j] * P[j];
        P[j].swap(Q[j]);
        V += vol[j].dot(P[j]);
        for (int k = 0; k < m; ++k)
          if (P[j][k] > 0) H -= P[j][k] * std::log(P[j][k]);
      }
    }
    benchmark::DoNotOptimize(V);
    benchmark::DoNotOptimize(H);
  }
  state.counters["ns_per_step"] = benchmark::Counter(
      static_cast<double>(steps), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["s_per_default_run"] = benchmark::Counter(
      static_cast<double>(steps) / static_cast<double>(p.total_steps()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_TapNaiveEigen)->Arg(5000)->Unit(benchmark::kMillisecond)->UseRealTime();

// 10^5 states, 10 transitions per row (ring, self-loop, 8 jumps within ±50 states):
// ~10^6 non-zeros after merging duplicates.
static const mk::Chain& big_chain() {
  static const mk::Chain c = mk::random_chain(100000, 8, 2026, 50);
  return c;
}

static void BM_ChainStep(benchmark::State& state) {
  const auto& c = big_chain();
  Eigen::VectorXd p = Eigen::VectorXd::Constant(c.states, 1.0 / static_cast<double>(c.states)), q;
  for (auto _ : state) {
    mk::chain_step(c, p, q, static_cast<int>(state.range(0)));
    p.swap(q);
    benchmark::DoNotOptimize(p.data());
  }
  state.counters["nonzeros"] = static_cast<double>(c.P.nonZeros());
}
BENCHMARK(BM_ChainStep)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

static void BM_ChainStationaryDirect(benchmark::State& state) {
  const auto& c = big_chain();
  double residual = 0;
  for (auto _ : state) {
    auto r = mk::stationary_direct(c);
    residual = r.residual;
    benchmark::DoNotOptimize(r.pi.data());
  }
  state.counters["nonzeros"] = static_cast<double>(c.P.nonZeros());
  state.counters["residual_l1"] = residual;
}
BENCHMARK(BM_ChainStationaryDirect)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// The 10^4-state chain of the test suite: direct solve and power iteration to 1e-14.
static void BM_Chain1e4(benchmark::State& state) {
  static const mk::Chain c = mk::random_chain(10000, 4, 11, 200);
  std::int64_t iters = 0;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      auto r = mk::stationary_direct(c);
      benchmark::DoNotOptimize(r.pi.data());
    } else {
      auto r = mk::stationary_power(c, 1e-14);
      iters = r.iterations;
      benchmark::DoNotOptimize(r.pi.data());
    }
  }
  state.counters["power_iterations"] = static_cast<double>(iters);
}
BENCHMARK(BM_Chain1e4)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

BENCHMARK_MAIN();
