#pragma once
// Orbits files of `msfam orbits` (data/schema/orbits.md) and the `--json` summary of the
// same report: the owner of that format. The report itself is graph::make_orbit_report.
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "graph/orbit_report.hpp"

namespace msfam::io {

class H5Writer;

/// The report as the `--json` summary of `msfam orbits`.
[[nodiscard]] nlohmann::json orbit_report_json(const graph::OrbitReport& report);

/// Writes the report's datasets and attributes (data/schema/orbits.md); the caller adds the
/// provenance attributes.
void write_orbit_report(H5Writer& out, const graph::OrbitReport& report);

/// Where an orbit table came from: written as `# key: value` comment lines above the header
/// of the CSV (map file, the commands that made it, the version), and the one free-text
/// column `start_selection` (how the start states were chosen), repeated on every row.
struct OrbitTableProvenance {
  std::vector<std::pair<std::string, std::string>> comments;
  std::string start_selection;
};

/// The orbits file: provenance (stage `orbits`, `parameters`) and the report, written to a
/// temporary file and renamed.
void write_orbits_file(const std::string& path, const nlohmann::json& parameters, const graph::OrbitReport& report);

/// The orbit table of `msfam orbits --csv FILE` (data/schema/orbits.md, "Orbit table"):
/// one row per periodic orbit, in the report's order, with columns orbit, period,
/// transient_max, mean_phi_j, basin_starts, starts, basin_size, mean_transient, states,
/// start_selection. `starts` is the number of start states (the map's catalog states) on
/// every row; Σ basin_starts = starts − undetermined_starts (a comment line).
void write_orbit_table_csv(std::ostream& out, const graph::OrbitReport& report,
                           const OrbitTableProvenance& provenance);

}  // namespace msfam::io
