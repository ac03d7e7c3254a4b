#pragma once
// Orbits files of `msfam orbits` (data/schema/orbits.md) and the `--json` summary of the
// same report: the owner of that format. The report itself is graph::make_orbit_report.
#include <nlohmann/json.hpp>

#include "graph/orbit_report.hpp"

namespace msfam::io {

class H5Writer;

/// The report as the `--json` summary of `msfam orbits`.
[[nodiscard]] nlohmann::json orbit_report_json(const graph::OrbitReport& report);

/// Writes the report's datasets and attributes (data/schema/orbits.md); the caller adds the
/// provenance attributes.
void write_orbit_report(H5Writer& out, const graph::OrbitReport& report);

}  // namespace msfam::io
