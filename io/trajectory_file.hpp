#pragma once
// Shear trajectory files of `msfam shear` (data/schema/trajectory.md): the one writer and
// the one reader of the format. Each group (/trajectories, /steps, /events,
// /events/contacts, /frames, /state) is one io::Table declared in trajectory_file.cpp.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/columns.hpp"
#include "sim/shear.hpp"

namespace msfam::io {

/// What a trajectory file holds. The paths' `current` states carry step, cell, positions
/// and wrap counters as stored; their derived analysis (packing, network) is left to the
/// caller (sim::evaluate), and frame_stride to the run's option.
struct Trajectories {
  int n = 0;
  nlohmann::json parameters;  ///< root attribute `parameters`
  bool complete = false;
  std::vector<std::int64_t> starts;  ///< catalog state of each trajectory
  std::vector<double> diameters;
  std::vector<sim::ShearPath> paths;
};

/// Writes the file atomically (temporary file, then rename): provenance (stage `shear`,
/// `params`), the root attributes n, trajectories, complete and dgamma, gamma_max, noise,
/// protocol from `params`, and every group.
void write_trajectory_file(const std::string& path, const nlohmann::json& params, int n,
                           const std::vector<int>& starts, const std::vector<sim::ShearPath>& paths,
                           const std::vector<double>& diameters, bool complete);

/// Reads a trajectory file back, validated first (io/schema_checks.hpp); InputError
/// naming the file and dataset on a bad file, or if its stage is not `shear`.
Trajectories read_trajectory_file(const std::string& path);

/// The datasets of the format and their types (for the schema test against
/// data/schema/trajectory.md).
std::vector<DatasetLayout> trajectory_layout(int n);

}  // namespace msfam::io
