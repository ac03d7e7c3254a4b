// msfam families — the complete family map φ_J(γ) with exact family ends (docs/methods.md §6). Schema of the output: data/schema/families.md.
#include <cmath>
#include <iostream>
#include <memory>

#include <fmt/core.h>

#include "io/cli.hpp"
#include "io/families_file.hpp"
#include "io/parameters.hpp"
#include "sim/family_map.hpp"

namespace msfam {
namespace {

using cli::UsageError;

struct FamiliesArgs {
  int n = 6;
  std::string gamma_range = "0:0.5";
  double dgamma = 0.01;
  std::int64_t trials = 2000;
  double until_complete = 0;
  int refine_rounds = 0;
  std::uint64_t seed = 1;
  int threads = 0;
  std::string method = "exact";
  std::string protocol = "fast";        // enumeration
  std::string jump_protocol = "reference";  // re-jam at jumps
  double step = 1e-3;
  std::vector<double> check;            // independent enumerations at these strains
  std::int64_t check_trials = 0;        // 0: --trials
  std::string output;
  bool json = false;
};

std::pair<double, double> parse_range(const std::string& s) {
  const auto colon = s.find(':');
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    std::size_t ua = 0, ub = 0;
    const double a = std::stod(s.substr(0, colon), &ua);
    const double b = std::stod(s.substr(colon + 1), &ub);
    if (ua != colon || ub != s.size() - colon - 1) throw std::invalid_argument("junk");
    if (!(std::isfinite(a) && std::isfinite(b) && a < b)) throw UsageError("--gamma-range " + s + ": need A < B");
    return {a, b};
  } catch (const UsageError&) {
    throw;
  } catch (const std::exception&) {
    throw UsageError("--gamma-range must be A:B with numbers, got '" + s + "'");
  }
}

void run_families(const FamiliesArgs& a) {
  cli::check_disks("--n", a.n);
  const auto [g0, g1] = parse_range(a.gamma_range);
  if (!(a.dgamma > 0) || a.dgamma > g1 - g0) throw UsageError("--dgamma must be in (0, range length]");
  if (a.trials < 1) throw UsageError("--trials must be >= 1");
  cli::check_strain("--gamma-range start", g0);
  cli::check_strain("--gamma-range end", g1);
  for (const double gc : a.check) cli::check_strain("--check", gc);
  if (a.check_trials < 0) throw UsageError("--check-trials must be >= 1 (0 = --trials), got " + std::to_string(a.check_trials));
  if (!(a.until_complete >= 0 && a.until_complete < 1)) throw UsageError("--until-complete must be in [0, 1)");
  if (!(a.step > 0 && a.step <= 0.1)) throw UsageError("--step must be in (0, 0.1]");
  if (a.refine_rounds < 0 || a.refine_rounds > 30) throw UsageError("--refine-rounds must be in [0, 30]");
  if (a.method != "exact" && a.method != "grid" && a.method != "both")
    throw UsageError("--method must be exact, grid or both, got '" + a.method + "'");
  if (a.output.empty()) throw UsageError("-o FILE.h5 is required");
  sim::FamilyMapOptions opt;
  try {
    opt.enumeration_protocol = sim::ProtocolOptions::named(a.protocol);
    opt.family.protocol = sim::ProtocolOptions::named(a.jump_protocol);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  cli::check_output_path(a.output);
  opt.n = a.n;
  opt.gamma_min = g0;
  opt.gamma_max = g1;
  opt.dgamma = a.dgamma;
  opt.trials = a.trials;
  opt.until_complete = a.until_complete;
  opt.refine_rounds = a.refine_rounds;
  opt.seed = a.seed;
  opt.threads = cli::resolve_threads(a.threads);
  opt.family.step = a.step;
  opt.log = [](const std::string& s) { std::cerr << "families: " << s << "\n"; };

  const double t0 = cli::now_seconds();
  auto grid = sim::enumerate_grid(opt);
  const double t_enum = cli::now_seconds() - t0;
  sim::FamilyMap map = sim::build_family_map(opt, std::move(grid));
  map.seconds_enumerate = t_enum;
  const sim::FamilyStatistics st = sim::family_statistics(map);
  const sim::Potential pot(sim::Disks::bidisperse(a.n), sim::PairLaw{opt.alpha});

  // completeness on the grid and on the refinement strains
  std::int64_t grid_states = 0, grid_on = 0, refined_states = 0, refined_on = 0;
  for (const auto& g : map.grid)
    for (auto f : g.family) {
      ++grid_states;
      grid_on += f >= 0;
    }
  for (const auto& g : map.refined)
    for (auto f : g.family) {
      ++refined_states;
      refined_on += f >= 0;
    }
  std::vector<double> sampled;  // every strain an enumeration seeded the map from
  for (const auto& g : map.grid) sampled.push_back(g.gamma);
  for (const auto& g : map.refined) sampled.push_back(g.gamma);
  nlohmann::json rounds = nlohmann::json::array();
  for (const auto& r : map.rounds)
    rounds.push_back({{"strains", r.gamma.size()},
                      {"gamma", r.gamma},
                      {"new_states", r.new_states},
                      {"new_families", r.new_families},
                      {"families_added", r.families_added}});
  // one family recorded twice (should not happen)
  const auto overlapping = sim::overlapping_records(pot, map.families);
  for (const auto& [a2, b2] : overlapping)
    std::cerr << fmt::format("families: records {} and {} are one family traced twice ([{}, {}] and [{}, {}])\n", a2, b2,
                             map.families[static_cast<std::size_t>(a2)].gamma_begin(),
                             map.families[static_cast<std::size_t>(a2)].gamma_end(),
                             map.families[static_cast<std::size_t>(b2)].gamma_begin(),
                             map.families[static_cast<std::size_t>(b2)].gamma_end());
  // packings at the range's lower end against its enumeration
  const int at_begin = sim::states_at(pot, map.families, g0);
  const int enum_begin = map.grid.empty() ? 0 : static_cast<int>(map.grid.front().states.size());

  // independent enumerations at strains off the grid
  nlohmann::json checks = nlohmann::json::array();
  io::FamilyChecks check_rows;
  for (double gc : a.check) {
    sim::FamilyMapOptions co = opt;
    co.gamma_min = co.gamma_max = gc;
    co.dgamma = 1;
    co.seed = a.seed + 7777777;
    co.trials = a.check_trials > 0 ? a.check_trials : a.trials;
    co.until_complete = 0;  // a check runs all its trials (an adaptive stop would shorten it)
    auto cg = sim::enumerate_grid(co);
    // independent only if the map was not seeded at this strain
    bool sampled_here = false;
    for (double gs : sampled) sampled_here = sampled_here || std::abs(gs - gc) < 1e-12;
    std::int64_t on = 0, total = 0;
    for (std::size_t k = 0; k < cg.front().states.size(); ++k) {
      ++total;
      on += sim::find_family(pot, map.families, cg.front().keys[k], cg.front().states[k]) >= 0;
    }
    int traced_here = 0;
    for (const auto& f : map.families)
      if (f.valid_seed && f.length() >= 1e-7 && f.gamma_begin() <= gc && gc <= f.gamma_end()) ++traced_here;
    const int map_states = sim::states_at(pot, map.families, gc);  // distinct states of the map at gc
    checks.push_back({{"gamma", gc}, {"enumerated_states", total}, {"on_family", on},
                      {"families_at_gamma", traced_here}, {"map_states", map_states},
                      {"trials", co.trials}, {"strain_sampled_by_map", sampled_here}});
    check_rows.map_states.push_back(map_states);
    check_rows.gamma.push_back(gc);
    check_rows.enumerated_states.push_back(total);
    check_rows.on_family.push_back(on);
    std::cerr << fmt::format("families: check gamma = {}: {}/{} enumerated states on a traced family ({} families cover it, {} distinct map states){}\n",
                             gc, on, total, traced_here, map_states,
                             sampled_here ? " [the map was seeded at this strain: not independent]" : "");
  }

  // grid (published) construction
  std::vector<sim::GridFamily> gridfam, gridfam_exact;
  if (a.method != "exact") {
    gridfam = sim::grid_families(pot, map, {false});
    gridfam_exact = sim::grid_families(pot, map, {true});
  }
  const double seconds = cli::now_seconds() - t0;

  nlohmann::json params = {{"n", a.n},         {"gamma_min", g0},      {"gamma_max", g1},
                           {"dgamma", a.dgamma}, {"trials", a.trials}, {"until_complete", a.until_complete}, {"seed", a.seed},
                           {"method", a.method}, {"step", a.step},       {"locate_tolerance", opt.family.locate_tolerance},
                           {"just_past", opt.family.just_past}, {"past", opt.family.past},
                           {"jump_offset", opt.family.jump_offset}, {"near_gap", opt.family.near_gap},
                           {"contact_tolerance", opt.family.contact_tolerance},
                           {"ms_threshold", opt.family.ms_threshold},
                           {"enumeration_protocol", io::protocol_parameters(opt.enumeration_protocol)},
                           {"jump_protocol", io::protocol_parameters(opt.family.protocol)},
                           {"refine_rounds", a.refine_rounds},
                           {"check", a.check}, {"check_trials", a.check_trials > 0 ? a.check_trials : a.trials}};
  nlohmann::json summary = {{"n", a.n},
                            {"gamma_min", g0},
                            {"gamma_max", g1},
                            {"n_families", st.n_families},
                            {"n_junctions", st.n_junctions},
                            {"n_invalid_seeds", st.n_invalid},
                            {"mean_distinct_polarized", st.mean_distinct_polarized},
                            {"mean_phi_j", st.mean_phi_j},
                            {"xi", st.xi},
                            {"mean_length", st.mean_length},
                            {"censored", st.censored},
                            {"mean_curvature", st.mean_curvature},
                            {"n_nonconcave", st.n_nonconcave},
                            {"ends", {{"kink", st.ends_kink}, {"jump", st.ends_jump}, {"continuous", st.ends_continuous},
                                      {"failed", st.ends_failed}, {"range", st.ends_range},
                                      {"ambiguous", st.ambiguous_ends}, {"jumps_lowering_phi", st.jumps_down}}},
                            {"grid_states", grid_states},
                            {"grid_states_on_family", grid_on},
                            {"overlapping_records", overlapping.size()},
                            {"refine_rounds", map.rounds.size()},
                            {"refine_converged", map.refine_converged},
                            {"refined_strains", map.refined.size()},
                            {"refined_states", refined_states},
                            {"refined_states_on_family", refined_on},
                            {"rounds", rounds},
                            {"states_at_gamma_min", at_begin},
                            {"enumerated_states_at_gamma_min", enum_begin},
                            {"traces", map.traces},
                            {"duplicates", map.duplicates},
                            {"neighbour_rounds", map.neighbour_rounds},
                            {"checks", checks},
                            {"seconds_enumerate", map.seconds_enumerate},
                            {"seconds", seconds}};
  if (!gridfam.empty()) {
    auto gsum = [&](const std::vector<sim::GridFamily>& gf) {
      int merged = 0;
      for (const auto& f : gf) merged += f.exact_families_spanned > 1;
      return nlohmann::json{{"n_families", gf.size()}, {"chains_spanning_several_exact", merged}};
    };
    summary["grid_method"] = {{"spectrum", gsum(gridfam)}, {"canonical", gsum(gridfam_exact)}};
  }
  io::write_families_file(a.output, params, map, st, check_rows, gridfam, gridfam_exact, summary);
  if (a.json) {
    cli::print_json(summary);
  } else {
    std::cout << fmt::format(
        "N = {}  gamma in [{}, {}]  grid {} strains x {} trials\n"
        "families N_f = {}  (junctions {}, invalid seeds {})\n"
        "<N_s^p(gamma)> = {:.4f}  <phi_J(gamma)> = {:.10f}\n"
        "length: mean {:.5f}  xi = {:.5f} ({} censored)\n"
        "mean curvature C = {:.5f}  non-concave families {}\n"
        "ends: kink {}  jump {}  continuous {}  failed {}  range {}  (ambiguous {}, jumps lowering phi {})\n"
        "grid states on a family {}/{}; states at gamma = {}: families {} vs enumeration {}\n"
        "{:.1f} s\n",
        a.n, g0, g1, map.grid.size(), a.trials, st.n_families, st.n_junctions, st.n_invalid,
        st.mean_distinct_polarized, st.mean_phi_j, st.mean_length, st.xi, st.censored, st.mean_curvature,
        st.n_nonconcave, st.ends_kink, st.ends_jump, st.ends_continuous, st.ends_failed, st.ends_range,
        st.ambiguous_ends, st.jumps_down, grid_on, grid_states, g0, at_begin, enum_begin, seconds);
  }
}

void setup_families(CLI::App& app) {
  auto a = std::make_shared<FamiliesArgs>();
  app.add_option("--n", a->n, "number of disks (even, >= 2)")->required();
  app.add_option("--gamma-range", a->gamma_range, "strain range A:B")->default_val("0:0.5");
  app.add_option("--dgamma", a->dgamma, "seed grid spacing")->default_val(0.01);
  app.add_option("--trials", a->trials, "enumeration trials per grid strain (with --until-complete: the cap)")->default_val(2000);
  app.add_option("--until-complete", a->until_complete,
                 "stop each grid enumeration when its Good-Turing unseen mass over states is below EPS (0: off)")
      ->default_val(0.0);
  app.add_option("--refine-rounds", a->refine_rounds,
                 "adaptive refinement: at most R rounds of enumerating the midpoints of the strain intervals "
                 "whose last midpoint gave a new family (0: off)")
      ->default_val(0);
  app.add_option("--seed", a->seed, "random seed")->default_val(1)->check(cli::seed_validator());
  cli::add_threads_option(app, a->threads);
  app.add_option("--method", a->method, "exact | grid | both (grid: also the published construction)")
      ->default_val("exact");
  app.add_option("--protocol", a->protocol, "enumeration protocol")->default_val("fast");
  app.add_option("--jump-protocol", a->jump_protocol, "protocol that re-jams past a jump")->default_val("reference");
  app.add_option("--step", a->step, "continuation step (sample spacing) in gamma")->default_val(1e-3);
  app.add_option("--check", a->check, "independent enumerations at these strains, checked against the map");
  app.add_option("--check-trials", a->check_trials, "trials of each --check enumeration (default --trials)");
  app.add_option("-o,--output", a->output, "output families file (HDF5)")->required();
  app.add_flag("--json", a->json, "print a JSON summary on stdout");
  app.callback([a] { run_families(*a); });
}

const bool registered = cli::register_command({"families", "complete family map phi_J(gamma) by continuation", setup_families});

}  // namespace
}  // namespace msfam
