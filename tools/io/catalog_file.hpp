#pragma once
// Reading and writing catalog files (`msfam enumerate`, `msfam merge`); the schema is
// data/schema/catalog.md.
#include <string>

#include <nlohmann/json.hpp>

#include "sim/enumerate.hpp"

namespace msfam::io {

/// What a catalog file says about the run that made it.
struct CatalogRun {
  int n = 0;
  double gamma = 0;
  double alpha = 2;
  std::uint64_t seed = 0;
  std::string protocol;
  nlohmann::json parameters;  ///< every option and tolerance (root attribute `parameters`)
  sim::EnumerationResult result;
};

/// Write atomically (temporary file, then rename). `stage` is "enumerate" or "merge".
void write_catalog(const std::string& path, const std::string& stage, const CatalogRun& run);

/// Read a catalog file back, packings included (enough to merge or to shear them).
CatalogRun read_catalog(const std::string& path);

}  // namespace msfam::io
