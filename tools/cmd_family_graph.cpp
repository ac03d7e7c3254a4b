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
#include "io/cli.hpp"
#include "io/h5.hpp"
#include "io/schema_checks.hpp"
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

struct FamilyCurves {
  std::vector<std::int64_t> offset;   // samples of family k: [offset[k], offset[k+1])
  std::vector<double> gamma, phi, dphi;
  std::vector<double> begin, end;
  std::vector<std::int64_t> key;      // canonical network key hash (bits), as in /steps/network_key
};

/// φ_J of family k at strain g by cubic Hermite interpolation; NaN outside its interval.
double phi_at(const FamilyCurves& c, std::size_t k, double g) {
  const auto a = static_cast<std::size_t>(c.offset[k]), b = static_cast<std::size_t>(c.offset[k + 1]);
  if (b <= a || g < c.gamma[a] - 1e-12 || g > c.gamma[b - 1] + 1e-12) return std::nan("");
  if (b - a == 1) return c.phi[a];
  const auto it = std::upper_bound(c.gamma.begin() + static_cast<std::ptrdiff_t>(a),
                                   c.gamma.begin() + static_cast<std::ptrdiff_t>(b), g);
  std::size_t i = static_cast<std::size_t>(it - c.gamma.begin());
  i = std::clamp(i, a + 1, b - 1);  // interval [i−1, i]
  const double h = c.gamma[i] - c.gamma[i - 1];
  if (!(h > 0)) return c.phi[i];
  const double t = std::clamp((g - c.gamma[i - 1]) / h, 0.0, 1.0), t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * c.phi[i - 1] + (t3 - 2 * t2 + t) * h * c.dphi[i - 1] +
         (-2 * t3 + 3 * t2) * c.phi[i] + (t3 - t2) * h * c.dphi[i];
}

/// The one family whose φ_J at g is within tol of phi: its index, −1 if none, −2 if several.
/// Several (mirror images share φ_J at γ = 0 and 1/2) are told apart by the canonical
/// network key of the state, when it is known (has_key) and leaves exactly one.
std::int64_t match(const FamilyCurves& c, double g, double phi, double tol, bool has_key, std::int64_t key) {
  std::vector<std::int64_t> found;
  for (std::size_t k = 0; k + 1 < c.offset.size(); ++k) {
    if (g < c.begin[k] - 1e-12 || g > c.end[k] + 1e-12) continue;
    if (std::abs(phi_at(c, k, g) - phi) <= tol) found.push_back(static_cast<std::int64_t>(k));
  }
  if (found.empty()) return -1;
  if (found.size() == 1) return found.front();
  if (!has_key) return -2;
  std::int64_t by_key = -1;
  for (const std::int64_t k : found)
    if (c.key[static_cast<std::size_t>(k)] == key) {
      if (by_key >= 0) return -2;
      by_key = k;
    }
  return by_key >= 0 ? by_key : -2;
}

void run(const Options& opt) {
  namespace g = msfam::graph;
  using msfam::cli::UsageError;
  (void)msfam::cli::resolve_threads(opt.threads);  // validates; the analysis is serial
  if (!(opt.tolerance > 0)) throw UsageError("--tolerance must be > 0");
  for (const auto& f : {opt.families, opt.shear})
    if (::access(f.c_str(), R_OK) != 0) throw UsageError("cannot read " + f);
  if (!opt.output.empty()) msfam::cli::check_output_path(opt.output, {opt.families, opt.shear});
  const double t0 = msfam::cli::now_seconds();

  FamilyCurves c;
  std::vector<g::Family> families;
  double map_lo = 0, map_hi = 0;
  {
    const msfam::io::H5Reader in(opt.families);
    if (in.attr_string("/", "stage") != "families") throw UsageError(opt.families + " is not a families file");
    msfam::io::validate_families_file(in);
    c.offset = in.read_int("/families/sample_offset").data;
    c.gamma = in.read_double("/families/samples/gamma").data;
    c.phi = in.read_double("/families/samples/phi_j").data;
    c.dphi = in.read_double("/families/samples/dphi_dgamma").data;
    c.begin = in.read_double("/families/gamma_begin").data;
    c.end = in.read_double("/families/gamma_end").data;
    c.key = in.read_int("/families/key_hash").data;
    const auto mean_phi = in.read_double("/families/mean_phi_j").data;
    for (std::size_t k = 0; k < c.begin.size(); ++k) families.push_back({c.begin[k], c.end[k], mean_phi[k]});
    map_lo = in.attr_double("/", "stat_gamma_min");
    map_hi = in.attr_double("/", "stat_gamma_max");
  }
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
        const std::int64_t from = match(c, e.gamma_lo, e.phi_before, opt.tolerance, has_before, key_before),
                           to = match(c, e.gamma_hi, e.phi_after, opt.tolerance, has_after, key_after);
        if (from == -2 || to == -2) {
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
    msfam::io::H5Writer out(opt.output);
    msfam::cli::write_provenance(out, "family-graph",
                                 {{"families", opt.families}, {"shear", opt.shear}, {"tolerance", opt.tolerance}});
    std::vector<std::int64_t> jumps, kinks, trajectories, e_from, e_to, e_jumps, e_kinks;
    std::vector<double> length, phi, per;
    for (const auto& f : inflow) {
      jumps.push_back(f.jump_events);
      kinks.push_back(f.kink_events);
      trajectories.push_back(f.trajectories);
      length.push_back(f.length);
      phi.push_back(f.mean_phi_j);
      per.push_back(f.per_unit_length);
    }
    for (std::int64_t a = 0; a < graph.families(); ++a)
      for (std::int64_t b = 0; b < graph.families(); ++b) {
        const g::FamilyEdge e = graph.events(a, b);
        if (e.jumps + e.kinks == 0) continue;
        e_from.push_back(a);
        e_to.push_back(b);
        e_jumps.push_back(e.jumps);
        e_kinks.push_back(e.kinks);
      }
    out.write("/families/jump_events", jumps);
    out.write("/families/kink_events", kinks);
    out.write("/families/trajectories", trajectories);
    out.write("/families/length", length);
    out.write("/families/mean_phi_j", phi);
    out.write("/families/trajectories_per_length", per);
    out.write("/edges/from", e_from);
    out.write("/edges/to", e_to);
    out.write("/edges/jumps", e_jumps);
    out.write("/edges/kinks", e_kinks);
    out.attr("/", "pearson_inflow_phi", r);
    out.commit();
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
