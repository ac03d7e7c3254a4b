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

#include <memory>
#include <sstream>
#include <utility>
#include <vector>

#include <fmt/core.h>

#include "io/cli.hpp"
#include "io/h5.hpp"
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

std::unique_ptr<io::H5Reader> open(const std::string& path) {
  try {
    return std::make_unique<io::H5Reader>(path);
  } catch (const std::exception&) {
    throw cli::UsageError(path + " is not an HDF5 file");
  }
}

}  // namespace

GraphText export_graph(const std::string& path, bool family_graph, const std::string& format) {
  if (format != "graphml" && format != "edges")
    throw cli::UsageError("--format must be graphml or edges for a graph, got '" + format + "'");
  const auto in = open(path);
  const std::string stage = in->has_attr("/", "stage") ? in->attr_string("/", "stage") : "";
  Graphml g;
  GraphText out;
  std::ostringstream o;
  if (!family_graph) {
    if (stage != "transitions" || !in->exists("/map/dest"))
      throw cli::UsageError(path + " is not a transition map (stage '" + stage + "', not 'transitions')");
    const auto dest = in->read_int("/map/dest").data;
    const auto phi = in->read_double("/map/phi_j").data;
    const long catalog_states = in->has_attr("/", "catalog_states") ? in->attr_int("/", "catalog_states")
                                                                    : static_cast<long>(dest.size());
    g.keys = {{"phi_j", "double", true}, {"catalog", "int", true}, {"count", "long", false},
              {"deterministic", "int", false}};
    g.nodes = static_cast<long>(dest.size());
    for (std::size_t k = 0; k < dest.size(); ++k)
      g.node_values.push_back({num(phi.at(k)), static_cast<long>(k) < catalog_states ? "1" : "0"});
    const auto from = in->read_int("/map/transitions/from").data;
    const auto to = in->read_int("/map/transitions/to").data;
    const auto count = in->read_int("/map/transitions/count").data;
    o << "# msfam " << MSFAM_VERSION << " (" << MSFAM_GIT_DESCRIBE << ") transition map " << path << ": " << dest.size()
      << " nodes (states), " << from.size() << " edges; columns: from to count deterministic\n";
    for (std::size_t e = 0; e < from.size(); ++e) {
      const long a = from[e], b = to[e];
      if (a < 0 || b < 0 || a >= g.nodes || b >= g.nodes)
        throw std::runtime_error(fmt::format("{}: transition {} → {} outside the {} states", path, a, b, g.nodes));
      const long det = dest[static_cast<std::size_t>(a)] == b ? 1 : 0;
      g.edges.push_back({{a, b}, {num(static_cast<long>(count[e])), num(det)}});
      o << a << " " << b << " " << count[e] << " " << det << "\n";
    }
    out.kind = "transition map";
  } else {
    if (stage != "family-graph" || !in->exists("/families/length"))
      throw cli::UsageError(path + " is not a family-graph file (stage '" + stage + "', not 'family-graph')");
    const auto length = in->read_double("/families/length").data;
    const auto mean_phi = in->read_double("/families/mean_phi_j").data;
    const auto jumps_in = in->read_int("/families/jump_events").data;
    const auto kinks_in = in->read_int("/families/kink_events").data;
    const auto traj = in->read_int("/families/trajectories").data;
    g.keys = {{"length", "double", true},       {"mean_phi_j", "double", true}, {"jump_events", "long", true},
              {"kink_events", "long", true},    {"trajectories", "long", true}, {"jumps", "long", false},
              {"kinks", "long", false}};
    g.nodes = static_cast<long>(length.size());
    for (std::size_t k = 0; k < length.size(); ++k)
      g.node_values.push_back({num(length[k]), num(mean_phi.at(k)), num(static_cast<long>(jumps_in.at(k))),
                               num(static_cast<long>(kinks_in.at(k))), num(static_cast<long>(traj.at(k)))});
    const auto from = in->read_int("/edges/from").data;
    const auto to = in->read_int("/edges/to").data;
    const auto jumps = in->read_int("/edges/jumps").data;
    const auto kinks = in->read_int("/edges/kinks").data;
    o << "# msfam " << MSFAM_VERSION << " (" << MSFAM_GIT_DESCRIBE << ") family graph " << path << ": " << length.size()
      << " nodes (families), " << from.size() << " edges; columns: from to jumps kinks\n";
    for (std::size_t e = 0; e < from.size(); ++e) {
      const long a = from[e], b = to[e];
      if (a < 0 || b < 0 || a >= g.nodes || b >= g.nodes)
        throw std::runtime_error(fmt::format("{}: edge {} → {} outside the {} families", path, a, b, g.nodes));
      g.edges.push_back({{a, b}, {num(static_cast<long>(jumps[e])), num(static_cast<long>(kinks[e]))}});
      o << a << " " << b << " " << jumps[e] << " " << kinks[e] << "\n";
    }
    out.kind = "family graph";
  }
  out.nodes = g.nodes;
  out.edges = static_cast<long>(g.edges.size());
  out.text = format == "edges" ? o.str() : g.text();
  return out;
}

}  // namespace msfam::tools
