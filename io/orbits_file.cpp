#include "io/orbits_file.hpp"

#include <charconv>
#include <numeric>
#include <sstream>

#include "io/cli.hpp"
#include "io/h5.hpp"
#include "sim/richness.hpp"

namespace msfam::io {

namespace {
/// RFC 4180 field: quoted (inner quotes doubled) when it holds a comma, quote or line break.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
/// Shortest decimal that reads back as the same double (std::to_chars).
std::string shortest(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}
/// A comment value on one line: line breaks become spaces.
std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}
}  // namespace

void write_orbit_table_csv(std::ostream& out, const graph::OrbitReport& r,
                           const OrbitTableProvenance& provenance) {
  const auto& f = r.functional;
  const std::int64_t starts = r.catalog_states;
  const std::int64_t in_basins =
      std::accumulate(r.orbit_basin_starts.begin(), r.orbit_basin_starts.end(), std::int64_t{0});
  for (const auto& [key, value] : provenance.comments) out << "# " << key << ": " << one_line(value) << '\n';
  out << "# n: " << r.n << '\n'
      << "# states: " << r.states << '\n'
      << "# starts: " << starts << '\n'
      << "# undetermined_starts: " << (starts - in_basins) << '\n'
      << "# orbits: " << f.orbits.size() << '\n';
  // Orbits not reached by any start yet: Chao1 over the orbits' basin_starts
  // (sim/richness.hpp; docs/methods.md §7, orbit tables from sampled starts).
  const sim::Richness seen = sim::richness(r.orbit_basin_starts);
  out << "# orbits_with_one_start: " << seen.f1 << '\n'
      << "# orbits_with_two_starts: " << seen.f2 << '\n'
      << "# chao1_orbits: " << shortest(seen.chao1) << '\n';
  out << "orbit,period,transient_max,mean_phi_j,basin_starts,starts,basin_size,mean_transient,states,"
         "start_selection\n";
  const std::string selection = csv_field(provenance.start_selection);
  for (std::size_t o = 0; o < f.orbits.size(); ++o) {
    std::ostringstream ids;
    for (std::size_t k = 0; k < f.orbits[o].states.size(); ++k) ids << (k ? " " : "") << f.orbits[o].states[k];
    std::ostringstream row;
    // Doubles in their shortest round-trip form: a reader gets the report's values exactly.
    row << o << ',' << f.orbits[o].period() << ',' << f.orbits[o].transient_max << ','
        << shortest(r.orbit_mean_phi_j[o]) << ',' << r.orbit_basin_starts[o] << ',' << starts << ','
        << f.orbits[o].basin_size << ',' << shortest(r.orbit_mean_transient[o]) << ',' << ids.str() << ',' << selection;
    out << row.str() << '\n';
  }
}

nlohmann::json orbit_report_json(const graph::OrbitReport& r) {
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

void write_orbits_file(const std::string& path, const nlohmann::json& parameters, const graph::OrbitReport& report) {
  H5Writer out(path);
  cli::write_provenance(out, "orbits", parameters);
  write_orbit_report(out, report);
  out.commit();
}

void write_orbit_report(H5Writer& out, const graph::OrbitReport& r) {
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

}  // namespace msfam::io
