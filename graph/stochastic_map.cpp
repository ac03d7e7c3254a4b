#include "graph/stochastic_map.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <utility>

#include <Eigen/Sparse>
#include <Eigen/UmfPackSupport>
#include <boost/graph/strong_components.hpp>
#include <boost/range/iterator_range.hpp>

#ifdef BOOST_RECURSIVE_DFS
#error "graph/: strong_components must run on Boost's iterative DFS (10^6-state maps)"
#endif

namespace msfam::graph {

TransitionCounts counts_from_functional(std::span<const StateId> dest) {
  TransitionCounts c;
  c.states = static_cast<std::int64_t>(dest.size());
  for (std::size_t i = 0; i < dest.size(); ++i) {
    if (dest[i] == kUnknownState) continue;
    c.from.push_back(static_cast<StateId>(i));
    c.to.push_back(dest[i]);
    c.count.push_back(1);
  }
  return c;
}

std::int64_t StochasticAnalysis::transient_states() const {
  return std::count(class_of.begin(), class_of.end(), std::int64_t{-1});
}

namespace {

void validate(const TransitionCounts& c) {
  if (c.states < 0) throw std::invalid_argument("transition counts: negative number of states");
  if (c.from.size() != c.to.size() || c.from.size() != c.count.size())
    throw std::invalid_argument("transition counts: from, to and count have different lengths (" +
                                std::to_string(c.from.size()) + ", " +
                                std::to_string(c.to.size()) + ", " +
                                std::to_string(c.count.size()) + ")");
  for (std::size_t e = 0; e < c.from.size(); ++e) {
    for (const StateId s : {c.from[e], c.to[e]})
      if (s < 0 || s >= c.states)
        throw std::invalid_argument("transition " + std::to_string(e) + ": state " +
                                    std::to_string(s) + " out of range [0, " +
                                    std::to_string(c.states) + ")");
    if (c.count[e] < 0)
      throw std::invalid_argument("transition " + std::to_string(e) + ": negative count " +
                                  std::to_string(c.count[e]));
  }
}

}  // namespace

TransitionGraph make_transition_graph(const TransitionCounts& counts) {
  validate(counts);
  const auto k = static_cast<std::size_t>(counts.states);
  // Sorted unique edges with summed counts (zero counts dropped), then probabilities.
  std::vector<std::size_t> order;
  order.reserve(counts.from.size());
  for (std::size_t e = 0; e < counts.from.size(); ++e)
    if (counts.count[e] > 0) order.push_back(e);
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return std::pair(counts.from[x], counts.to[x]) < std::pair(counts.from[y], counts.to[y]);
  });
  std::vector<std::pair<std::size_t, std::size_t>> edges;
  std::vector<TransitionEdge> props;
  std::vector<std::int64_t> out_total(k, 0);
  for (const std::size_t e : order) {
    const auto u = static_cast<std::size_t>(counts.from[e]);
    const auto v = static_cast<std::size_t>(counts.to[e]);
    out_total[u] += counts.count[e];
    if (!edges.empty() && edges.back() == std::pair(u, v)) {
      props.back().count += counts.count[e];
    } else {
      edges.emplace_back(u, v);
      props.push_back({counts.count[e], 0.0});
    }
  }
  for (std::size_t e = 0; e < edges.size(); ++e)
    props[e].probability = static_cast<double>(props[e].count) /
                           static_cast<double>(out_total[edges[e].first]);
  return TransitionGraph(boost::edges_are_sorted, edges.begin(), edges.end(), props.begin(), k);
}

