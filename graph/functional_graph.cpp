#include "graph/functional_graph.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

namespace msfam::graph {

namespace {

void validate_dest(std::span<const StateId> dest) {
  const auto k = static_cast<StateId>(dest.size());
  for (std::size_t i = 0; i < dest.size(); ++i) {
    const StateId d = dest[i];
    if (d != kUnknownState && (d < 0 || d >= k))
      throw std::invalid_argument("dest[" + std::to_string(i) + "] = " + std::to_string(d) +
                                  " is out of range [0, " + std::to_string(k) +
                                  ") (and is not -1 = unknown)");
  }
}

}  // namespace

FunctionalAnalysis analyze_functional_graph(std::span<const StateId> dest) {
  validate_dest(dest);
  const std::size_t k = dest.size();
  FunctionalAnalysis a;
  a.orbit_of.assign(k, -1);
  a.transient.assign(k, -1);
  a.entry_position.assign(k, -1);

  // Iterative walk: follow dest from each unvisited state, pushing the states onto
  // `path`, until the walk meets (a) a state already finished, (b) a state on the current
  // path — a new cycle — or (c) an unknown destination. Then the path is resolved from its
  // end backwards, each state taking its successor's orbit and transient + 1. Every state
  // is pushed once: O(K).
  enum : std::uint8_t { kNew = 0, kOnPath = 1, kDone = 2 };
  std::vector<std::uint8_t> color(k, kNew);
  std::vector<std::int64_t> pos_in_path(k, 0);
  std::vector<std::vector<StateId>> cycles;  // in discovery order, map order
  std::vector<StateId> path;
  for (std::size_t s = 0; s < k; ++s) {
    if (color[s] != kNew) continue;
    path.clear();
    StateId u = static_cast<StateId>(s);
    while (u != kUnknownState && color[static_cast<std::size_t>(u)] == kNew) {
      color[static_cast<std::size_t>(u)] = kOnPath;
      pos_in_path[static_cast<std::size_t>(u)] = static_cast<std::int64_t>(path.size());
      path.push_back(u);
      u = dest[static_cast<std::size_t>(u)];
    }
    std::size_t tail_end = path.size();
    if (u != kUnknownState && color[static_cast<std::size_t>(u)] == kOnPath) {
      const auto first = static_cast<std::size_t>(pos_in_path[static_cast<std::size_t>(u)]);
      const auto id = static_cast<std::int64_t>(cycles.size());
      cycles.emplace_back(path.begin() + static_cast<std::ptrdiff_t>(first), path.end());
      for (std::size_t p = first; p < path.size(); ++p) {
        const auto v = static_cast<std::size_t>(path[p]);
        a.orbit_of[v] = id;
        a.transient[v] = 0;
        a.entry_position[v] = static_cast<std::int64_t>(p - first);
        color[v] = kDone;
      }
      tail_end = first;
    }
    for (std::size_t p = tail_end; p-- > 0;) {
      const auto v = static_cast<std::size_t>(path[p]);
      const StateId w = dest[v];
      if (w != kUnknownState && a.orbit_of[static_cast<std::size_t>(w)] >= 0) {
        const auto wi = static_cast<std::size_t>(w);
        a.orbit_of[v] = a.orbit_of[wi];
        a.transient[v] = a.transient[wi] + 1;
        a.entry_position[v] = a.entry_position[wi];
      }  // else: undetermined, stays -1
      color[v] = kDone;
    }
  }

  // Canonical rotation (smallest id first), basin sizes and γ_t^max per raw orbit.
  const std::size_t m = cycles.size();
  std::vector<std::int64_t> shift(m, 0), basin_size(m, 0), tmax(m, 0);
  for (std::size_t o = 0; o < m; ++o) {
    auto& c = cycles[o];
    const auto r = std::min_element(c.begin(), c.end()) - c.begin();
    std::rotate(c.begin(), c.begin() + r, c.end());
    shift[o] = r;
  }
  for (std::size_t i = 0; i < k; ++i) {
    const std::int64_t o = a.orbit_of[i];
    if (o < 0) {
      ++a.undetermined;
      continue;
    }
    const auto oi = static_cast<std::size_t>(o);
    const auto period = static_cast<std::int64_t>(cycles[oi].size());
    a.entry_position[i] = (a.entry_position[i] - shift[oi] + period) % period;
    ++basin_size[oi];
    tmax[oi] = std::max(tmax[oi], a.transient[i]);
  }

  // Sort orbits: largest basin first, ties by smallest state id (deterministic output).
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    if (basin_size[x] != basin_size[y]) return basin_size[x] > basin_size[y];
    return cycles[x].front() < cycles[y].front();
  });
  std::vector<std::int64_t> rank(m);
  a.orbits.resize(m);
  for (std::size_t r = 0; r < m; ++r) {
    const std::size_t o = order[r];
    rank[o] = static_cast<std::int64_t>(r);
    a.orbits[r].states = std::move(cycles[o]);
    a.orbits[r].basin_size = basin_size[o];
    a.orbits[r].transient_max = tmax[o];
  }
  for (auto& o : a.orbit_of)
    if (o >= 0) o = rank[static_cast<std::size_t>(o)];

  // Basins as CSR by counting sort over ascending state ids.
  a.basin_offsets.assign(m + 1, 0);
  for (std::size_t r = 0; r < m; ++r) a.basin_offsets[r + 1] = a.basin_offsets[r] + a.orbits[r].basin_size;
  a.basin_states.resize(static_cast<std::size_t>(a.basin_offsets[m]));
  std::vector<std::int64_t> fill(a.basin_offsets.begin(), a.basin_offsets.end() - 1);
  for (std::size_t i = 0; i < k; ++i) {
    const std::int64_t o = a.orbit_of[i];
    if (o >= 0) a.basin_states[static_cast<std::size_t>(fill[static_cast<std::size_t>(o)]++)] =
        static_cast<StateId>(i);
  }
  return a;
}

