// msfam family-graph --families FAMILIES.h5 --shear TRAJ.h5 [--tolerance T] [--json] [-o OUT.h5]
//
// The family graph of docs/methods.md §6/§7 on shear data: every jump and kink of
// the shear trajectories (`msfam shear`, data/schema/trajectory.md) is placed on the
// family map (`msfam families`, data/schema/families.md). The family left is the one whose
// φ_J at γ_lo equals the event's φ_before, the family entered the one whose φ_J at γ_hi
// equals φ_after, both within --tolerance; φ_J(γ) of a family is the cubic Hermite
// interpolant of its samples (φ_J and dφ_J/dγ every ≤ 1e-3 in γ, so the interpolation error
// is ~1e-12, far below the ≥ 1e-5 that separates distinct families at one strain away
// from the symmetric strains). Events outside the map's strain range, and events matched
// by no family or by several that the states' canonical network keys (/steps/network_key,
// the same hash as /families/key_hash) do not tell apart, are counted and left out. graph::FamilyGraph then gives the edges with their counts and, per family,
// the distinct trajectories that jump onto it per unit family length, set against its
// mean φ_J (docs/methods.md §6), with their Pearson correlation. Serial and deterministic.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>

#include <fmt/core.h>
#include <unistd.h>

#include "graph/family_graph.hpp"
#include "graph/family_placement.hpp"
#include "io/cli.hpp"
#include "io/families_file.hpp"
#include "io/family_graph_file.hpp"
#include "io/trajectory_file.hpp"

