#pragma once
// Parameter sweeps of the tapping model.
//
// A sweep is a list of runs, each the base TapParams with some keys overridden: either a
// grid (Cartesian product of per-key value lists, last key varying fastest, shape kept for
// heat maps) or an explicit list of JSON objects. Every run is validated before any runs
// (one bad point → InvalidParameter naming it), then the runs execute in parallel, one
// run per thread (each run single-threaded: a few hundred subdomains are too little work
// to split further when there are many runs). Results are stored by run index, so the
// output is identical for any thread count.
//
// Seeds: by default every run uses the base seed, i.e. the same disorder streams
// (seed, subdomain) — common random numbers, so differences between grid points are due to
// the parameters, not to a different draw of r and r_w (smoother heat maps). With
// independent_seeds each run's seed is derived from (seed, run index) instead.
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "markov/tapping.hpp"

namespace msfam::markov {

struct SweepAxis {
  std::string key;
  std::vector<nlohmann::json> values;
};

/// "KEY=v1,v2,..." (each v parsed as JSON, bare words as strings) or "KEY=lo:hi:n"
/// (n ≥ 2 evenly spaced numbers, endpoints included). Throws InvalidParameter.
[[nodiscard]] SweepAxis parse_axis(const std::string& text);

struct SweepSpec {
  TapParams base;
  std::vector<std::string> keys;                      ///< swept keys
  std::vector<std::vector<nlohmann::json>> points;    ///< [run][key] values
  std::vector<std::int64_t> grid_shape;               ///< per axis, empty for a list
  bool independent_seeds = false;
  [[nodiscard]] std::size_t runs() const { return points.size(); }
  /// The full parameters of run i (validated).
  [[nodiscard]] TapParams run_params(std::size_t i) const;
};

[[nodiscard]] SweepSpec sweep_grid(const TapParams& base, const std::vector<SweepAxis>& axes);
/// `list` is a JSON array of objects that all have the same keys.
[[nodiscard]] SweepSpec sweep_list(const TapParams& base, const nlohmann::json& list);

struct SweepResult {
  std::vector<TapMetrics> metrics;            ///< per run
  std::vector<double> C;                      ///< normalisation used per run
  std::vector<double> seconds;                ///< per run
  std::vector<std::vector<double>> plateau_phi;  ///< per run, φ at plateau ends
  double seconds_total = 0;
};

/// Validates every run first, then runs them (threads ≥ 1). on_done is called after each
/// run completes (from any thread; must be thread-safe).
[[nodiscard]] SweepResult run_sweep(const SweepSpec& spec, int threads,
                                    const std::function<void()>& on_done = {});

}  // namespace msfam::markov
