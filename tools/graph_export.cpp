// GraphML written here rather than by Boost.Graph's write_graphml: Boost formats values
// through an ostringstream of default precision, 6 significant digits, which loses φ_J
// (needed to 1e-15 to tell states apart). Doubles are written in the shortest form that
// reads back as the same double (fmt "{}"); the GraphML 1.0 schema, keys typed double /
// long / int.
//
// Transition map: one node per state (K, catalog order then new states), attributes
// phi_j (the state's φ_J) and catalog (1 for the first catalog_states); one directed edge
// per observed (from, to) pair of /map/transitions with its count and deterministic = 1
// when to = dest[from] (every edge of a deterministic run).
// Family graph: one node per family of the family map with length, mean_phi_j,
// jump_events, kink_events, trajectories; one directed edge per /edges row with jumps and
// kinks (placed shear events from one family onto the other).
// Edge list: '#' comment lines (what the file is, the columns), then "from to v…" rows
// (networkx.read_edgelist(path, nodetype=int, data=[(name, int), …]) reads it); nodes
// without edges appear in the comment header's node count only.
#include "graph_export.hpp"

#include <sstream>
#include <utility>
#include <vector>

#include <fmt/core.h>

#include "io/cli.hpp"
#include "io/family_graph_file.hpp"
#include "io/map_file.hpp"
#include "msfam_version.hpp"

namespace msfam::tools {

namespace {

/// A graph with typed attributes, written as GraphML 1.0.
struct Graphml {
  struct Key {
    std::string name, type;  ///< attr.name, attr.type ("double", "long", "int")
    bool node;
  };
  std::vector<Key> keys;
  std::vector<std::vector<std::string>> node_values;           ///< per node, one value per node key
  std::vector<std::pair<std::pair<long, long>, std::vector<std::string>>> edges;
  long nodes = 0;

  [[nodiscard]] std::string text() const {
    std::ostringstream x;
    x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<graphml xmlns=\"http://graphml.graphdrawing.org/xmlns\" "
         "xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:schemaLocation=\"http://graphml.graphdrawing.org/xmlns "
         "http://graphml.graphdrawing.org/xmlns/1.0/graphml.xsd\">\n";
    for (std::size_t k = 0; k < keys.size(); ++k)
      x << "  <key id=\"d" << k << "\" for=\"" << (keys[k].node ? "node" : "edge") << "\" attr.name=\""
        << keys[k].name << "\" attr.type=\"" << keys[k].type << "\"/>\n";
    x << "  <graph id=\"G\" edgedefault=\"directed\">\n";
    auto data = [&](const std::vector<std::string>& values, bool node) {
      std::size_t v = 0;
      for (std::size_t k = 0; k < keys.size(); ++k)
        if (keys[k].node == node) x << "      <data key=\"d" << k << "\">" << values.at(v++) << "</data>\n";
    };
    for (long n = 0; n < nodes; ++n) {
      x << "    <node id=\"n" << n << "\">\n";
      data(node_values[static_cast<std::size_t>(n)], true);
      x << "    </node>\n";
    }
    for (std::size_t e = 0; e < edges.size(); ++e) {
      x << "    <edge id=\"e" << e << "\" source=\"n" << edges[e].first.first << "\" target=\"n"
        << edges[e].first.second << "\">\n";
      data(edges[e].second, false);
      x << "    </edge>\n";
    }
    x << "  </graph>\n</graphml>\n";
    return x.str();
  }
};

std::string num(double v) { return fmt::format("{}", v); }
std::string num(long v) { return std::to_string(v); }

}  // namespace

GraphText export_graph(const std::string& path, bool family_graph, const std::string& format) {
  if (format != "graphml" && format != "edges")
    throw cli::UsageError("--format must be graphml or edges for a graph, got '" + format + "'");
  const std::string stage = io::file_stage(path);
  Graphml g;
  GraphText out;
  std::ostringstream o;
  if (!family_graph) {
    if (stage != "transitions")
      throw cli::UsageError(path + " is not a transition map (stage '" + stage + "', not 'transitions')");
    const graph::TransitionMap map = io::read_transition_map(path);
    g.keys = {{"phi_j", "double", true}, {"catalog", "int", true}, {"count", "long", false},
              {"deterministic", "int", false}};
    g.nodes = static_cast<long>(map.dest.size());
    for (std::size_t k = 0; k < map.dest.size(); ++k)
      g.node_values.push_back({num(map.phi_j.at(k)), static_cast<long>(k) < map.catalog_states ? "1" : "0"});
    const auto& t = map.transitions;
    o << "# msfam " << MSFAM_VERSION << " (" << MSFAM_GIT_DESCRIBE << ") transition map " << path << ": " << map.dest.size()
      << " nodes (states), " << t.from.size() << " edges; columns: from to count deterministic\n";
    for (std::size_t e = 0; e < t.from.size(); ++e) {
      const long a = t.from[e], b = t.to[e];
      const long det = map.dest[static_cast<std::size_t>(a)] == b ? 1 : 0;
      g.edges.push_back({{a, b}, {num(static_cast<long>(t.count[e])), num(det)}});
      o << a << " " << b << " " << t.count[e] << " " << det << "\n";
    }
    out.kind = "transition map";
  } else {
    if (stage != "family-graph")
      throw cli::UsageError(path + " is not a family-graph file (stage '" + stage + "', not 'family-graph')");
    const io::FamilyGraphFile fg = io::read_family_graph_file(path);
    g.keys = {{"length", "double", true},       {"mean_phi_j", "double", true}, {"jump_events", "long", true},
              {"kink_events", "long", true},    {"trajectories", "long", true}, {"jumps", "long", false},
              {"kinks", "long", false}};
    g.nodes = static_cast<long>(fg.families.size());
    for (const auto& f : fg.families)
      g.node_values.push_back({num(f.length), num(f.mean_phi_j), num(static_cast<long>(f.jump_events)),
                               num(static_cast<long>(f.kink_events)), num(static_cast<long>(f.trajectories))});
    o << "# msfam " << MSFAM_VERSION << " (" << MSFAM_GIT_DESCRIBE << ") family graph " << path << ": " << fg.families.size()
      << " nodes (families), " << fg.edges.size() << " edges; columns: from to jumps kinks\n";
    for (const auto& e : fg.edges) {
      g.edges.push_back({{e.from, e.to}, {num(static_cast<long>(e.jumps)), num(static_cast<long>(e.kinks))}});
      o << e.from << " " << e.to << " " << e.jumps << " " << e.kinks << "\n";
    }
    out.kind = "family graph";
  }
  out.nodes = g.nodes;
  out.edges = static_cast<long>(g.edges.size());
  out.text = format == "edges" ? o.str() : g.text();
  return out;
}

}  // namespace msfam::tools
