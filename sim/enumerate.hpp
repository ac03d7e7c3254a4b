#pragma once
// Enumeration of MS packings at one strain: T trials from random starts, each from its
// own random stream (seed, trial), collected into a Catalog in trial order.
//
// Trials run in parallel (OpenMP) in blocks; each block's packings are inserted into
// the catalog sequentially in trial order, so the result is identical for any thread
// count, and a run over trials [A, B) followed by merge() with the other slices gives
// the same catalog as the whole run.
//
// Adaptive stop (docs/methods.md §9, `until_complete` > 0): after every `check_interval` trials
// (counted from trial_begin, so the check points do not depend on the block size or the
// thread count) the Good–Turing estimate of the unseen probability mass over distinct
// *states* (polarizations told apart) is computed from the catalog's counts; the run
// stops at the first check where it is below until_complete and at least
// 1/until_complete MS packings were found (f1/n cannot resolve a mass below 1/n: with
// no singleton yet, f1/n = 0 says nothing), and the trials after that
// point (already run in the same block) are discarded. trial_end is then only a cap.
// States rather than classes: a class is unseen-once only if its single state is, so
// f1(states) ≥ f1(classes) and the state criterion is the stricter of the two (both are
// reported, richness.hpp).
#include <cstdint>
#include <functional>
#include <vector>

#include "sim/catalog.hpp"
#include "sim/richness.hpp"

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
  double until_complete = 0;          ///< stop when Good–Turing unseen mass (states) < this; 0 = off
  std::int64_t check_interval = 256;  ///< trials between stop checks
};

/// What one trial gave: the state it reached (−1: not MS) and its cost.
struct TrialRecord {
  std::int64_t trial = 0;
  int state = -1;
  double phi_bias = 0;  ///< φ_protocol − φ_J (NaN if not MS)
  int recoveries = 0;   ///< nudge + re-jam attempts (Packing::recoveries)
  int minimizations = 0;
  std::int64_t evaluations = 0;
  std::int64_t hessian_evaluations = 0;
};

struct EnumerationResult {
  Catalog catalog;
  std::vector<TrialRecord> trials;  ///< in trial order
  std::int64_t ms_packings = 0;     ///< trials that ended in an MS packing
  double seconds = 0;
  bool complete = false;            ///< the adaptive stop fired (until_complete > 0)
};

/// Richness estimates over the catalog's distinct states (N_s^p) or eigenvalue classes (N_s).
Richness state_richness(const Catalog& catalog);
Richness class_richness(const Catalog& catalog);

/// The estimates after every `interval` trials of a run (and after its last trial),
/// recomputed from the trial records in trial order: what the adaptive stop saw.
struct RichnessPoint {
  std::int64_t trials = 0;        ///< trials done
  std::int64_t ms_packings = 0;
  Richness states, classes;
};
std::vector<RichnessPoint> richness_curve(const EnumerationResult& run, std::int64_t interval);

EnumerationResult enumerate(const EnumerationOptions& opt);

/// Combine slices (each finalized, with its trial records) into the catalog of the
/// whole run: states re-inserted in order of first trial with their counts.
EnumerationResult merge(std::vector<EnumerationResult> slices, const CatalogOptions& opt);

}  // namespace msfam::sim
