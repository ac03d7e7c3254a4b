// GraphML through Boost.Graph's write_graphml (boost/graph/graphml.hpp; doubles written
// with 17 significant digits by lexical_cast, so they read back exactly).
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

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/graphml.hpp>
#include <fmt/core.h>

#include "io/cli.hpp"
#include "io/h5.hpp"
#include "msfam_version.hpp"

namespace msfam::tools {

namespace {

struct Node {
  double phi_j = 0, length = 0;
  int catalog = 0;
  long jump_events = 0, kink_events = 0, trajectories = 0;
};
struct Edge {
  long count = 0, deterministic = 0, jumps = 0, kinks = 0;
};
using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS, Node, Edge>;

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
  Graph g;
  boost::dynamic_properties dp;
  GraphText out;
  std::ostringstream o;
  if (!family_graph) {
    if (stage != "transitions" || !in->exists("/map/dest"))
      throw cli::UsageError(path + " is not a transition map (stage '" + stage + "', not 'transitions')");
    const auto dest = in->read_int("/map/dest").data;
    const auto phi = in->read_double("/map/phi_j").data;
    const long catalog_states = in->has_attr("/", "catalog_states") ? in->attr_int("/", "catalog_states")
                                                                    : static_cast<long>(dest.size());
    for (std::size_t k = 0; k < dest.size(); ++k)
      boost::add_vertex(Node{phi.at(k), 0, static_cast<long>(k) < catalog_states ? 1 : 0, 0, 0, 0}, g);
    const auto from = in->read_int("/map/transitions/from").data;
    const auto to = in->read_int("/map/transitions/to").data;
    const auto count = in->read_int("/map/transitions/count").data;
    o << "# msfam " << MSFAM_VERSION << " transition map " << path << ": " << dest.size()
      << " nodes (states), " << from.size() << " edges; columns: from to count deterministic\n";
    for (std::size_t e = 0; e < from.size(); ++e) {
      const auto a = static_cast<std::size_t>(from[e]), b = static_cast<std::size_t>(to[e]);
      if (a >= dest.size() || b >= dest.size())
        throw std::runtime_error(fmt::format("{}: transition {} → {} outside the {} states", path, a, b, dest.size()));
      const long det = dest[a] == to[e] ? 1 : 0;
      boost::add_edge(a, b, Edge{count[e], det, 0, 0}, g);
      o << a << " " << b << " " << count[e] << " " << det << "\n";
    }
    dp.property("phi_j", boost::get(&Node::phi_j, g));
    dp.property("catalog", boost::get(&Node::catalog, g));
    dp.property("count", boost::get(&Edge::count, g));
    dp.property("deterministic", boost::get(&Edge::deterministic, g));
    out.kind = "transition map";
  } else {
    if (stage != "family-graph" || !in->exists("/families/length"))
      throw cli::UsageError(path + " is not a family-graph file (stage '" + stage + "', not 'family-graph')");
    const auto length = in->read_double("/families/length").data;
    const auto mean_phi = in->read_double("/families/mean_phi_j").data;
    const auto jumps_in = in->read_int("/families/jump_events").data;
    const auto kinks_in = in->read_int("/families/kink_events").data;
    const auto traj = in->read_int("/families/trajectories").data;
    for (std::size_t k = 0; k < length.size(); ++k)
      boost::add_vertex(Node{mean_phi.at(k), length[k], 0, jumps_in.at(k), kinks_in.at(k), traj.at(k)}, g);
    const auto from = in->read_int("/edges/from").data;
    const auto to = in->read_int("/edges/to").data;
    const auto jumps = in->read_int("/edges/jumps").data;
    const auto kinks = in->read_int("/edges/kinks").data;
    o << "# msfam " << MSFAM_VERSION << " family graph " << path << ": " << length.size()
      << " nodes (families), " << from.size() << " edges; columns: from to jumps kinks\n";
    for (std::size_t e = 0; e < from.size(); ++e) {
      const auto a = static_cast<std::size_t>(from[e]), b = static_cast<std::size_t>(to[e]);
      if (a >= length.size() || b >= length.size())
        throw std::runtime_error(fmt::format("{}: edge {} → {} outside the {} families", path, a, b, length.size()));
      boost::add_edge(a, b, Edge{0, 0, jumps[e], kinks[e]}, g);
      o << a << " " << b << " " << jumps[e] << " " << kinks[e] << "\n";
    }
    dp.property("mean_phi_j", boost::get(&Node::phi_j, g));
    dp.property("length", boost::get(&Node::length, g));
    dp.property("jump_events", boost::get(&Node::jump_events, g));
    dp.property("kink_events", boost::get(&Node::kink_events, g));
    dp.property("trajectories", boost::get(&Node::trajectories, g));
    dp.property("jumps", boost::get(&Edge::jumps, g));
    dp.property("kinks", boost::get(&Edge::kinks, g));
    out.kind = "family graph";
  }
  out.nodes = static_cast<long>(boost::num_vertices(g));
  out.edges = static_cast<long>(boost::num_edges(g));
  if (format == "edges") {
    out.text = o.str();
  } else {
    std::ostringstream x;
    boost::write_graphml(x, g, dp, true);
    out.text = x.str();
  }
  return out;
}

}  // namespace msfam::tools
