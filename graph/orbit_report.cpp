#include "graph/orbit_report.hpp"

#include <algorithm>
#include <chrono>
#include <sstream>

#include <fmt/core.h>

#include "io/h5.hpp"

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

nlohmann::json report_json(const OrbitReport& r) {
  using nlohmann::json;
  const auto& f = r.functional;
  json orbits = json::array();
  for (std::size_t o = 0; o < f.orbits.size(); ++o) {
    orbits.push_back({{"period", f.orbits[o].period()},
                      {"transient_max", f.orbits[o].transient_max},
                      {"mean_phi_j", r.orbit_mean_phi_j[o]},
                      {"basin_size", f.orbits[o].basin_size},
                      {"basin_starts", r.orbit_basin_starts[o]},
                      {"mean_transient", r.orbit_mean_transient[o]},
                      {"states", f.orbits[o].states}});
  }
  json j = {{"n", r.n},
            {"states", r.states},
            {"catalog_states", r.catalog_states},
            {"repeats", r.repeats},
            {"undetermined", f.undetermined},
            {"orbits", orbits},
            {"contraction", {{"starts", r.contraction.starts}, {"distinct", r.contraction.distinct}}}};
  if (r.has_classes) {
    const auto& s = r.stochastic;
    json classes = json::array();
    for (std::size_t c = 0; c < s.classes.size(); ++c)
      classes.push_back({{"size", static_cast<std::int64_t>(s.classes[c].states.size())},
                         {"period", s.classes[c].period},
                         {"observed", s.classes[c].observed},
                         {"mean_phi_j", r.class_mean_phi_j[c]},
                         {"start_probability", r.class_start_probability[c]},
                         {"states", s.classes[c].states}});
    j["classes"] = {{"components", s.components},
                    {"edges", s.edges},
                    {"splitting", s.splitting},
                    {"transient_states", s.transient_states()},
                    {"absorption_solved", s.absorption_solved},
                    {"residual", s.residual},
                    {"message", s.message},
                    {"closed", classes}};
  }
  return j;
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

void write_report(io::H5Writer& out, const OrbitReport& r) {
  const auto& f = r.functional;
  const std::size_t m = f.orbits.size();
  std::vector<std::int64_t> period(m), tmax(m), basin(m), offsets(m + 1, 0), states;
  for (std::size_t k = 0; k < m; ++k) {
    period[k] = f.orbits[k].period();
    tmax[k] = f.orbits[k].transient_max;
    basin[k] = f.orbits[k].basin_size;
    states.insert(states.end(), f.orbits[k].states.begin(), f.orbits[k].states.end());
    offsets[k + 1] = static_cast<std::int64_t>(states.size());
  }
  out.attr("/", "n", r.n);
  out.attr("/", "states", r.states);
  out.attr("/", "catalog_states", r.catalog_states);
  out.attr("/", "repeats", r.repeats);
  out.attr("/", "orbits", static_cast<std::int64_t>(m));
  out.attr("/", "undetermined", f.undetermined);
  out.write("/orbits/period", period);
  out.write("/orbits/transient_max", tmax);
  out.write("/orbits/mean_phi_j", r.orbit_mean_phi_j);
  out.write("/orbits/basin_size", basin);
  out.write("/orbits/basin_starts", r.orbit_basin_starts);
  out.write("/orbits/mean_transient", r.orbit_mean_transient);
  out.write("/orbits/state_offsets", offsets);
  out.write("/orbits/states", states);
  out.write("/orbits/basin_offsets", f.basin_offsets);
  out.write("/orbits/basin_states", f.basin_states);
  out.write("/states/dest", r.dest);
  out.write("/states/phi_j", r.phi_j);
  out.write("/states/orbit", f.orbit_of);
  out.write("/states/transient", f.transient);
  out.write("/states/entry_position", f.entry_position);
  std::vector<std::int64_t> strain(r.contraction.distinct.size());
  std::vector<double> fraction(strain.size());
  for (std::size_t t = 0; t < strain.size(); ++t) {
    strain[t] = static_cast<std::int64_t>(t);
    fraction[t] = r.contraction.starts ? static_cast<double>(r.contraction.distinct[t]) / static_cast<double>(r.contraction.starts) : 0.0;
  }
  out.write("/contraction/strain", strain);
  out.write("/contraction/distinct", r.contraction.distinct);
  out.write("/contraction/fraction", fraction);
  out.attr("/contraction", "starts", r.contraction.starts);
  if (r.has_classes) {
    const auto& s = r.stochastic;
    const std::size_t nc = s.classes.size();
    std::vector<std::int64_t> size(nc), cperiod(nc), coff(nc + 1, 0), cstates;
    std::vector<std::uint8_t> observed(nc);
    for (std::size_t c = 0; c < nc; ++c) {
      size[c] = static_cast<std::int64_t>(s.classes[c].states.size());
      cperiod[c] = s.classes[c].period;
      observed[c] = s.classes[c].observed ? 1 : 0;
      cstates.insert(cstates.end(), s.classes[c].states.begin(), s.classes[c].states.end());
      coff[c + 1] = static_cast<std::int64_t>(cstates.size());
    }
    out.write("/classes/component", s.component);
    out.write("/classes/class_of", s.class_of);
    out.write("/classes/size", size);
    out.write("/classes/period", cperiod);
    out.write("/classes/observed", observed);
    out.write("/classes/mean_phi_j", r.class_mean_phi_j);
    out.write("/classes/start_probability", r.class_start_probability);
    out.write("/classes/state_offsets", coff);
    out.write("/classes/states", cstates);
    out.attr("/classes", "components", s.components);
    out.attr("/classes", "absorption_solved", static_cast<std::int64_t>(s.absorption_solved));
    out.attr("/classes", "residual", s.residual);
    out.attr("/classes", "message", s.message);
    if (s.absorption_solved) {
      out.write("/classes/absorption", s.absorption,
                {static_cast<hsize_t>(r.states), static_cast<hsize_t>(nc)});
      out.write("/classes/expected_steps", s.expected_steps);
    }
  }
}

}  // namespace msfam::graph
