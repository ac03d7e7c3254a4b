// msfam enumerate — distinct MS packings at one strain from random starts.
// msfam merge     — combine trial slices of one run (or state slices of one transitions
//                   run) into the file the whole run gives.
// msfam explore   — kick every known packing of a catalog and re-jam, add the symmetry
//                   images, until kicks rarely find a new class (sim/explore.hpp).
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <mutex>

#include <fmt/core.h>

#include "io/catalog_file.hpp"
#include "io/cli.hpp"
#include "io/files.hpp"
#include "io/map_file.hpp"
#include "io/parameters.hpp"
#include "mpi/distributed.hpp"
#include "mpi/mpi.hpp"
#include "sim/transitions.hpp"

namespace msfam {
namespace {

using cli::UsageError;

struct EnumerateArgs {
  int n = 6;
  double gamma = 0;
  std::int64_t trials = 10000;
  std::uint64_t seed = 1;
  int threads = 0;
  std::string protocol = "fast";
  std::string minimizer;  // empty: the protocol's default
  double alpha = 2.0;
  std::string trial_range;
  std::string output;
  bool json = false;
  double fingerprint_tolerance = 1e-8;
  double phi_start = 0.5;
  double until_complete = 0;        // 0: run every trial
  std::int64_t check_interval = 256;
  bool trials_given = false;        // --trials on the command line (a cap with --until-complete)
};

/// With --until-complete and no --trials, the cap: the stop rule, not a fixed trial count,
/// ends such a run (docs/methods.md §9).
constexpr std::int64_t kAdaptiveTrialCap = 10'000'000;

std::pair<std::int64_t, std::int64_t> parse_range(const std::string& s, std::int64_t trials) {
  if (s.empty()) return {0, trials};
  const auto range = cli::parse_range("--trial-range", s);
  if (range.second > trials)
    throw UsageError("--trial-range " + s + " goes past --trials " + std::to_string(trials) +
                     " (the slices of one run of --trials T lie in 0:T)");
  return range;
}

/// Trials that reached an MS packing only after a nudge and re-jam (docs/methods.md §10.9).
std::int64_t recovered_trials(const io::CatalogRun& run) {
  std::int64_t k = 0;
  for (const auto& t : run.result.trials) k += t.recoveries > 0 && t.state >= 0 ? 1 : 0;
  return k;
}

void print_table(const io::CatalogRun& run, double seconds) {
  const auto& cat = run.result.catalog;
  std::cout << fmt::format(
      "N = {}  gamma = {}  protocol = {}  seed = {}\n"
      "trials {}  MS packings {} ({} after a nudge)  distinct N_s = {}  distinct polarized N_s^p = {}  "
      "(predicted from symmetry: {})  {:.2f} s\n\n",
      run.n, run.gamma, run.protocol, run.seed, run.result.trials.size(), run.result.ms_packings,
      recovered_trials(run), cat.distinct(), cat.distinct_polarized(), cat.predicted_polarized(), seconds);
  const sim::Richness rs = sim::state_richness(cat), rc = sim::class_richness(cat);
  std::cout << fmt::format(
      "completeness: Good-Turing unseen mass {:.3g} (states) {:.3g} (classes); Chao1 total "
      "N_s^p {:.1f} +- {:.1f} [{:.1f}, {:.1f}], N_s {:.1f} +- {:.1f} [{:.1f}, {:.1f}]{}\n\n",
      rs.unseen_mass, rc.unseen_mass, rs.chao1, rs.chao1_sd, rs.chao1_lower, rs.chao1_upper,
      rc.chao1, rc.chao1_sd, rc.chao1_lower, rc.chao1_upper,
      run.result.complete ? "  (stopped: --until-complete reached)" : "");
  std::cout << fmt::format("{:>5} {:>18} {:>4} {:>8} {:>9} {:>7} {:>9}\n", "class", "phi_J", "N'",
                           "contacts", "frequency", "states", "predicted");
  const double ms = std::max<double>(1, static_cast<double>(run.result.ms_packings));
  for (std::size_t c = 0; c < cat.classes().size(); ++c) {
    const auto& cls = cat.classes()[c];
    const auto& p = cat.states()[static_cast<std::size_t>(cls.states.front())].packing;
    std::cout << fmt::format("{:>5} {:>18.15f} {:>4} {:>8} {:>9.5f} {:>7} {:>9}\n", c, p.phi_j,
                             p.backbone_size, p.contacts.size(), static_cast<double>(cls.count) / ms,
                             cls.states.size(), cls.predicted_states);
  }
}

nlohmann::json richness_json(const sim::Richness& r) {
  return {{"good_turing_unseen", r.unseen_mass}, {"singletons", r.f1},   {"doubletons", r.f2},
          {"chao1", r.chao1},                    {"chao1_sd", r.chao1_sd}, {"chao1_lower", r.chao1_lower},
          {"chao1_upper", r.chao1_upper}};
}

nlohmann::json summary(const io::CatalogRun& run, double seconds) {
  const auto& cat = run.result.catalog;
  const sim::Richness rs = sim::state_richness(cat), rc = sim::class_richness(cat);
  return {{"n", run.n},
          {"good_turing_unseen_polarized", rs.unseen_mass},
          {"good_turing_unseen_classes", rc.unseen_mass},
          {"chao1_polarized", rs.chao1},
          {"chao1_sd_polarized", rs.chao1_sd},
          {"chao1_classes", rc.chao1},
          {"chao1_sd_classes", rc.chao1_sd},
          {"richness_polarized", richness_json(rs)},
          {"richness_classes", richness_json(rc)},
          {"complete", run.result.complete},
          {"uncertain", cat.uncertain()},
          {"until_complete", run.parameters.value("until_complete", 0.0)},
          {"gamma", run.gamma},
          {"trials", run.result.trials.size()},
          {"ms_packings", run.result.ms_packings},
          {"recovered", recovered_trials(run)},
          {"distinct", cat.distinct()},
          {"distinct_polarized", cat.distinct_polarized()},
          {"predicted_polarized", cat.predicted_polarized()},
          {"seconds", seconds},
          {"protocol", run.protocol},
          {"seed", run.seed},
          {"audit", io::audit_json(io::audit_catalog(run).summary)}};
}

void run_enumerate(const EnumerateArgs& a) {
  cli::check_disks("--n", a.n);
  if (a.trials < 0) throw UsageError("--trials must be >= 0, got " + std::to_string(a.trials));
  cli::check_strain("--gamma", a.gamma);
  if (!(a.alpha > 1.0)) throw UsageError("--alpha must be > 1, got " + std::to_string(a.alpha));
  if (!(a.fingerprint_tolerance > 0)) throw UsageError("--fingerprint-tol must be > 0");
  if (a.output.empty()) throw UsageError("-o FILE.h5 is required");
  if (!(a.until_complete >= 0 && a.until_complete < 1))
    throw UsageError("--until-complete EPS needs 0 < EPS < 1 (0 = off)");
  if (a.check_interval < 1) throw UsageError("--check-interval must be >= 1");
  if (a.until_complete > 0 && !a.trial_range.empty())
    throw UsageError("--until-complete stops on the whole run's counts; it cannot be combined with --trial-range");
  sim::EnumerationOptions opt;
  try {
    opt.protocol = sim::ProtocolOptions::named(a.protocol);
    if (!a.minimizer.empty()) opt.protocol.set_minimizer(a.minimizer);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  opt.protocol.phi_start = a.phi_start;
  if (const std::string why = opt.protocol.validate(); !why.empty()) throw UsageError(why);
  if (mpi::root()) cli::check_output_path(a.output);  // only the root writes
  // With --until-complete, --trials is the cap (default kAdaptiveTrialCap if not given).
  const std::int64_t cap = a.until_complete > 0 && !a.trials_given ? kAdaptiveTrialCap : a.trials;
  const auto [begin, end] = parse_range(a.trial_range, cap);
  opt.n = a.n;
  opt.gamma = a.gamma;
  opt.alpha = a.alpha;
  opt.seed = a.seed;
  opt.trial_begin = begin;
  opt.trial_end = end;
  opt.threads = cli::resolve_threads(a.threads);
  opt.catalog.fingerprint_tolerance = a.fingerprint_tolerance;
  opt.until_complete = a.until_complete;
  opt.check_interval = a.check_interval;
  cli::Progress progress("enumerate", end - begin);
  opt.progress = [&](std::int64_t k) { progress.tick(k); };

  io::CatalogRun run;
  run.n = a.n;
  run.gamma = a.gamma;
  run.alpha = a.alpha;
  run.seed = a.seed;
  run.protocol = a.protocol;
  run.parameters = {{"n", a.n},
                    {"gamma", a.gamma},
                    {"alpha", a.alpha},
                    {"seed", a.seed},
                    {"trials", cap},
                    {"trial_begin", begin},
                    {"trial_end", end},
                    {"protocol", a.protocol},
                    {"ms_threshold", opt.analysis.ms_threshold},
                    {"phi_tolerance", opt.catalog.phi_tolerance},
                    {"fingerprint_tolerance", opt.catalog.fingerprint_tolerance},
                    {"position_tolerance", opt.catalog.position_tolerance},
                    {"until_complete", a.until_complete},
                    {"check_interval", a.check_interval}};
  run.parameters.update(io::protocol_parameters(opt.protocol));
  run.result = mpi::enumerate(opt, run);  // sim::enumerate, split over MPI ranks under mpirun
  progress.finish();
  if (!mpi::root()) return;
  // An adaptive run ends where it stopped: trial_end records the trials actually run.
  run.parameters["trial_end"] = begin + static_cast<std::int64_t>(run.result.trials.size());
  io::write_catalog(a.output, "enumerate", run);
  if (a.json) {
    nlohmann::json j = summary(run, run.result.seconds);
    if (mpi::distributed()) j["mpi"] = mpi::last_report();
    cli::print_json(j);
  } else
    print_table(run, run.result.seconds);
}

void setup_enumerate(CLI::App& app) {
  auto a = std::make_shared<EnumerateArgs>();
  app.add_option("--n", a->n, "number of disks (even, >= 2)")->required();
  app.add_option("--gamma", a->gamma, "shear strain of the cell")->default_val(0.0);
  app.add_option("--trials", a->trials,
                 "number of random starts (with --until-complete: the cap, default 1e7)")
      ->default_val(10000);
  app.add_option("--until-complete", a->until_complete,
                 "stop when the Good-Turing unseen probability mass over distinct states "
                 "(f1/n) is below EPS, checked every --check-interval trials")
      ->default_val(0.0);
  app.add_option("--check-interval", a->check_interval,
                 "trials between --until-complete checks (fixed, so any --threads stops alike)")
      ->default_val(256);
  app.add_option("--seed", a->seed, "random seed")->default_val(1)->check(cli::seed_validator());
  cli::add_threads_option(app, a->threads);
  app.add_option("--protocol", a->protocol, "jamming protocol: reference | fast | fast-adaptive | fast-coarse")->default_val("fast");
  app.add_option("--minimizer", a->minimizer, "override the protocol's minimizer: cg | fire | lm | gn (lm on the Gauss-Newton matrix)");
  app.add_option("--alpha", a->alpha, "pair-law exponent (2 = harmonic, 2.5 = Hertz)")->default_val(2.0);
  app.add_option("--phi-start", a->phi_start, "packing fraction of the random start")->default_val(0.5);
  app.add_option("--fingerprint-tol", a->fingerprint_tolerance,
                 "eigenvalue fingerprint tolerance, relative to the largest eigenvalue")
      ->default_val(1e-8);
  app.add_option("--trial-range", a->trial_range, "run only trials A:B (for slices; see merge)");
  app.add_option("-o,--output", a->output, "output catalog (HDF5)")->required();
  app.add_flag("--json", a->json, "print a JSON summary on stdout");
  CLI::App* self = &app;
  app.callback([a, self] {
    a->trials_given = self->count("--trials") > 0;
    run_enumerate(*a);
  });
}

void run_catalog_merge(const std::vector<std::string>& inputs, const std::string& output, bool json) {
  std::vector<io::CatalogRun> runs;
  for (const auto& path : inputs) {
    try {
      runs.push_back(io::read_catalog(path));
    } catch (const std::exception& e) {
      throw UsageError(e.what());
    }
  }
  // Slices of one run: equal parameters except the trial range (and the planned total,
  // so a run can be extended by later slices), with disjoint ranges.
  auto strip = [](nlohmann::json p) {
    p.erase("trial_begin");
    p.erase("trial_end");
    p.erase("trials");
    return p;
  };
  const nlohmann::json base = strip(runs.front().parameters);
  std::vector<std::pair<std::int64_t, std::int64_t>> ranges;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    if (runs[k].stage == "explore")
      throw UsageError(inputs[k] + " was written by explore: merge the trial slices first, then explore the merged catalog");
    if (strip(runs[k].parameters) != base)
      throw UsageError(inputs[k] + " was made with other parameters than " + inputs[0]);
    const std::int64_t b = runs[k].parameters.value("trial_begin", std::int64_t{0}),
                       e = runs[k].parameters.value("trial_end", std::int64_t{0});
    if (e - b != static_cast<std::int64_t>(runs[k].result.trials.size()))
      throw io::InputError(fmt::format("{}: trial range {}:{} but /trials has {} rows", inputs[k], b, e,
                                       runs[k].result.trials.size()));
    ranges.emplace_back(b, e);
  }
  std::sort(ranges.begin(), ranges.end());
  for (std::size_t k = 1; k < ranges.size(); ++k) {
    if (ranges[k].first < ranges[k - 1].second) throw UsageError("input trial ranges overlap");
    // A gap would make the merged file claim trials it does not hold (trial_begin:trial_end).
    if (ranges[k].first > ranges[k - 1].second)
      throw UsageError(fmt::format("input trial ranges leave a gap: {}:{} is missing", ranges[k - 1].second, ranges[k].first));
  }
  io::CatalogRun out = runs.front();
  std::vector<sim::EnumerationResult> slices;
  for (auto& r : runs) slices.push_back(std::move(r.result));
  out.result = sim::merge(std::move(slices), out.result.catalog.options());
  out.parameters["trial_begin"] = ranges.front().first;
  out.parameters["trial_end"] = ranges.back().second;
  std::int64_t total = 0;
  for (const auto& r : ranges) total += r.second - r.first;
  out.parameters["trials"] = total;
  io::write_catalog(output, "merge", out);
  if (json)
    cli::print_json(summary(out, out.result.seconds));
  else
    print_table(out, out.result.seconds);
}

/// Slices of one `transitions` run (--state-range) into the whole run's map
/// (docs/methods.md §5.2): the stored paths are replayed through sim::transition_map in
/// the whole run's order, so states are identified and numbered as there; a path no
/// slice sheared from exactly the start the whole run has (a new state whose first
/// finder lies in another slice) is sheared here.
void run_map_merge(const std::vector<std::string>& inputs, const std::string& output, const std::string& catalog_override,
                   int threads, bool json) {
  struct Slice {
    std::string path;
    nlohmann::json parameters;
    std::int64_t begin = 0, end = 0;
    std::vector<io::StoredPath> paths;
  };
  std::vector<Slice> slices;
  for (const auto& path : inputs) {
    Slice sl;
    sl.path = path;
    try {
      io::MapSlice stored = io::read_map_slice(path);
      if (stored.stage != "transitions")
        throw UsageError(path + " is not a transitions map (stage '" + stored.stage + "'): merge maps with maps");
      sl.parameters = std::move(stored.parameters);
      if (!sl.parameters.contains("state_begin"))
        throw UsageError(path + " has no state range (written before --state-range existed)");
      sl.begin = sl.parameters.at("state_begin").get<std::int64_t>();
      sl.end = sl.parameters.at("state_end").get<std::int64_t>();
      sl.paths = std::move(stored.paths);
    } catch (const UsageError&) {
      throw;
    } catch (const std::exception& e) {
      throw UsageError("cannot read map slice " + path + ": " + e.what());
    }
    if (io::without_state_range(sl.parameters) != io::without_state_range(slices.empty() ? sl.parameters : slices.front().parameters))
      throw UsageError(path + " was made with other parameters than " + slices.front().path + " (" +
                       io::first_difference(io::without_state_range(sl.parameters), io::without_state_range(slices.front().parameters)) +
                       " differs)");
    slices.push_back(std::move(sl));
  }
  std::vector<const Slice*> by_range;
  for (const auto& sl : slices) by_range.push_back(&sl);
  std::sort(by_range.begin(), by_range.end(), [](const Slice* x, const Slice* y) { return x->begin < y->begin; });
  for (std::size_t k = 1; k < by_range.size(); ++k)
    if (by_range[k]->begin < by_range[k - 1]->end)
      throw UsageError(fmt::format("state ranges overlap: {} has [{}, {}), {} has [{}, {})", by_range[k - 1]->path,
                                   by_range[k - 1]->begin, by_range[k - 1]->end, by_range[k]->path, by_range[k]->begin,
                                   by_range[k]->end));
  io::TransitionsSettings settings;
  try {
    settings = io::TransitionsSettings::from_parameters(slices.front().parameters);
  } catch (const std::exception& e) {
    throw UsageError(slices.front().path + ": " + e.what());
  }
  io::CatalogRun cat;
  const std::string catalog_path = catalog_override.empty() ? settings.catalog : catalog_override;
  try {
    cat = io::read_catalog(catalog_path);
  } catch (const std::exception& e) {
    throw UsageError("cannot read the slices' catalog " + catalog_path + " (give --catalog): " + e.what());
  }
  const int C = cat.result.catalog.distinct_polarized();
  std::int64_t covered = 0;
  for (const Slice* sl : by_range) {
    if (sl->begin != covered)
      throw UsageError(fmt::format("the slices leave states [{}, {}) out (next slice: {})", covered, sl->begin, sl->path));
    covered = sl->end;
  }
  if (covered != C)
    throw UsageError(fmt::format("the slices cover states [0, {}) but the catalog {} has {}", covered, catalog_path, C));
  settings.state_begin = 0;
  settings.state_end = C;
  sim::TransitionOptions opt = settings.options();
  opt.threads = cli::resolve_threads(threads);
  nlohmann::json params = slices.front().parameters;
  params["state_begin"] = 0;
  params["state_end"] = C;
  // The settings rebuilt from the file must give its parameters again: else this merge
  // would shear with other options than the slices did.
  if (const nlohmann::json rebuilt = settings.parameters(cat, opt); rebuilt != params)
    throw UsageError("cannot rebuild the slices' settings from their parameters (" + io::first_difference(rebuilt, params) +
                     " differs; other catalog, or slices of another msfam version)");
  io::FinishedPaths finished(settings.noise > 0);
  std::size_t stored = 0;
  for (auto& sl : slices) {
    stored += sl.paths.size();
    for (auto& p : sl.paths) finished.add(std::move(p));
  }
  // Every catalog start must be found: a miss means the slices were sheared from another catalog.
  for (int s = 0; s < C; ++s)
    for (int r = 0; r < settings.repeats; ++r)
      if (!finished.find(cat.result.catalog.states()[static_cast<std::size_t>(s)].packing, s, r))
        throw UsageError(fmt::format("no slice has the path of catalog state {} (repeat {}) from the state in {}: "
                                     "the slices were made from another catalog",
                                     s, r, catalog_path));
  std::mutex count_mutex;
  std::int64_t sheared = 0;
  opt.finished = [&](const sim::Packing& start, int state, int repeat) { return finished.find(start, state, repeat); };
  opt.path_done = [&](const sim::Packing&, const sim::PathOutcome&) {
    const std::lock_guard<std::mutex> lock(count_mutex);
    ++sheared;
  };
  const sim::Potential pot(sim::Disks{cat.result.catalog.states().front().packing.diameter}, sim::PairLaw{cat.alpha});
  const sim::TransitionResult res = sim::transition_map(pot, cat.result.catalog, opt);
  io::write_map_file(output, params, cat.n, res, settings);
  if (json) {
    nlohmann::json j = io::map_summary(res, cat.n, settings, opt.shear.event_driven);
    j.update({{"merged_slices", slices.size()},
              {"stored_paths", stored},
              {"restored_paths", res.paths.size() - static_cast<std::size_t>(sheared)},
              {"sheared_paths", sheared}});
    cli::print_json(j);
  } else {
    io::print_map_table(res, cat.n, settings);
  }
}

void run_merge(const std::vector<std::string>& inputs, const std::string& output, const std::string& catalog,
               int threads, bool json) {
  if (inputs.empty()) throw UsageError("merge needs at least one input file");
  std::vector<std::string> read = inputs;
  if (!catalog.empty()) read.push_back(catalog);
  cli::check_output_path(output, read);
  bool map = false;
  try {
    map = io::file_stage(inputs.front()) == "transitions";
  } catch (const std::exception& e) {
    throw UsageError(e.what());
  }
  if (map) return run_map_merge(inputs, output, catalog, threads, json);
  if (!catalog.empty()) throw UsageError("--catalog is for merging transition maps");
  run_catalog_merge(inputs, output, json);
}

void setup_merge(CLI::App& app) {
  auto inputs = std::make_shared<std::vector<std::string>>();
  auto output = std::make_shared<std::string>();
  auto catalog = std::make_shared<std::string>();
  auto threads = std::make_shared<int>(0);
  auto json = std::make_shared<bool>(false);
  app.add_option("inputs", *inputs, "catalog slices (enumerate --trial-range) or map slices (transitions --state-range)")
      ->required();
  app.add_option("-o,--output", *output, "merged catalog or map (HDF5)")->required();
  app.add_option("--catalog", *catalog, "map slices: their catalog, if not at the path they recorded");
  cli::add_threads_option(app, *threads);
  app.add_flag("--json", *json, "print a JSON summary on stdout");
  app.callback([=] { run_merge(*inputs, *output, *catalog, *threads, *json); });
}

struct ExploreArgs {
  std::string catalog;
  std::string output;
  std::string protocol;  // empty: the catalog's
  sim::ExploreOptions explore;
  int threads = 0;
  bool no_images = false;
  bool json = false;
};

void print_rounds(const sim::ExploreResult& x) {
  std::int64_t kicks = 0;
  for (const auto& r : x.rounds) kicks += r.kicks;
  std::cout << fmt::format("exploration: {} / {} (classes / states) before, {} / {} after; {} kicks in {} rounds, {:.1f} s; {}\n",
                           x.classes_before, x.states_before, x.rounds.empty() ? x.classes_before : x.rounds.back().classes,
                           x.rounds.empty() ? x.states_before : x.rounds.back().states, kicks, x.rounds.size(), x.seconds,
                           x.closed ? "closed (--until-complete reached)" : "NOT closed (stopped at --max-rounds)");
  std::cout << fmt::format("{:>5} {:>9} {:>10} {:>11} {:>10} {:>8} {:>8} {:>12} {:>8}\n", "round", "kicks", "new states",
                           "new classes", "new images", "classes", "states", "kick unseen", "seconds");
  for (const auto& r : x.rounds)
    std::cout << fmt::format("{:>5} {:>9} {:>10} {:>11} {:>10} {:>8} {:>8} {:>12.3g} {:>8.1f}\n", r.round, r.kicks, r.new_states,
                             r.new_classes, r.new_images, r.classes, r.states, r.unseen_mass, r.seconds);
  std::cout << "\n";
}

void run_explore(const ExploreArgs& a) {
  if (const std::string why = a.explore.validate(); !why.empty()) throw UsageError(why);
  cli::check_output_path(a.output, {a.catalog});
  io::CatalogRun run;
  try {
    run = io::read_catalog(a.catalog);
  } catch (const std::exception& e) {
    throw UsageError(std::string("cannot read catalog: ") + e.what());
  }
  if (run.result.catalog.distinct_polarized() == 0) throw UsageError("catalog has no states");
  const std::string protocol_spec = a.protocol.empty() ? run.protocol : a.protocol;
  sim::ProtocolOptions protocol;
  try {
    protocol = sim::ProtocolOptions::from_spec(protocol_spec);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  sim::ExploreOptions opt = a.explore;
  opt.images = !a.no_images;
  opt.threads = cli::resolve_threads(a.threads);
  opt.on_round = [](const sim::ExploreRound& r) {
    cli::note("explore", fmt::format("round {}: {} kicks, {} new states ({} images), {} new classes -> {} / {}, kick unseen mass {:.3g}, {:.1f} s",
                                     r.round, r.kicks, r.new_states, r.new_images, r.new_classes, r.classes, r.states, r.unseen_mass, r.seconds));
  };
  sim::AnalysisOptions analysis;
  analysis.ms_threshold = run.parameters.value("ms_threshold", analysis.ms_threshold);
  const sim::Potential pot(sim::Disks{run.result.catalog.states().front().packing.diameter}, sim::PairLaw{run.alpha});
  // A continued exploration keeps the settings of the earlier runs, oldest first.
  if (run.parameters.contains("explore")) {
    nlohmann::json& earlier = run.parameters["explore_earlier"];
    if (!earlier.is_array()) earlier = nlohmann::json::array();
    earlier.push_back(run.parameters["explore"]);
  }
  run.parameters["explore"] = {{"catalog", a.catalog},
                               {"protocol", protocol_spec},
                               {"kicks", opt.kicks},
                               {"decompress", opt.decompress},
                               {"amplitude", opt.amplitude},
                               {"until_complete", opt.until_complete},
                               {"max_rounds", opt.max_rounds},
                               {"images", opt.images},
                               {"seed", opt.seed},
                               {"protocol_parameters", io::protocol_parameters(protocol)}};
  // One round at a time, the file rewritten (atomically) after each: an interrupted
  // exploration keeps its finished rounds, and `explore --catalog OUT` continues it.
  sim::ExploreOptions one_round = opt;
  one_round.max_rounds = 1;
  sim::ExploreResult x = run.exploration.value_or(sim::ExploreResult{});
  for (int r = 0; r < opt.max_rounds; ++r) {
    x = sim::explore(run.result, pot, protocol, analysis, one_round, std::move(x));
    run.exploration = x;
    io::write_catalog(a.output, "explore", run);
    if (x.closed) break;
  }
  if (a.json) {
    nlohmann::json j = summary(run, x.seconds);
    nlohmann::json rounds = nlohmann::json::array();
    for (const auto& r : x.rounds)
      rounds.push_back({{"round", r.round}, {"kicks", r.kicks}, {"evaluations", r.evaluations}, {"new_states", r.new_states},
                        {"new_classes", r.new_classes}, {"new_images", r.new_images}, {"states", r.states},
                        {"classes", r.classes}, {"unseen_mass", r.unseen_mass}, {"seconds", r.seconds}});
    j["explore"] = {{"closed", x.closed},
                    {"states_before", x.states_before},
                    {"classes_before", x.classes_before},
                    {"states_found_by_trials", x.states_found(sim::FoundBy::Trial)},
                    {"states_found_by_kicks", x.states_found(sim::FoundBy::Kick)},
                    {"states_found_as_images", x.states_found(sim::FoundBy::Image)},
                    {"seed", opt.seed},
                    {"rounds", rounds}};
    cli::print_json(j);
  } else {
    print_rounds(x);
    print_table(run, x.seconds);
  }
}

void setup_explore(CLI::App& app) {
  auto a = std::make_shared<ExploreArgs>();
  app.add_option("--catalog", a->catalog, "catalog to explore (enumerate, merge or an earlier explore)")->required();
  app.add_option("-o,--output", a->output, "explored catalog (HDF5)")->required();
  app.add_option("--protocol", a->protocol, "re-jam protocol NAME[:MINIMIZER] (default: the catalog's)");
  app.add_option("--kicks", a->explore.kicks, "kicks per class (per state with --no-images) and round")->default_val(50);
  app.add_option("--decompress", a->explore.decompress, "start each re-jam at phi_J - this")->default_val(0.1);
  app.add_option("--amplitude", a->explore.amplitude, "largest random displacement per disk (small diameters)")->default_val(0.5);
  app.add_option("--until-complete", a->explore.until_complete,
                 "stop when the Good-Turing estimate over the kicks (classes reached by exactly one kick / kicks; states with --no-images) is below EPS")
      ->default_val(1e-5);
  app.add_option("--max-rounds", a->explore.max_rounds, "cap on the rounds (the file says whether it closed)")->default_val(200);
  app.add_flag("--no-images", a->no_images, "do not add the lattice-symmetry images of the states");
  app.add_option("--seed", a->explore.seed, "random seed of the kicks")->default_val(1)->check(cli::seed_validator());
  cli::add_threads_option(app, a->threads);
  app.add_flag("--json", a->json, "print a JSON summary on stdout");
  app.callback([a] { run_explore(*a); });
}

const bool registered_enumerate = cli::register_command(
    {"enumerate", "enumerate distinct MS packings at one strain", setup_enumerate});
const bool registered_merge = cli::register_command(
    {"merge", "merge catalog slices of one enumeration run, or map slices of one transitions run", setup_merge});
const bool registered_explore = cli::register_command(
    {"explore", "kick and re-jam every known packing, add its symmetry images, until kicks rarely find a new class", setup_explore});

}  // namespace
}  // namespace msfam
