#pragma once
// Family-map files of `msfam families` (data/schema/families.md): the one writer and the
// one reader of the format. Each group is one io::Table declared in families_file.cpp.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/columns.hpp"
#include "sim/family_map.hpp"

namespace msfam::io {

/// Independent enumerations at strains off the grid, against the map (/check).
struct FamilyChecks {
  std::vector<double> gamma;
  std::vector<std::int64_t> enumerated_states, on_family, map_states;
};

/// Writes the file atomically: provenance (stage `families`, `params`), every group of
/// data/schema/families.md, /grid_method when `spectrum` is not empty, and the numbers of
/// `summary` as root attributes stat_KEY.
void write_families_file(const std::string& path, const nlohmann::json& params, const sim::FamilyMap& map,
                         const sim::FamilyStatistics& statistics, const FamilyChecks& checks,
                         const std::vector<sim::GridFamily>& spectrum, const std::vector<sim::GridFamily>& canonical,
                         const nlohmann::json& summary);

/// One row of /families as stored.
struct FamilyRecord {
  double gamma_begin = 0, gamma_end = 0, length = 0, mean_phi_j = 0, mean_curvature = 0, min_curvature = 0,
         seed_gamma = 0;
  std::int64_t key_hash = 0;  ///< bits of the uint64 canonical key hash (as /steps/network_key)
  std::int64_t n_contacts = 0, backbone_size = 0;
  bool valid = true;
};
/// One row of /families/samples.
struct FamilySample {
  double gamma = 0, phi_j = 0, dphi_dgamma = 0, min_force = 0, min_gap = 0, L = 0;
};

/// What the family map's readers use: the families and their samples φ_J(γ).
struct FamiliesFile {
  nlohmann::json parameters;
  std::vector<FamilyRecord> families;
  std::vector<std::int64_t> sample_offset;  ///< samples of family k: [offset[k], offset[k+1])
  std::vector<FamilySample> samples;
  double stat_gamma_min = 0, stat_gamma_max = 0;  ///< the map's strain range
};

/// Reads a families file, validated first (io/schema_checks.hpp); InputError naming the
/// file if it is not one (stage `families`) or is inconsistent.
FamiliesFile read_families_file(const std::string& path);

/// The datasets of the format and their types (for the schema test).
std::vector<DatasetLayout> families_layout();

}  // namespace msfam::io
