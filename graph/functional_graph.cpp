#include "graph/functional_graph.hpp"

#include <algorithm>
#include <limits>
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

namespace {

// Range minimum over a fixed array (iterative segment tree, 2n ints).
class RangeMin {
 public:
  explicit RangeMin(const std::vector<std::int64_t>& v) : n_(v.size()), t_(2 * v.size()) {
    for (std::size_t i = 0; i < n_; ++i) t_[n_ + i] = v[i];
    for (std::size_t i = n_; i-- > 1;) t_[i] = std::min(t_[2 * i], t_[2 * i + 1]);
  }
  /// min of v[lo .. hi] (inclusive), lo <= hi.
  [[nodiscard]] std::int64_t query(std::size_t lo, std::size_t hi) const {
    std::int64_t m = std::numeric_limits<std::int64_t>::max();
    for (lo += n_, hi += n_ + 1; lo < hi; lo >>= 1, hi >>= 1) {
      if (lo & 1) m = std::min(m, t_[lo++]);
      if (hi & 1) m = std::min(m, t_[--hi]);
    }
    return m;
  }

 private:
  std::size_t n_;
  std::vector<std::int64_t> t_;
};

}  // namespace

ContractionCurve contraction_curve(std::span<const StateId> dest,
                                   const FunctionalAnalysis& analysis,
                                   std::span<const StateId> starts, std::int64_t max_strain) {
  // Not by iterating the set (that costs Σ_t distinct[t], quadratic for deep trees) but by
  // counting when trajectories merge. Start s sits at time t on the tree vertex f^t(s)
  // while t < d_s (d_s = its transient) and on its orbit at phase (p_s + t) mod T from
  // t = d_s on, with p_s = entry_s − d_s. Hence:
  // - on the orbits, two starts coincide from max(d_s, d_s') on iff they share orbit and
  //   phase class p: each (orbit, p) counts 1 from the smallest d_s in it;
  // - in the trees (the in-forest rooted at the cycle states), two starts can only meet
  //   while in the tree if d_s = d_s' (vertex depth = d − t); starts of one depth layer
  //   sorted in preorder have contiguous groups of common t-th ancestors, so the layer's
  //   count at time t is its size minus the adjacent pairs merged by t. Adjacent pair
  //   (a, b) merges at t = d − depth(lca(a, b)), and depth(lca) = min depth over preorder
  //   positions (pre(a), pre(b)] − 1 (a range-minimum query).
  // Undetermined starts are the same with the forest rooted at the states of unknown
  // destination: they are counted through t = depth (the root is still visited) and drop
  // out after. Every contribution is an interval in t: a difference array sums them.
  // O(K log K) time (the range minima), O(K) memory, no recursion.
  const std::size_t k = dest.size();
  if (analysis.transient.size() != k)
    throw std::invalid_argument("contraction_curve: analysis does not belong to this map");
  std::vector<std::uint8_t> is_start(k, 0);
  for (const StateId s : starts) {
    if (s < 0 || static_cast<std::size_t>(s) >= k)
      throw std::invalid_argument("contraction_curve: start state " + std::to_string(s) +
                                  " out of range");
    is_start[static_cast<std::size_t>(s)] = 1;
  }
  ContractionCurve curve;
  curve.starts = std::count(is_start.begin(), is_start.end(), std::uint8_t{1});

  // In-forest: roots are the cycle states and the states with unknown destination.
  auto is_root = [&](std::size_t v) {
    return analysis.transient[v] == 0 || dest[v] == kUnknownState;
  };
  std::vector<std::int64_t> child_offset(k + 1, 0);
  for (std::size_t v = 0; v < k; ++v)
    if (!is_root(v)) ++child_offset[static_cast<std::size_t>(dest[v]) + 1];
  for (std::size_t v = 0; v < k; ++v) child_offset[v + 1] += child_offset[v];
  std::vector<StateId> children(static_cast<std::size_t>(child_offset[k]));
  {
    std::vector<std::int64_t> fill(child_offset.begin(), child_offset.end() - 1);
    for (std::size_t v = 0; v < k; ++v)
      if (!is_root(v))
        children[static_cast<std::size_t>(fill[static_cast<std::size_t>(dest[v])]++)] =
            static_cast<StateId>(v);
  }
  std::vector<std::int64_t> depth(k, 0), pre(k, 0), depth_by_pre(k, 0);
  std::vector<StateId> order;  // states in preorder
  order.reserve(k);
  std::vector<StateId> stack;
  for (std::size_t r = 0; r < k; ++r) {
    if (!is_root(r)) continue;
    stack.assign(1, static_cast<StateId>(r));
    depth[r] = 0;
    while (!stack.empty()) {
      const auto u = static_cast<std::size_t>(stack.back());
      stack.pop_back();
      pre[u] = static_cast<std::int64_t>(order.size());
      depth_by_pre[order.size()] = depth[u];
      order.push_back(static_cast<StateId>(u));
      for (auto c = child_offset[u]; c < child_offset[u + 1]; ++c) {
        const auto w = static_cast<std::size_t>(children[static_cast<std::size_t>(c)]);
        depth[w] = depth[u] + 1;
        stack.push_back(static_cast<StateId>(w));
      }
    }
  }
  // Every state lies in exactly one tree: a state that is neither a root nor below one
  // would be on a cycle, i.e. a root.
  if (order.size() != k) throw std::logic_error("contraction_curve: forest does not cover the map");

  // Length of the curve: the last start to settle (on its orbit, or gone).
  std::int64_t t_end = 0;
  for (std::size_t v = 0; v < k; ++v) {
    if (!is_start[v]) continue;
    t_end = std::max(t_end, analysis.orbit_of[v] >= 0 ? depth[v] : depth[v] + 1);
  }
  const std::int64_t len = (max_strain >= 0 ? max_strain : t_end) + 1;
  std::vector<std::int64_t> diff(static_cast<std::size_t>(std::max(len, t_end + 1)) + 2, 0);
  auto add = [&](std::int64_t lo, std::int64_t hi_exclusive, std::int64_t x) {
    hi_exclusive = std::min<std::int64_t>(hi_exclusive, static_cast<std::int64_t>(diff.size()) - 1);
    if (lo >= hi_exclusive) return;
    diff[static_cast<std::size_t>(lo)] += x;
    diff[static_cast<std::size_t>(hi_exclusive)] -= x;
  };
  const std::int64_t forever = static_cast<std::int64_t>(diff.size()) - 1;

  // Orbit part: smallest transient per (orbit, phase class).
  std::vector<std::int64_t> orbit_offset(analysis.orbits.size() + 1, 0);
  for (std::size_t o = 0; o < analysis.orbits.size(); ++o)
    orbit_offset[o + 1] = orbit_offset[o] + analysis.orbits[o].period();
  const std::int64_t unset = std::numeric_limits<std::int64_t>::max();
  std::vector<std::int64_t> min_d(static_cast<std::size_t>(orbit_offset.back()), unset);
  for (std::size_t v = 0; v < k; ++v) {
    const std::int64_t o = analysis.orbit_of[v];
    if (!is_start[v] || o < 0) continue;
    const std::int64_t period = analysis.orbits[static_cast<std::size_t>(o)].period();
    const std::int64_t phase =
        ((analysis.entry_position[v] - analysis.transient[v]) % period + period) % period;
    auto& m = min_d[static_cast<std::size_t>(orbit_offset[static_cast<std::size_t>(o)] + phase)];
    m = std::min(m, analysis.transient[v]);
  }
  for (const auto m : min_d)
    if (m != unset) add(m, forever, 1);

  // Tree part: layers keyed by (determined?, depth), members in preorder.
  // Determined layer L >= 1 is counted on [0, L); undetermined layer L >= 0 on [0, L].
  const std::int64_t max_depth = k ? *std::max_element(depth.begin(), depth.end()) : 0;
  const auto layers = static_cast<std::size_t>(2 * (max_depth + 1));
  auto layer_of = [&](std::size_t v) -> std::int64_t {
    if (analysis.orbit_of[v] >= 0) return depth[v] == 0 ? -1 : 2 * depth[v];
    return 2 * depth[v] + 1;
  };
  std::vector<std::int64_t> layer_offset(layers + 1, 0);
  for (std::size_t v = 0; v < k; ++v)
    if (is_start[v] && layer_of(v) >= 0) ++layer_offset[static_cast<std::size_t>(layer_of(v)) + 1];
  for (std::size_t l = 0; l < layers; ++l) layer_offset[l + 1] += layer_offset[l];
  std::vector<StateId> members(static_cast<std::size_t>(layer_offset[layers]));
  {
    std::vector<std::int64_t> fill(layer_offset.begin(), layer_offset.end() - 1);
    for (const StateId v : order) {
      const auto vi = static_cast<std::size_t>(v);
      if (is_start[vi] && layer_of(vi) >= 0)
        members[static_cast<std::size_t>(fill[static_cast<std::size_t>(layer_of(vi))]++)] = v;
    }
  }
  const RangeMin rmq(depth_by_pre);
  for (std::size_t l = 0; l < layers; ++l) {
    const auto b = static_cast<std::size_t>(layer_offset[l]);
    const auto e = static_cast<std::size_t>(layer_offset[l + 1]);
    if (b == e) continue;
    const auto depth_l = static_cast<std::int64_t>(l / 2);
    const bool undetermined = (l % 2) == 1;
    const std::int64_t end = undetermined ? depth_l + 1 : depth_l;  // exclusive
    add(0, end, static_cast<std::int64_t>(e - b));
    for (std::size_t i = b + 1; i < e; ++i) {
      const auto pa = static_cast<std::size_t>(pre[static_cast<std::size_t>(members[i - 1])]);
      const auto pb = static_cast<std::size_t>(pre[static_cast<std::size_t>(members[i])]);
      const std::int64_t lca_depth = rmq.query(pa + 1, pb) - 1;  // -1: different trees
      add(depth_l - lca_depth, end, -1);
    }
  }

  curve.distinct.resize(static_cast<std::size_t>(len));
  std::int64_t run = 0;
  for (std::size_t t = 0; t < curve.distinct.size(); ++t) {
    run += diff[t];
    curve.distinct[t] = run;
  }
  return curve;
}

}  // namespace msfam::graph
