#pragma once
// Graphs of the pipeline for NetworkX, Gephi, igraph: the transition map of
// `msfam transitions` (data/schema/map.md) and the family graph of `msfam family-graph`
// (data/schema/family_graph.md) as GraphML or as a plain edge list. Used by
// `msfam export --map MAP.h5 | --family-graph FG.h5 --format graphml|edges`.
#include <string>

namespace msfam::tools {

/// The file's graph in `format` ("graphml" or "edges"), with its node and edge counts.
/// Throws cli::UsageError if the file is not a map or family-graph file.
struct GraphText {
  std::string text;
  std::string kind;  ///< "transition map" or "family graph"
  long nodes = 0, edges = 0;
};
GraphText export_graph(const std::string& path, bool family_graph, const std::string& format);

}  // namespace msfam::tools
