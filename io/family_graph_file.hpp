#pragma once
// Family-graph files of `msfam family-graph -o` (data/schema/family_graph.md): the one
// writer and the one reader of the format.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "graph/family_graph.hpp"
#include "io/columns.hpp"

namespace msfam::io {

/// One row of /edges: a family pair with placed events.
struct FamilyGraphEdge {
  std::int64_t from = 0, to = 0, jumps = 0, kinks = 0;
};

struct FamilyGraphFile {
  nlohmann::json parameters;
  std::vector<graph::FamilyInflow> families;  ///< /families, in family-map order
  std::vector<FamilyGraphEdge> edges;
  double pearson_inflow_phi = 0;
};

/// The edges of a family graph, (from, to) in lexicographic order.
std::vector<FamilyGraphEdge> family_graph_edges(const graph::FamilyGraph& g);

/// Writes the file atomically: provenance (stage `family-graph`, `params`), /families,
/// /edges and the root attribute pearson_inflow_phi.
void write_family_graph_file(const std::string& path, const nlohmann::json& params, const FamilyGraphFile& file);

/// Reads a family-graph file; InputError if it is not one (not HDF5, stage not
/// `family-graph`) or an edge names a family outside /families.
FamilyGraphFile read_family_graph_file(const std::string& path);

std::vector<DatasetLayout> family_graph_layout();

}  // namespace msfam::io