namespace {

struct Options {
  std::string families;
  std::string shear;
  std::string output;
  double tolerance = 1e-8;
  bool json = false;
  int threads = 0;
};

void run(const Options& opt) {
  namespace g = msfam::graph;
  using msfam::cli::UsageError;
  (void)msfam::cli::resolve_threads(opt.threads);  // validates; the analysis is serial
  if (!(opt.tolerance > 0)) throw UsageError("--tolerance must be > 0");
  for (const auto& f : {opt.families, opt.shear})
    if (::access(f.c_str(), R_OK) != 0) throw UsageError("cannot read " + f);
  if (!opt.output.empty()) msfam::cli::check_output_path(opt.output, {opt.families, opt.shear});
  const double t0 = msfam::cli::now_seconds();

  const msfam::io::FamiliesFile map = msfam::io::read_families_file(opt.families);
  g::FamilyCurves c;
  c.offset = map.sample_offset;
  for (const auto& p : map.samples) {
    c.gamma.push_back(p.gamma);
    c.phi.push_back(p.phi_j);
    c.dphi.push_back(p.dphi_dgamma);
  }
  std::vector<g::Family> families;
  for (const auto& f : map.families) {
    c.begin.push_back(f.gamma_begin);
    c.end.push_back(f.gamma_end);
    c.key.push_back(f.key_hash);
    families.push_back({f.gamma_begin, f.gamma_end, f.mean_phi_j});
  }
  const double map_lo = map.stat_gamma_min, map_hi = map.stat_gamma_max;
  g::FamilyGraph graph(families);
  std::int64_t events = 0, placed = 0, out_of_range = 0, unmatched = 0, ambiguous = 0, not_ms = 0;
  {
    const msfam::io::Trajectories shear = msfam::io::read_trajectory_file(opt.shear);
    // Network key at the end of each step of each trajectory: the key before an event is
    // that of the step before, the key after it that of its own step — unless the step
    // holds several events, whose intermediate networks are not stored (then unknown).
    std::map<std::pair<std::int64_t, std::int64_t>, std::int64_t> step_key, events_in_step;
    for (std::size_t t = 0; t < shear.paths.size(); ++t) {
      const auto tr = static_cast<std::int64_t>(t);
      for (const auto& r : shear.paths[t].records) step_key[{tr, r.step}] = static_cast<std::int64_t>(r.network_key);
      for (const auto& e : shear.paths[t].events) ++events_in_step[{tr, e.step}];
    }
    auto key_at = [&](std::int64_t t, std::int64_t step, std::int64_t& key) {
      const auto it = step_key.find({t, step});
      if (it == step_key.end()) return false;
      key = it->second;
      return true;
    };
    for (std::size_t t = 0; t < shear.paths.size(); ++t)
      for (const auto& e : shear.paths[t].events) {
        const auto tr = static_cast<std::int64_t>(t);
        ++events;
        if (e.gamma_lo < map_lo - 1e-12 || e.gamma_hi > map_hi + 1e-12) {
          ++out_of_range;
          continue;
        }
        if (!e.ms_before || !e.ms_after) {
          ++not_ms;
          continue;
        }
        const bool single = events_in_step[{tr, e.step}] == 1;
        std::int64_t key_before = 0, key_after = 0;
        const bool has_before = single && key_at(tr, e.step - 1, key_before);
        const bool has_after = single && key_at(tr, e.step, key_after);
        const std::int64_t from = g::match_family(c, e.gamma_lo, e.phi_before, opt.tolerance, has_before, key_before),
                           to = g::match_family(c, e.gamma_hi, e.phi_after, opt.tolerance, has_after, key_after);
        if (from == g::kAmbiguousFamily || to == g::kAmbiguousFamily) {
          ++ambiguous;
          continue;
        }
        if (from < 0 || to < 0) {
          ++unmatched;
          continue;
        }
        // shear event codes: 0 jump, 1 kink, 2 continuous (a continuous change: kink-like)
        graph.add_event({from, to, e.type == msfam::sim::EventType::Jump ? g::SwitchType::jump : g::SwitchType::kink, e.gamma_hi, tr});
        ++placed;
      }
  }
  const auto inflow = graph.inflow();
  std::vector<double> per_length, mean_phi;
  std::int64_t entered = 0;
  for (const auto& f : inflow) {
    if (!(f.length > 0)) continue;
    per_length.push_back(f.per_unit_length);
    mean_phi.push_back(f.mean_phi_j);
    entered += f.trajectories > 0 ? 1 : 0;
  }
  const double r = g::pearson_correlation(per_length, mean_phi);
  const double seconds = msfam::cli::now_seconds() - t0;

  if (!opt.output.empty()) {
    msfam::io::write_family_graph_file(
        opt.output, {{"families", opt.families}, {"shear", opt.shear}, {"tolerance", opt.tolerance}},
        {{}, inflow, msfam::io::family_graph_edges(graph), r});
    msfam::cli::note("family-graph", "wrote " + opt.output);
  }
  nlohmann::json j = {{"families", graph.families()},  {"events", events},          {"placed", placed},
                      {"out_of_range", out_of_range},  {"not_ms", not_ms},          {"unmatched", unmatched},
                      {"ambiguous", ambiguous},        {"edges", graph.edges()},    {"families_entered", entered},
                      {"pearson_inflow_phi", r},       {"seconds", seconds}};
  if (opt.json) {
    msfam::cli::print_json(j);
  } else {
    std::cout << fmt::format(
        "{} families, {} shear events: {} placed, {} outside [{}, {}], {} not MS, {} unmatched, {} ambiguous\n"
        "{} family-graph edges; {} families jumped onto by at least one trajectory\n"
        "Pearson correlation of (trajectories jumping on) / length with mean phi_J: {:.3f}\n",
        graph.families(), events, placed, out_of_range, map_lo, map_hi, not_ms, unmatched, ambiguous,
        graph.edges(), entered, r);
  }
}

void setup(CLI::App& sub) {
  auto opt = std::make_shared<Options>();
  sub.add_option("--families", opt->families, "family map (msfam families)")->required();
  sub.add_option("--shear", opt->shear, "shear trajectories (msfam shear)")->required();
  sub.add_option("--tolerance", opt->tolerance, "|Δφ_J| for an event's state to lie on a family")
      ->capture_default_str();
  sub.add_option("-o,--output", opt->output, "write per-family inflow and the edges to this HDF5 file");
  sub.add_flag("--json", opt->json, "print one JSON object instead of the summary");
  msfam::cli::add_threads_option(sub, opt->threads);
  sub.callback([opt] { run(*opt); });
}

const bool registered = msfam::cli::register_command(
    {"family-graph", "place shear events on a family map: family graph and inflow per family", setup});

}  // namespace
