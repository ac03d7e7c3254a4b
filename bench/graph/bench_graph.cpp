// Speed of the graph/ algorithms at 10^5 .. 10^6 states (the goal: a
// 10^6-state functional graph analysed in seconds). Run:
//   build-graph/bench/graph/bench_graph --benchmark_min_time=1
// Map shapes:
//   uniform     — dest uniform at random: transients and cycles ~ sqrt(K);
//   contracting — like the physics (docs/methods.md §5): a few short planted cycles, every other
//                 state maps to one of the 5 states before it (in shuffled labels), so
//                 trees are deep and narrow;
//   path        — 0 -> 1 -> ... -> K-1 -> K-1, the worst case for a recursive walk.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "graph/functional_graph.hpp"
#include "graph/orbit_report.hpp"
#include "graph/stochastic_map.hpp"

namespace {

using msfam::graph::StateId;

std::vector<StateId> relabel(const std::vector<StateId>& d, std::mt19937_64& rng) {
  std::vector<StateId> perm(d.size()), out(d.size());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  for (std::size_t i = 0; i < d.size(); ++i)
    out[static_cast<std::size_t>(perm[i])] = perm[static_cast<std::size_t>(d[i])];
  return out;
}

std::vector<StateId> make_map(const std::string& shape, std::int64_t k) {
  std::mt19937_64 rng(12345);
  std::vector<StateId> d(static_cast<std::size_t>(k));
  if (shape == "uniform") {
    std::uniform_int_distribution<StateId> pick(0, k - 1);
    for (auto& x : d) x = pick(rng);
    return d;
  }
  if (shape == "path") {
    for (StateId i = 0; i < k; ++i) d[static_cast<std::size_t>(i)] = std::min(i + 1, k - 1);
    return d;
  }
  // contracting: cycles of periods 1, 2, 3 on states 0..5, trees behind them.
  const StateId planted[] = {0, 2, 1, 4, 5, 3};
  for (StateId i = 0; i < 6; ++i) d[static_cast<std::size_t>(i)] = planted[i];
  for (StateId i = 6; i < k; ++i) {
    std::uniform_int_distribution<StateId> back(std::max<StateId>(0, i - 5), i - 1);
    d[static_cast<std::size_t>(i)] = back(rng);
  }
  return relabel(d, rng);
}

void functional(benchmark::State& state, const std::string& shape) {
  const auto d = make_map(shape, state.range(0));
  for (auto _ : state) {
    auto a = msfam::graph::analyze_functional_graph(d);
    benchmark::DoNotOptimize(a.orbits.data());
    state.counters["orbits"] = static_cast<double>(a.orbits.size());
    std::int64_t tmax = 0;
    for (const auto& o : a.orbits) tmax = std::max(tmax, o.transient_max);
    state.counters["max_transient"] = static_cast<double>(tmax);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void contraction(benchmark::State& state, const std::string& shape) {
  const auto d = make_map(shape, state.range(0));
  const auto a = msfam::graph::analyze_functional_graph(d);
  std::vector<StateId> starts(d.size());
  std::iota(starts.begin(), starts.end(), 0);
  for (auto _ : state) {
    auto c = msfam::graph::contraction_curve(d, a, starts);
    benchmark::DoNotOptimize(c.distinct.data());
    state.counters["curve_length"] = static_cast<double>(c.distinct.size());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// Noisy version of a map: each state keeps its destination (weight 8), may skip one
// step ahead (dest of dest, weight 1), and 1% of the states also jump to the destination
// of a random state (weight 1) — splitting that mixes the basins while keeping the
// contracting structure, so there are many transient states and a few closed classes.
msfam::graph::TransitionCounts noisy(const std::string& shape, std::int64_t k) {
  const auto d = make_map(shape, k);
  std::mt19937_64 rng(777);
  std::uniform_int_distribution<StateId> pick(0, k - 1);
  std::bernoulli_distribution jump(0.01);
  msfam::graph::TransitionCounts c;
  c.states = k;
  auto add = [&](StateId f, StateId t, std::int64_t n) {
    c.from.push_back(f);
    c.to.push_back(t);
    c.count.push_back(n);
  };
  for (StateId i = 0; i < k; ++i) {
    const StateId j = d[static_cast<std::size_t>(i)];
    add(i, j, 8);
    add(i, d[static_cast<std::size_t>(j)], 1);
    if (jump(rng)) add(i, d[static_cast<std::size_t>(pick(rng))], 1);
  }
  return c;
}

void stochastic(benchmark::State& state, const std::string& shape, bool absorption) {
  const auto c = noisy(shape, state.range(0));
  for (auto _ : state) {
    auto a = msfam::graph::analyze_stochastic(c, {.absorption = absorption});
    benchmark::DoNotOptimize(a.component.data());
    state.counters["sccs"] = static_cast<double>(a.components);
    state.counters["closed"] = static_cast<double>(a.classes.size());
    state.counters["transient"] = static_cast<double>(a.transient_states());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// Deterministic map read as counts: SCCs on a functional graph, absorption of every
// state into its orbit (tests the UMFPACK solve with many classes).
void stochastic_functional(benchmark::State& state, const std::string& shape) {
  const auto d = make_map(shape, state.range(0));
  const auto c = msfam::graph::counts_from_functional(d);
  for (auto _ : state) {
    auto a = msfam::graph::analyze_stochastic(c);
    benchmark::DoNotOptimize(a.component.data());
    state.counters["closed"] = static_cast<double>(a.classes.size());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void report(benchmark::State& state) {
  msfam::graph::TransitionMap m;
  m.n = 20;
  m.dest = make_map("contracting", state.range(0));
  m.phi_j.assign(m.dest.size(), 0.84);
  m.catalog_states = m.states();
  m.transitions = msfam::graph::counts_from_functional(m.dest);
  for (auto _ : state) {
    auto r = msfam::graph::make_orbit_report(m);
    benchmark::DoNotOptimize(r.orbit_mean_phi_j.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

constexpr std::int64_t kMillion = 1'000'000;

BENCHMARK_CAPTURE(functional, uniform, std::string("uniform"))->Arg(kMillion)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(functional, contracting, std::string("contracting"))->Arg(kMillion)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(functional, path, std::string("path"))->Arg(kMillion)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(contraction, uniform, std::string("uniform"))->Arg(kMillion)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(contraction, contracting, std::string("contracting"))->Arg(kMillion)->Unit(benchmark::kMillisecond);
BENCHMARK(report)->Arg(kMillion)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(stochastic, scc_only_contracting, std::string("contracting"), false)->Arg(kMillion)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(stochastic, absorption_contracting, std::string("contracting"), true)->Arg(100'000)->Arg(kMillion)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(stochastic_functional, contracting, std::string("contracting"))->Arg(kMillion)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
