#pragma once
// Enumeration of MS packings at one strain: T trials from random starts, each from its
// own random stream (seed, trial), collected into a Catalog in trial order.
//
// Trials run in parallel (OpenMP) in blocks; each block's packings are inserted into
// the catalog sequentially in trial order, so the result is identical for any thread
// count, and a run over trials [A, B) followed by merge() with the other slices gives
// the same catalog as the whole run.
#include <cstdint>
#include <functional>
#include <vector>

#include "sim/catalog.hpp"

namespace msfam::sim {

struct EnumerationOptions {
  int n = 6;
  double gamma = 0.0;
  double alpha = 2.0;
  std::uint64_t seed = 1;
  std::int64_t trial_begin = 0;  ///< first trial (inclusive)
  std::int64_t trial_end = 0;    ///< last trial (exclusive)
  int threads = 1;
  ProtocolOptions protocol;
  AnalysisOptions analysis;
  CatalogOptions catalog;
  std::function<void(std::int64_t)> progress;  ///< called with trials done (any thread)
};

/// What one trial gave: the state it reached (−1: not MS) and its cost.
struct TrialRecord {
  std::int64_t trial = 0;
  int state = -1;
  double phi_bias = 0;  ///< φ_protocol − φ_J (NaN if not MS)
  int minimizations = 0;
  std::int64_t evaluations = 0;
  std::int64_t hessian_evaluations = 0;
};

struct EnumerationResult {
  Catalog catalog;
  std::vector<TrialRecord> trials;  ///< in trial order
  std::int64_t ms_packings = 0;     ///< trials that ended in an MS packing
  double seconds = 0;
};

EnumerationResult enumerate(const EnumerationOptions& opt);

/// Combine slices (each finalized, with its trial records) into the catalog of the
/// whole run: states re-inserted in order of first trial with their counts.
EnumerationResult merge(std::vector<EnumerationResult> slices, const CatalogOptions& opt);

}  // namespace msfam::sim
