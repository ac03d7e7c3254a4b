#pragma once
// Reading and writing catalog files (`msfam enumerate`, `msfam merge`); the schema is
// data/schema/catalog.md.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "sim/enumerate.hpp"
#include "sim/explore.hpp"

namespace msfam::io {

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
};

/// Write atomically (temporary file, then rename). `stage` is "enumerate", "merge" or
/// "explore" (then run.exploration is required).
void write_catalog(const std::string& path, const std::string& stage, const CatalogRun& run);

/// Read a catalog file back, packings included (enough to merge or to shear them).
CatalogRun read_catalog(const std::string& path);

}  // namespace msfam::io
