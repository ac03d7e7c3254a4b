#include "io/family_graph_file.hpp"

#include <fmt/core.h>

#include "io/cli.hpp"
#include "io/h5.hpp"

namespace msfam::io {

namespace {

const Table<graph::FamilyInflow>& family_table() {
  using R = graph::FamilyInflow;
  static const Table<R> t = {
      int_column<R>("/families/jump_events", [](const R& f) { return f.jump_events; }, [](R& f, std::int64_t v) { f.jump_events = v; }),
      int_column<R>("/families/kink_events", [](const R& f) { return f.kink_events; }, [](R& f, std::int64_t v) { f.kink_events = v; }),
      int_column<R>("/families/trajectories", [](const R& f) { return f.trajectories; },
                    [](R& f, std::int64_t v) { f.trajectories = v; }),
      float_column<R>("/families/length", [](const R& f) { return f.length; }, [](R& f, double v) { f.length = v; }),
      float_column<R>("/families/mean_phi_j", [](const R& f) { return f.mean_phi_j; }, [](R& f, double v) { f.mean_phi_j = v; }),
      float_column<R>("/families/trajectories_per_length", [](const R& f) { return f.per_unit_length; },
                      [](R& f, double v) { f.per_unit_length = v; }),
  };
  return t;
}

const Table<FamilyGraphEdge>& edge_table() {
  using R = FamilyGraphEdge;
  static const Table<R> t = {
      int_column<R>("/edges/from", [](const R& e) { return e.from; }, [](R& e, std::int64_t v) { e.from = v; }),
      int_column<R>("/edges/to", [](const R& e) { return e.to; }, [](R& e, std::int64_t v) { e.to = v; }),
      int_column<R>("/edges/jumps", [](const R& e) { return e.jumps; }, [](R& e, std::int64_t v) { e.jumps = v; }),
      int_column<R>("/edges/kinks", [](const R& e) { return e.kinks; }, [](R& e, std::int64_t v) { e.kinks = v; }),
  };
  return t;
}

}  // namespace

std::vector<FamilyGraphEdge> family_graph_edges(const graph::FamilyGraph& g) {
  std::vector<FamilyGraphEdge> out;
  for (std::int64_t a = 0; a < g.families(); ++a)
    for (std::int64_t b = 0; b < g.families(); ++b) {
      const graph::FamilyEdge e = g.events(a, b);
      if (e.jumps + e.kinks > 0) out.push_back({a, b, e.jumps, e.kinks});
    }
  return out;
}

void write_family_graph_file(const std::string& path, const nlohmann::json& params, const FamilyGraphFile& file) {
  H5Writer out(path);
  cli::write_provenance(out, "family-graph", params);
  write_table(out, family_table(), file.families);
  write_table(out, edge_table(), file.edges);
  out.attr("/", "pearson_inflow_phi", file.pearson_inflow_phi);
  out.commit();
}

FamilyGraphFile read_family_graph_file(const std::string& path) {
  std::unique_ptr<H5Reader> opened;
  try {
    opened = std::make_unique<H5Reader>(path);
  } catch (const std::exception&) {
    throw InputError(path + " is not an HDF5 file");
  }
  const H5Reader& in = *opened;
  const std::string stage = in.has_attr("/", "stage") ? in.attr_string("/", "stage") : "";
  if (stage != "family-graph" || !in.exists("/families/length"))
    throw InputError(path + " is not a family-graph file (stage '" + stage + "', not 'family-graph')");
  FamilyGraphFile f;
  if (in.has_attr("/", "parameters")) f.parameters = nlohmann::json::parse(in.attr_string("/", "parameters"));
  read_table(in, family_table(), f.families);
  read_table(in, edge_table(), f.edges);
  const auto families = static_cast<std::int64_t>(f.families.size());
  for (const auto& e : f.edges)
    if (e.from < 0 || e.to < 0 || e.from >= families || e.to >= families)
      throw InputError(fmt::format("{}: edge {} → {} outside the {} families", path, e.from, e.to, families));
  if (in.has_attr("/", "pearson_inflow_phi")) f.pearson_inflow_phi = in.attr_double("/", "pearson_inflow_phi");
  return f;
}

std::vector<DatasetLayout> family_graph_layout() {
  std::vector<DatasetLayout> out = table_layout(family_table());
  const auto edges = table_layout(edge_table());
  out.insert(out.end(), edges.begin(), edges.end());
  return out;
}

}  // namespace msfam::io