ContractionCurve contraction_curve(std::span<const StateId> dest,
                                   const FunctionalAnalysis& analysis,
                                   std::span<const StateId> starts, std::int64_t max_strain) {
  const std::size_t k = dest.size();
  if (analysis.transient.size() != k)
    throw std::invalid_argument("contraction_curve: analysis does not belong to this map");
  ContractionCurve curve;
  // last_seen[v] = the step at which v was last put into the current set (dedupe marker).
  std::vector<std::int64_t> last_seen(k, -1);
  std::vector<StateId> current, next;
  current.reserve(starts.size());
  for (const StateId s : starts) {
    if (s < 0 || static_cast<std::size_t>(s) >= k)
      throw std::invalid_argument("contraction_curve: start state " + std::to_string(s) +
                                  " out of range");
    if (last_seen[static_cast<std::size_t>(s)] != 0) {
      last_seen[static_cast<std::size_t>(s)] = 0;
      current.push_back(s);
    }
  }
  curve.starts = static_cast<std::int64_t>(current.size());
  curve.distinct.push_back(curve.starts);
  for (std::int64_t t = 0;; ++t) {
    if (max_strain >= 0) {
      if (t >= max_strain) break;
    } else {
      const bool all_on_cycles = std::all_of(current.begin(), current.end(), [&](StateId v) {
        return analysis.transient[static_cast<std::size_t>(v)] == 0;
      });
      if (all_on_cycles) break;  // includes the empty set
    }
    next.clear();
    for (const StateId v : current) {
      const StateId w = dest[static_cast<std::size_t>(v)];
      if (w == kUnknownState) continue;
      auto& seen = last_seen[static_cast<std::size_t>(w)];
      if (seen != t + 1) {
        seen = t + 1;
        next.push_back(w);
      }
    }
    std::swap(current, next);
    curve.distinct.push_back(static_cast<std::int64_t>(current.size()));
  }
  return curve;
}

}  // namespace msfam::graph
