#pragma once
// Reading and writing catalog files (`msfam enumerate`, `msfam merge`); the schema is
// data/schema/catalog.md.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "sim/audit.hpp"
#include "sim/enumerate.hpp"
#include "sim/explore.hpp"

namespace msfam::io {

class H5Writer;
class H5Reader;

/// What a catalog file says about the run that made it.
struct CatalogRun {
  int n = 0;
  double gamma = 0;
  double alpha = 2;
  std::uint64_t seed = 0;
  std::string protocol;
  nlohmann::json parameters;  ///< every option and tolerance (root attribute `parameters`)
  std::string stage;          ///< the stage that wrote the file (set by read_catalog)
  sim::EnumerationResult result;
  std::optional<sim::ExploreResult> exploration;  ///< `msfam explore` files (/explore, hits, found_by)
  nlohmann::json record;      ///< `msfam catalog`: how the catalog was completed (root attribute catalog_record); null otherwise
};

/// The audit of every state (sim/audit.hpp) as written to a catalog file: per state in
/// catalog order, and the summary.
struct CatalogAudit {
  std::vector<sim::StateAudit> states;
  sim::AuditSummary summary;
};
CatalogAudit audit_catalog(const CatalogRun& run);
/// The summary as JSON (the --json summaries of enumerate, merge, explore and catalog).
nlohmann::json audit_json(const sim::AuditSummary& s);

/// Write atomically (temporary file, then rename). `stage` is "enumerate", "merge" or
/// "explore" (then run.exploration is required).
void write_catalog(const std::string& path, const std::string& stage, const CatalogRun& run);
/// The same datasets and attributes into an open writer (the caller commits; MPI ranks
/// send their slices as in-memory files, tools/mpi/).
void write_catalog(H5Writer& out, const std::string& stage, const CatalogRun& run);

/// Read a catalog file back, packings included (enough to merge or to shear them).
CatalogRun read_catalog(const std::string& path);
CatalogRun read_catalog(const H5Reader& in);

}  // namespace msfam::io
