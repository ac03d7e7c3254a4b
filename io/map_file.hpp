#pragma once
// Transition-map files of `msfam transitions` (data/schema/map.md) and what slicing and
// resuming are built on (docs/methods.md §5.2):
//  - TransitionsSettings: the settings that decide a run's result, to and from the
//    file's `parameters` attribute (so `msfam merge` can shear what the slices did not);
//  - the path table (/paths, /events, /events/contacts, /path_states): every sheared path
//    with the configuration it started from and the one it reached, enough to restore
//    its sim::PathOutcome exactly;
//  - FinishedPaths: stored paths found again by the bits of their start configuration,
//    handed to sim::transition_map so that a resumed run or a merge of slices shears only
//    what no earlier run did and numbers the states as one uninterrupted run would;
//  - checkpoints: the path table of the finished paths, written atomically.
#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "graph/transition_map.hpp"
#include "io/catalog_file.hpp"
#include "sim/transitions.hpp"

namespace msfam::io {

class H5Writer;
class H5Reader;

/// The settings of one `msfam transitions` run that decide its result (not -o, --threads,
/// --json or checkpointing). state_end = -1 means the catalog's end.
struct TransitionsSettings {
  std::string catalog;
  double dgamma = 1e-3;
  // Default re-jam: the reference protocol's φ bisection with LM minimizations (as fast
  // as, and more robust than, "fast" after small strain steps; bench/notes/2026-12-lab-notebook.md "## shear").
  std::string protocol = "reference";
  std::string minimizer = "lm";
  double noise = 0;
  int repeats = 1;
  std::uint64_t seed = 1;
  bool follow_new = true;
  int max_new = 1000;
  double event_resolution = 1e-6;
  bool no_refine = false;
  bool no_continuation = false;
  bool no_rattler_replacement = false;
  bool stepping = false;
  double max_step = 0.02;
  double event_tolerance = 1e-12;
  double jump_offset = 1e-6;
  std::int64_t state_begin = 0;
  std::int64_t state_end = -1;

  /// The simulator's options (threads, progress and the slice hooks left to the caller;
  /// start_begin/start_end set from the state range). Throws cli::UsageError naming the
  /// first bad setting.
  [[nodiscard]] sim::TransitionOptions options() const;
  /// The `parameters` attribute of the map file; state_end must be resolved (>= 0).
  [[nodiscard]] nlohmann::json parameters(const CatalogRun& cat, const sim::TransitionOptions& opt) const;
  /// Inverse of parameters(); throws std::runtime_error naming a missing key.
  static TransitionsSettings from_parameters(const nlohmann::json& parameters);
};

/// The parameters of a run without its state range: equal for the slices of one run.
nlohmann::json without_state_range(nlohmann::json parameters);

/// A sheared path and the configuration it started from (the start state's cell and x).
struct StoredPath {
  sim::PathOutcome outcome;
  sim::Cell start_cell;
  sim::Vec start_x;
};

/// Writes /paths/*, /events/*, /events/contacts/* and /path_states/* (data/schema/map.md)
/// for the paths in the given order; n = particles.
void write_path_table(H5Writer& out, int n, const std::vector<StoredPath>& paths);
/// Reads them back, outcomes restored field by field as write_path_table stored them.
std::vector<StoredPath> read_path_table(const H5Reader& in, int n);

/// What `msfam merge` needs of a map file (a slice of a run): its stage and, for stage
/// `transitions`, its parameters and path table (for another stage only the stage is read).
struct MapSlice {
  std::string stage;  ///< "" if the file has none
  nlohmann::json parameters;
  std::vector<StoredPath> paths;
};
MapSlice read_map_slice(const std::string& path);

/// Stored paths by their start configuration: cell side, strain and positions compared
/// bit for bit, and the repeat; with noise also the state index (the noise stream of a
/// path is (seed, state·2^32 + repeat), so a path only stands for the same state number).
class FinishedPaths {
 public:
  explicit FinishedPaths(bool noisy) : noisy_(noisy) {}
  /// Keeps the first path of a start seen twice (they are equal: a path is a function of
  /// its start and the settings).
  void add(StoredPath path);
  [[nodiscard]] const sim::PathOutcome* find(const sim::Packing& start, int state, int repeat) const;
  [[nodiscard]] std::size_t size() const { return paths_.size(); }

 private:
  using Key = std::tuple<std::int64_t, int, std::vector<std::uint64_t>>;
  [[nodiscard]] Key key(const sim::Cell& cell, const sim::Vec& x, int state, int repeat) const;
  bool noisy_;
  std::map<Key, sim::PathOutcome> paths_;
};

/// The map file of a finished run: provenance with `parameters`, /map, /new_states and the
/// path table (paths in (start, repeat) order, started from res.states).
void write_map_file(const std::string& path, const nlohmann::json& parameters, int n,
                    const sim::TransitionResult& res, const TransitionsSettings& settings);

/// A checkpoint: provenance (stage `transitions-checkpoint`) and the path table of the
/// finished paths, written to a temporary file and renamed.
void write_checkpoint(const std::string& path, const nlohmann::json& parameters, int n,
                      const std::vector<StoredPath>& paths);
struct Checkpoint {
  nlohmann::json parameters;
  std::vector<StoredPath> paths;
};
/// Reads a checkpoint, or a finished map (stage `transitions`: its path table holds every
/// path). Throws std::runtime_error naming the file if it is neither.
Checkpoint read_checkpoint(const std::string& path);

/// The first top-level key whose value differs between a and b ("" if none).
std::string first_difference(const nlohmann::json& a, const nlohmann::json& b);

/// The summary of a map for --json (keys of the README) and its text table on stdout.
nlohmann::json map_summary(const sim::TransitionResult& res, int n, const TransitionsSettings& settings,
                           bool event_driven);
void print_map_table(const sim::TransitionResult& res, int n, const TransitionsSettings& settings);

/// The /map group of a map file: dest, φ_J and the observed transitions, validated; errors
/// (missing file, dataset or attribute, inconsistent sizes, out-of-range states) are
/// InputError with one line that names the file. Attributes n, states, catalog_states,
/// repeats are required; /map/transitions is optional (read as empty if absent). A slice
/// of a map (provenance parameters state_begin, state_end not the whole catalog) is refused.
[[nodiscard]] graph::TransitionMap read_transition_map(const std::string& path);

/// Writes the /map datasets and the attributes n, states, catalog_states, repeats of
/// data/schema/map.md (not the provenance attributes, which the caller adds).
void write_transition_map(H5Writer& out, const graph::TransitionMap& map);

}  // namespace msfam::io
