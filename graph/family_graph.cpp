#include "graph/family_graph.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace msfam::graph {

FamilyGraph::FamilyGraph(std::vector<Family> families)
    : families_(std::move(families)), g_(families_.size()), jump_trajectories_(families_.size()) {}

void FamilyGraph::add_event(const SwitchEvent& event) {
  const auto nf = families();
  for (const auto f : {event.from_family, event.to_family})
    if (f < 0 || f >= nf)
      throw std::invalid_argument("switch event: family " + std::to_string(f) +
                                  " out of range [0, " + std::to_string(nf) + ")");
  const auto u = static_cast<Graph::vertex_descriptor>(event.from_family);
  const auto v = static_cast<Graph::vertex_descriptor>(event.to_family);
  auto [e, found] = boost::edge(u, v, g_);
  if (!found) e = boost::add_edge(u, v, FamilyEdge{}, g_).first;
  if (event.type == SwitchType::jump) {
    ++g_[e].jumps;
    jump_trajectories_[static_cast<std::size_t>(event.to_family)].push_back(event.trajectory);
  } else {
    ++g_[e].kinks;
  }
}

std::int64_t FamilyGraph::edges() const { return static_cast<std::int64_t>(boost::num_edges(g_)); }

FamilyEdge FamilyGraph::events(std::int64_t from, std::int64_t to) const {
  if (from < 0 || to < 0 || from >= families() || to >= families()) return {};
  const auto [e, found] = boost::edge(static_cast<Graph::vertex_descriptor>(from),
                                      static_cast<Graph::vertex_descriptor>(to), g_);
  return found ? g_[e] : FamilyEdge{};
}

std::vector<FamilyInflow> FamilyGraph::inflow() const {
  std::vector<FamilyInflow> out(families_.size());
  for (std::size_t f = 0; f < families_.size(); ++f) {
    auto& r = out[f];
    r.length = families_[f].length();
    r.mean_phi_j = families_[f].mean_phi_j;
    for (const auto e : boost::make_iterator_range(boost::in_edges(f, g_))) {
      r.jump_events += g_[e].jumps;
      r.kink_events += g_[e].kinks;
    }
    auto t = jump_trajectories_[f];
    std::sort(t.begin(), t.end());
    r.trajectories = std::unique(t.begin(), t.end()) - t.begin();
    r.per_unit_length = r.length > 0.0 ? static_cast<double>(r.trajectories) / r.length
                                       : std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

double pearson_correlation(std::span<const double> x, std::span<const double> y) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (x.size() != y.size()) throw std::invalid_argument("pearson_correlation: sizes differ");
  double n = 0, sx = 0, sy = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isnan(x[i]) && !std::isnan(y[i])) {
      n += 1;
      sx += x[i];
      sy += y[i];
    }
  if (n < 2) return nan;
  const double mx = sx / n, my = sy / n;
  double cxx = 0, cyy = 0, cxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isnan(x[i]) && !std::isnan(y[i])) {
      cxx += (x[i] - mx) * (x[i] - mx);
      cyy += (y[i] - my) * (y[i] - my);
      cxy += (x[i] - mx) * (y[i] - my);
    }
  if (cxx == 0 || cyy == 0) return nan;
  return cxy / std::sqrt(cxx * cyy);
}

}  // namespace msfam::graph