StochasticAnalysis analyze_stochastic(const TransitionCounts& counts,
                                      const StochasticOptions& options) {
  const TransitionGraph g = make_transition_graph(counts);
  const auto k = static_cast<std::size_t>(counts.states);
  StochasticAnalysis a;
  a.states = counts.states;
  a.edges = static_cast<std::int64_t>(boost::num_edges(g));
  for (std::size_t i = 0; i < k; ++i)
    if (boost::out_degree(i, g) > 1) a.splitting = true;

  // SCCs (Boost.Graph, Tarjan on an iterative DFS).
  std::vector<std::size_t> comp(k, 0);
  a.components = static_cast<std::int64_t>(boost::strong_components(
      g, boost::make_iterator_property_map(comp.begin(), boost::get(boost::vertex_index, g))));
  a.component.assign(comp.begin(), comp.end());

  // Closed classes: SCCs with no edge leaving them.
  std::vector<std::uint8_t> leaves(static_cast<std::size_t>(a.components), 0);
  for (const auto e : boost::make_iterator_range(boost::edges(g))) {
    const std::size_t u = boost::source(e, g), v = boost::target(e, g);
    if (comp[u] != comp[v]) leaves[comp[u]] = 1;
  }
  std::vector<std::int64_t> class_of_comp(static_cast<std::size_t>(a.components), -1);
  a.class_of.assign(k, -1);
  for (std::size_t i = 0; i < k; ++i) {
    if (leaves[comp[i]]) continue;
    auto& c = class_of_comp[comp[i]];
    if (c < 0) {
      c = static_cast<std::int64_t>(a.classes.size());
      a.classes.emplace_back();
    }
    a.class_of[i] = c;
    a.classes[static_cast<std::size_t>(c)].states.push_back(static_cast<StateId>(i));
  }

  // Period of each closed class: BFS levels from its first state; the gcd of
  // level(u) + 1 − level(v) over the class's edges is the gcd of its cycle lengths.
  std::vector<std::int64_t> level(k, -1);
  std::vector<std::size_t> queue;
  for (auto& cls : a.classes) {
    const auto root = static_cast<std::size_t>(cls.states.front());
    if (boost::out_degree(root, g) == 0) {  // no observed outgoing transition
      cls.observed = false;
      cls.period = 0;
      continue;
    }
    queue.assign(1, root);
    level[root] = 0;
    std::int64_t p = 0;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const std::size_t u = queue[q];
      for (const auto e : boost::make_iterator_range(boost::out_edges(u, g))) {
        const std::size_t v = boost::target(e, g);
        if (level[v] < 0) {
          level[v] = level[u] + 1;
          queue.push_back(v);
        } else {
          p = std::gcd(p, std::abs(level[u] + 1 - level[v]));
        }
      }
    }
    cls.period = p;
  }

  if (!options.absorption) {
    a.message = "absorption not requested";
    return a;
  }
  const std::size_t nc = a.classes.size();
  if (static_cast<double>(k) * static_cast<double>(nc) >
      static_cast<double>(options.max_absorption_entries)) {
    a.message = "absorption not solved: " + std::to_string(k) + " states x " +
                std::to_string(nc) + " classes exceeds max_absorption_entries";
    return a;
  }

  // Absorbing-chain solve on the transient states.
  std::vector<std::int64_t> tidx(k, -1);
  std::size_t nt = 0;
  for (std::size_t i = 0; i < k; ++i)
    if (a.class_of[i] < 0) tidx[i] = static_cast<std::int64_t>(nt++);
  a.absorption.assign(k * nc, 0.0);
  a.expected_steps.assign(k, 0.0);
  for (std::size_t i = 0; i < k; ++i)
    if (a.class_of[i] >= 0) a.absorption[i * nc + static_cast<std::size_t>(a.class_of[i])] = 1.0;
  if (nt > 0) {
    using SpMat = Eigen::SparseMatrix<double>;
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(nt + boost::num_edges(g));
    Eigen::MatrixXd r = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(nt),
                                              static_cast<Eigen::Index>(nc));
    for (std::size_t i = 0; i < k; ++i) {
      if (tidx[i] < 0) continue;
      const auto ti = static_cast<int>(tidx[i]);
      trip.emplace_back(ti, ti, 1.0);
      for (const auto e : boost::make_iterator_range(boost::out_edges(i, g))) {
        const std::size_t j = boost::target(e, g);
        const double pij = g[e].probability;
        if (tidx[j] >= 0)
          trip.emplace_back(ti, static_cast<int>(tidx[j]), -pij);
        else
          r(ti, static_cast<Eigen::Index>(a.class_of[j])) += pij;
      }
    }
    SpMat m(static_cast<Eigen::Index>(nt), static_cast<Eigen::Index>(nt));
    m.setFromTriplets(trip.begin(), trip.end());
    m.makeCompressed();
    Eigen::UmfPackLU<SpMat> lu;
    lu.compute(m);
    if (lu.info() != Eigen::Success) {
      a.message = "absorption not solved: UMFPACK factorisation of I - Q failed";
      a.absorption.clear();
      a.expected_steps.clear();
      return a;
    }
    const Eigen::MatrixXd x = lu.solve(r);
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(nt));
    const Eigen::VectorXd tau = lu.solve(ones);
    a.residual = std::max(nc ? (m * x - r).cwiseAbs().maxCoeff() : 0.0,
                          (m * tau - ones).cwiseAbs().maxCoeff());
    for (std::size_t i = 0; i < k; ++i) {
      if (tidx[i] < 0) continue;
      const auto ti = static_cast<Eigen::Index>(tidx[i]);
      for (std::size_t c = 0; c < nc; ++c)
        a.absorption[i * nc + c] = x(ti, static_cast<Eigen::Index>(c));
      a.expected_steps[i] = tau(ti);
    }
  }
  for (std::size_t i = 0; i < k; ++i) {
    double s = 0.0;
    for (std::size_t c = 0; c < nc; ++c) s += a.absorption[i * nc + c];
    a.max_row_sum_error = std::max(a.max_row_sum_error, std::abs(s - 1.0));
  }
  a.absorption_solved = true;
  a.message = "absorption solved (UMFPACK) on " + std::to_string(nt) + " transient states";
  return a;
}

}  // namespace msfam::graph
