#include "graph/orbit_report.hpp"

#include <algorithm>
#include <chrono>
#include <sstream>

#include <fmt/core.h>

namespace msfam::graph {

namespace {

bool shows_splitting(const TransitionMap& map) {
  std::vector<StateId> first(static_cast<std::size_t>(map.states()), kUnknownState);
  const auto& t = map.transitions;
  for (std::size_t e = 0; e < t.from.size(); ++e) {
    if (t.count[e] <= 0) continue;
    auto& f = first[static_cast<std::size_t>(t.from[e])];
    if (f == kUnknownState)
      f = t.to[e];
    else if (f != t.to[e])
      return true;
  }
  return false;
}

double mean_over(std::span<const StateId> ids, const std::vector<double>& values) {
  if (ids.empty()) return 0.0;
  double s = 0.0;
  for (const StateId i : ids) s += values[static_cast<std::size_t>(i)];
  return s / static_cast<double>(ids.size());
}

std::string state_list(std::span<const StateId> ids, std::size_t limit) {
  std::string s;
  for (std::size_t i = 0; i < ids.size() && i < limit; ++i) {
    if (i) s += ' ';
    s += std::to_string(ids[i]);
  }
  if (ids.size() > limit) s += fmt::format(" ... ({} more)", ids.size() - limit);
  return s;
}

}  // namespace

OrbitReport make_orbit_report(const TransitionMap& map, const OrbitReportOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  map.validate();
  OrbitReport r;
  r.n = map.n;
  r.states = map.states();
  r.catalog_states = map.catalog_states;
  r.repeats = map.repeats;
  r.dest = map.dest;
  r.phi_j = map.phi_j;
  r.functional = analyze_functional_graph(r.dest);
  const auto& f = r.functional;
  const std::size_t m = f.orbits.size();
  r.orbit_mean_phi_j.resize(m);
  r.orbit_basin_starts.assign(m, 0);
  r.orbit_mean_transient.resize(m);
  for (std::size_t o = 0; o < m; ++o) {
    r.orbit_mean_phi_j[o] = mean_over(f.orbits[o].states, r.phi_j);
    double st = 0.0;
    for (const StateId i : f.basin(o)) {
      st += static_cast<double>(f.transient[static_cast<std::size_t>(i)]);
      if (i < r.catalog_states) ++r.orbit_basin_starts[o];
    }
    r.orbit_mean_transient[o] = f.orbits[o].basin_size ? st / static_cast<double>(f.orbits[o].basin_size) : 0.0;
  }
  const auto starts = map.starts();
  r.contraction = contraction_curve(r.dest, f, starts, options.contraction_max_strain);

  r.has_classes = options.classes == ClassesMode::always ||
                  (options.classes == ClassesMode::automatic && !map.transitions.from.empty() &&
                   (map.repeats > 1 || shows_splitting(map)));
  if (r.has_classes) {
    r.stochastic = analyze_stochastic(map.transitions, options.stochastic);
    const auto& s = r.stochastic;
    const std::size_t nc = s.classes.size();
    r.class_mean_phi_j.resize(nc);
    r.class_start_probability.assign(nc, 0.0);
    for (std::size_t c = 0; c < nc; ++c) r.class_mean_phi_j[c] = mean_over(s.classes[c].states, r.phi_j);
    if (s.absorption_solved && !starts.empty()) {
      for (const StateId i : starts)
        for (std::size_t c = 0; c < nc; ++c) r.class_start_probability[c] += s.absorption_at(i, c);
      for (auto& p : r.class_start_probability) p /= static_cast<double>(starts.size());
    }
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string report_table(const OrbitReport& r) {
  const auto& f = r.functional;
  std::ostringstream o;
  o << fmt::format("N = {}, K = {} states ({} from the catalog), {} periodic orbit{}, {} undetermined state{}\n",
                   r.n, r.states, r.catalog_states, f.orbits.size(), f.orbits.size() == 1 ? "" : "s",
                   f.undetermined, f.undetermined == 1 ? "" : "s");
  o << "γ_t^max = longest transient in the basin (strain units); T = period; <φ_J> over the orbit's states;\n"
       "basin = states that reach the orbit, orbit included; starts = catalog states in the basin\n\n";
  o << fmt::format("{:>5} {:>6} {:>6} {:>8} {:>10} {:>8} {:>8} {:>11}  {}\n", "orbit", "N",
                   "T", "γ_t^max", "<φ_J>", "basin", "starts", "<transient>", "states");
  for (std::size_t k = 0; k < f.orbits.size(); ++k) {
    const auto& orb = f.orbits[k];
    o << fmt::format("{:>5} {:>6} {:>6} {:>8} {:>10.6f} {:>8} {:>8} {:>11.3f}  {}\n", k, r.n,
                     orb.period(), orb.transient_max, r.orbit_mean_phi_j[k], orb.basin_size,
                     r.orbit_basin_starts[k], r.orbit_mean_transient[k], state_list(orb.states, 12));
  }
  o << "\nbasins:\n";
  for (std::size_t k = 0; k < f.orbits.size(); ++k) {
    const double frac = r.catalog_states ? static_cast<double>(r.orbit_basin_starts[k]) / static_cast<double>(r.catalog_states) : 0.0;
    o << fmt::format("  orbit {}: {} states, {:.1f}% of starts: {}\n", k, f.orbits[k].basin_size,
                     100.0 * frac, state_list(f.basin(k), 30));
  }
  if (f.undetermined) o << fmt::format("  undetermined (reach a state with unknown destination): {}\n", f.undetermined);
  o << "\ncontraction (distinct states after γ = 0, 1, 2, ... of " << r.contraction.starts << " starts):";
  for (std::size_t t = 0; t < r.contraction.distinct.size() && t < 40; ++t) o << ' ' << r.contraction.distinct[t];
  if (r.contraction.distinct.size() > 40) o << " ...";
  o << '\n';
  if (r.has_classes) {
    const auto& s = r.stochastic;
    o << fmt::format("\nstochastic map: {} observed transitions, {} SCCs, {} closed classes, {} transient states{}\n",
                     s.edges, s.components, s.classes.size(), s.transient_states(),
                     s.splitting ? " (splitting)" : "");
    if (s.splitting || r.repeats > 1)
      o << "  (the orbit table above follows /map/dest only; with splitting the attractors are\n"
           "   the closed classes of the observed transitions below)\n";
    o << fmt::format("{:>5} {:>6} {:>6} {:>10} {:>12}  {}\n", "class", "size", "period", "<φ_J>",
                     "P(start→)", "states");
    for (std::size_t c = 0; c < s.classes.size(); ++c) {
      const auto& cl = s.classes[c];
      o << fmt::format("{:>5} {:>6} {:>6} {:>10.6f} {:>12.6f}  {}{}\n", c, cl.states.size(), cl.period,
                       r.class_mean_phi_j[c], r.class_start_probability[c], state_list(cl.states, 12),
                       cl.observed ? "" : "  (no transition observed from it)");
    }
    o << "  " << s.message << fmt::format(" (residual {:.1e})\n", s.residual);
  }
  return o.str();
}

}  // namespace msfam::graph
