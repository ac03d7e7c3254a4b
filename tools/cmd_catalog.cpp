// msfam catalog — one command for a complete catalog at one strain: trials until the
// discovery rate falls, then exploration rounds — contact-breaking moves of every state
// not broken yet (sim/contact_breaking.hpp), random restarts, kicks with several re-jam
// protocols — until the stop rule holds for every method (sim/enumerate.hpp,
// sim/explore.hpp, docs/methods.md §9).
//
// Resumable: the output is rewritten (atomically) after every chunk of trials and every
// exploration round, and the run continues from that file: re-running the same command
// on the same -o after a kill picks up at the last chunk or round. Every step starts
// from the file just written (read back), so an interrupted and resumed run computes
// exactly what an uninterrupted one does.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include <fmt/core.h>

#include "io/catalog_file.hpp"
#include "io/cli.hpp"
#include "io/files.hpp"
#include "io/parameters.hpp"

namespace msfam {
namespace {

using cli::UsageError;

struct CatalogArgs {
  int n = 6;
  double gamma = 0;
  std::uint64_t seed = 1;
  int threads = 0;
  std::string output;
  bool json = false;
  std::string trial_protocol = "fast";
  double trial_eps = 1e-3;
  std::int64_t trial_chunk = 4096;
  std::int64_t trial_cap = 10'000'000;
  std::string protocols = "fast,reference";
  std::string kicks = "50,10";
  std::string breaks = "fast,reference";  ///< re-jam protocols of the contact-breaking moves ("none": no such moves)
  std::string break_decompress = "0.02";  ///< φ decompressions of the contact-breaking re-jams (one move set per value)
  std::string break_depth;  ///< per --break protocol (or one for all; empty: 2 for the first, 1 for the others): 2 also breaks the unstable end vertices (sim/contact_breaking.hpp)
  std::string restarts = "fast";  ///< protocols of the random restarts of every round ("none": none)
  int restarts_per_round = 4096;
  double until_complete = 1e-5;
  int max_rounds = 200;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

/// The settings a resumed run must share with the file's (everything but --threads, --json).
nlohmann::json settings(const CatalogArgs& a) {
  return {{"n", a.n},
          {"gamma", a.gamma},
          {"seed", a.seed},
          {"trial_protocol", a.trial_protocol},
          {"trial_eps", a.trial_eps},
          {"trial_chunk", a.trial_chunk},
          {"trial_cap", a.trial_cap},
          {"protocols", a.protocols},
          {"kicks", a.kicks},
          {"break", a.breaks},
          {"break_decompress", a.break_decompress},
          {"break_depth", a.break_depth},
          {"restarts", a.restarts},
          {"restarts_per_round", a.restarts_per_round},
          {"until_complete", a.until_complete},
          {"max_rounds", a.max_rounds}};
}

/// Per-method tallies: which method added each class and state, and which classes only
/// one method (the trials, or the kicks of one protocol) reached.
nlohmann::json tallies(const io::CatalogRun& run) {
  const auto& cat = run.result.catalog;
  const auto& states = cat.states();
  const std::size_t C = cat.classes().size();
  const sim::ExploreResult empty;
  const sim::ExploreResult& x = run.exploration ? *run.exploration : empty;
  const std::size_t Q = x.protocol_hits.size();
  std::vector<std::string> names = x.protocols;
  names.resize(Q);
  // Hits per class and method: method 0 = trials, 1 + q = kicks of protocol q.
  std::vector<std::vector<std::int64_t>> reach(1 + Q, std::vector<std::int64_t>(C, 0));
  for (std::size_t s = 0; s < states.size(); ++s) {
    const auto c = static_cast<std::size_t>(states[s].class_id);
    reach[0][c] += states[s].count;
    for (std::size_t q = 0; q < Q; ++q) reach[1 + q][c] += s < x.protocol_hits[q].size() ? x.protocol_hits[q][s] : 0;
  }
  std::vector<int> only(1 + Q, 0), reached(1 + Q, 0);
  for (std::size_t c = 0; c < C; ++c) {
    int methods = 0;
    std::size_t which = 0;
    for (std::size_t m = 0; m <= Q; ++m)
      if (reach[m][c] > 0) {
        ++methods;
        which = m;
        ++reached[m];
      }
    if (methods == 1) ++only[which];
  }
  // How each state and class entered the catalog.
  std::map<std::string, int> states_by, classes_by;
  auto method_of = [&](std::size_t s) -> std::string {
    const sim::FoundBy f = s < x.found_by.size() ? x.found_by[s] : sim::FoundBy::Trial;
    if (f == sim::FoundBy::Trial) return "trials";
    if (f == sim::FoundBy::Image) return "images";
    const int q = s < x.found_by_protocol.size() ? x.found_by_protocol[s] : 0;
    const std::string name = q >= 0 && static_cast<std::size_t>(q) < Q ? names[static_cast<std::size_t>(q)] : std::string("?");
    // Contact-breaking and restart protocols are named break:NAME and restart:NAME.
    return f == sim::FoundBy::Kick ? "kicks_" + name : name;
  };
  for (std::size_t s = 0; s < states.size(); ++s) ++states_by[method_of(s)];
  for (const auto& cls : cat.classes()) {
    // The class entered with its first state in the order trial < kick < image.
    std::size_t best = static_cast<std::size_t>(cls.states.front());
    for (int s : cls.states) {
      const auto u = static_cast<std::size_t>(s);
      const auto rank = [&](std::size_t k) {
        const sim::FoundBy f = k < x.found_by.size() ? x.found_by[k] : sim::FoundBy::Trial;
        return f == sim::FoundBy::Trial ? 0 : f == sim::FoundBy::Image ? 2 : 1;
      };
      if (rank(u) < rank(best)) best = u;
    }
    ++classes_by[method_of(best)];
  }
  nlohmann::json per_protocol = nlohmann::json::object();
  for (std::size_t q = 0; q < Q; ++q) {
    std::int64_t kicks = 0, ms = 0;
    for (const auto& r : x.rounds) {
      kicks += q < r.protocol_kicks.size() ? r.protocol_kicks[q] : 0;
      ms += q < r.protocol_ms_packings.size() ? r.protocol_ms_packings[q] : 0;
    }
    const bool breaking = names[q].rfind("break:", 0) == 0, restart = names[q].rfind("restart:", 0) == 0;
    per_protocol[names[q]] = {{"move", breaking ? "contact-breaking" : restart ? "restart" : "kick"},
                              {"kicks", kicks},  // moves of this protocol (contact-breaking moves for break:NAME)
                              {"ms_packings", ms},
                              {"classes_reached", reached[1 + q]},
                              {"classes_only_this", only[1 + q]},
                              {"unseen_mass", x.rounds.empty() || q >= x.rounds.back().protocol_unseen_mass.size()
                                                  ? nlohmann::json(nullptr)
                                                  : nlohmann::json(x.rounds.back().protocol_unseen_mass[q])}};
  }
  return {{"states_found_by", states_by},
          {"classes_found_by", classes_by},
          {"trials", {{"classes_reached", reached[0]}, {"classes_only_this", only[0]}}},
          {"protocols", per_protocol}};
}

/// How completeness was judged (the record written to the file and to --json): the stop
/// rule's parts, each with what it measured. A catalog is closed when (1) the systematic
/// sweep is closed — every state's contact-breaking moves made with every move set, so
/// every single-contact-break neighbour of every state (through that move set's re-jam)
/// is in the catalog — and (2) for every kick and restart protocol the Good–Turing
/// estimate f1/n over classes (f1: classes it reached once or never, n: its MS moves) is
/// below --until-complete with n ≥ 1/EPS (docs/methods.md §9, "Stop rule").
/// The same f1/n is given for the trials and the contact-breaking move sets, for
/// information: their rule is the trial phase's --trial-eps and closure of the sweep.
nlohmann::json completeness(const io::CatalogRun& run, double until_complete) {
  const auto& cat = run.result.catalog;
  const std::size_t C = cat.classes().size();
  const sim::ExploreResult empty;
  const sim::ExploreResult& x = run.exploration ? *run.exploration : empty;
  auto estimate = [&](const std::vector<std::int64_t>& per_state, bool by_trials) {
    std::vector<std::int64_t> per_class(C, 0);
    for (std::size_t s = 0; s < cat.states().size(); ++s)
      per_class[static_cast<std::size_t>(cat.states()[s].class_id)] +=
          by_trials ? cat.states()[s].count : (s < per_state.size() ? per_state[s] : 0);
    std::int64_t n = 0, f1 = 0, never = 0;
    for (const std::int64_t h : per_class) {
      n += h;
      f1 += h == 1 ? 1 : 0;
      never += h == 0 ? 1 : 0;
    }
    return nlohmann::json{{"moves", n}, {"classes_once", f1}, {"classes_never", never},
                          {"unseen_mass", n > 0 ? static_cast<double>(f1 + never) / static_cast<double>(n) : 1.0}};
  };
  nlohmann::json methods = nlohmann::json::object();
  nlohmann::json trials = estimate({}, true);
  const sim::Richness rs = sim::state_richness(cat);
  trials["good_turing_states"] = rs.unseen_mass;
  trials["stopped_on_trial_eps"] = run.result.complete;
  methods["trials"] = trials;
  bool sweep_closed = true, estimates_hold = true;
  int move_sets = 0;
  double largest = 0;
  const std::string pooled = "restart:" + run.parameters.value("catalog", nlohmann::json::object()).value("trial_protocol", std::string("fast"));
  for (std::size_t q = 0; q < x.protocols.size() && q < x.protocol_hits.size(); ++q) {
    const std::string& name = x.protocols[q];
    // Restarts with the trials' protocol pool the trials' hits (sim/explore.hpp pool_trials).
    std::vector<std::int64_t> hits = x.protocol_hits[q];
    if (name == pooled)
      for (std::size_t s = 0; s < hits.size() && s < cat.states().size(); ++s) hits[s] += cat.states()[s].count;
    nlohmann::json m = estimate(hits, false);
    if (name == pooled) m["pools_trials"] = true;
    const double last = x.rounds.empty() || q >= x.rounds.back().protocol_unseen_mass.size()
                            ? 1.0 : x.rounds.back().protocol_unseen_mass[q];
    if (name.rfind("break:", 0) == 0) {
      ++move_sets;
      m["rule"] = "sweep";
      m["states_pending_fraction"] = last;
      m["holds"] = last == 0.0;
      sweep_closed = sweep_closed && last == 0.0;
    } else {
      const double n = m["moves"].get<double>();
      const bool holds = n * until_complete >= 1.0 && last < until_complete;
      m["rule"] = "good-turing";
      m["holds"] = holds;
      largest = std::max(largest, last);
      estimates_hold = estimates_hold && holds;
    }
    methods[name] = m;
  }
  const bool closed = run.exploration && run.exploration->closed;
  std::string judged;
  if (!run.exploration) judged = "not judged: the exploration has not run";
  else if (closed)
    judged = fmt::format("closed: the contact-breaking sweep of {} move set{} is closed (every state's moves made, every "
                         "neighbour in the catalog) and every kick and restart protocol's Good-Turing estimate is below {:g} "
                         "(largest {:.3g})", move_sets, move_sets == 1 ? "" : "s", until_complete, largest);
  else
    judged = fmt::format("NOT closed: sweep {}, Good-Turing estimates {} (largest {:.3g}, EPS {:g})",
                         sweep_closed ? "closed" : "open", estimates_hold ? "below EPS" : "not all below EPS", largest,
                         until_complete);
  return {{"closed", closed},
          {"sweep_closed", sweep_closed && move_sets > 0},
          {"estimates_below_eps", estimates_hold},
          {"until_complete", until_complete},
          {"largest_unseen_mass", largest},
          {"judged", judged},
          {"methods", methods}};
}

nlohmann::json summary(const io::CatalogRun& run, double until_complete) {
  const auto& cat = run.result.catalog;
  const nlohmann::json& rec = run.record;
  const bool closed = run.exploration && run.exploration->closed;
  std::int64_t kicks = 0, breaks = 0, restarts = 0;
  if (run.exploration) {
    const auto& names = run.exploration->protocols;
    for (const auto& r : run.exploration->rounds)
      for (std::size_t q = 0; q < r.protocol_kicks.size(); ++q) {
        const std::string name = q < names.size() ? names[q] : "";
        (name.rfind("break:", 0) == 0 ? breaks : name.rfind("restart:", 0) == 0 ? restarts : kicks) += r.protocol_kicks[q];
      }
  }
  nlohmann::json rounds = nlohmann::json::array();
  if (run.exploration)
    for (const auto& r : run.exploration->rounds)
      rounds.push_back({{"round", r.round}, {"kicks", r.kicks}, {"protocol_kicks", r.protocol_kicks},
                        {"new_states", r.new_states}, {"new_classes", r.new_classes}, {"states", r.states},
                        {"classes", r.classes}, {"unseen_mass", r.unseen_mass},
                        {"protocol_unseen_mass", r.protocol_unseen_mass}, {"seconds", r.seconds}});
  return {{"n", run.n},
          {"gamma", run.gamma},
          {"seed", run.seed},
          {"distinct", cat.distinct()},
          {"distinct_polarized", cat.distinct_polarized()},
          {"predicted_polarized", cat.predicted_polarized()},
          {"closed", closed},
          {"trials_complete", run.result.complete},
          {"trials", run.result.trials.size()},
          {"ms_packings", run.result.ms_packings},
          {"kicks", kicks},
          {"contact_breaking_moves", breaks},
          {"restarts", restarts},
          {"rounds", rounds},
          {"uncertain", cat.uncertain()},
          {"seconds", rec.value("seconds", 0.0)},
          {"cpu_seconds", rec.value("cpu_seconds", 0.0)},
          {"sessions", rec.value("sessions", 0)},
          {"methods", tallies(run)},
          {"completeness", completeness(run, until_complete)},
          {"audit", io::audit_json(io::audit_catalog(run).summary)}};
}

void run_catalog(const CatalogArgs& a) {
  const double wall0 = cli::now_seconds(), cpu0 = cli::process_cpu_seconds();
  cli::check_disks("--n", a.n);
  cli::check_strain("--gamma", a.gamma);
  if (a.output.empty()) throw UsageError("-o FILE.h5 is required");
  if (!(a.trial_eps > 0 && a.trial_eps < 1)) throw UsageError("--trial-eps must be in (0, 1)");
  if (a.trial_chunk < 1) throw UsageError("--trial-chunk must be >= 1");
  if (a.trial_cap < 1) throw UsageError("--trial-cap must be >= 1");
  const std::vector<std::string> names = a.protocols == "none" ? std::vector<std::string>{} : split(a.protocols);
  const std::vector<std::string> kick_items = split(a.kicks);
  if (names.empty() && a.breaks == "none" && a.restarts == "none")
    throw UsageError("--protocols, --break and --restarts cannot all be none");
  if (!names.empty() && kick_items.size() != names.size() && kick_items.size() != 1)
    throw UsageError("--kicks needs one count, or one per protocol of --protocols");
  std::vector<sim::ExploreProtocol> protocols;
  sim::ProtocolOptions trial_protocol;
  try {
    trial_protocol = sim::ProtocolOptions::from_spec(a.trial_protocol);
    for (std::size_t q = 0; q < names.size(); ++q) {
      sim::ExploreProtocol p{names[q], sim::ProtocolOptions::from_spec(names[q]), 0, sim::MoveKind::Kick, {}};
      p.kicks = std::stoi(kick_items[kick_items.size() == 1 ? 0 : q]);
      if (p.kicks < 1) throw UsageError("--kicks must be >= 1");
      protocols.push_back(p);
    }
    // Contact-breaking moves (sim/contact_breaking.hpp), after the kick protocols.
    // One move set per (protocol, decompression): break:NAME, or break:NAME@D when
    // --break-decompress lists more than one value.
    const std::vector<std::string> decompressions = split(a.break_decompress);
    if (decompressions.empty()) throw UsageError("--break-decompress needs at least one value");
    const std::vector<std::string> break_names = a.breaks == "none" ? std::vector<std::string>{} : split(a.breaks);
    const std::vector<std::string> depths = split(a.break_depth);
    if (!depths.empty() && depths.size() != 1 && depths.size() != break_names.size())
      throw UsageError("--break-depth needs one value, or one per protocol of --break");
    for (std::size_t b = 0; b < break_names.size(); ++b) {
      const std::string& name = break_names[b];
      // Default: depth 2 with the first protocol (the cheap re-jam), 1 with the others.
      const std::string depth = depths.empty() ? (b == 0 ? "2" : "1") : depths[depths.size() == 1 ? 0 : b];
      if (depth != "1" && depth != "2") throw UsageError("--break-depth values must be 1 or 2");
        for (const std::string& d : decompressions) {
          sim::ExploreProtocol p{decompressions.size() == 1 ? "break:" + name : "break:" + name + "@" + d,
                                 sim::ProtocolOptions::from_spec(name), 0, sim::MoveKind::ContactBreak, {}};
          p.breaking.decompress = std::stod(d);
          p.breaking.depth = std::stoi(depth);
          if (const std::string why = p.breaking.validate(); !why.empty()) throw UsageError("--break-decompress: " + why);
          protocols.push_back(p);
        }
    }
    if (a.restarts != "none")
      for (const std::string& name : split(a.restarts)) {
        sim::ExploreProtocol p{"restart:" + name, sim::ProtocolOptions::from_spec(name), a.restarts_per_round, sim::MoveKind::Restart, {}};
        p.move = sim::MoveKind::Restart;
        p.pool_trials = name == a.trial_protocol;  // the same random process as the trials (sim/explore.hpp)
        protocols.push_back(p);
      }
    if (protocols.size() > 8) throw UsageError("at most 8 protocols in --protocols, --break and --restarts together");
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  sim::ExploreOptions xopt;
  xopt.until_complete = a.until_complete;
  xopt.max_rounds = a.max_rounds;
  xopt.seed = a.seed;
  xopt.threads = cli::resolve_threads(a.threads);
  if (const std::string why = xopt.validate(); !why.empty()) throw UsageError(why);
  cli::check_output_path(a.output);
  io::allow_rewrite(a.output);  // completed in place: read back after every checkpoint
  const nlohmann::json want = settings(a);

  io::CatalogRun run;
  const bool resume = std::filesystem::exists(a.output);
  if (resume) {
    try {
      run = io::read_catalog(a.output);
    } catch (const std::exception& e) {
      throw UsageError(a.output + " exists and is not a catalog file to continue: " + e.what());
    }
    if (run.stage != "catalog" || !run.parameters.contains("catalog") || run.parameters["catalog"] != want)
      throw UsageError(a.output + " exists and was not made by `msfam catalog` with these settings; remove it or choose another -o");
  } else {
    run.n = a.n;
    run.gamma = a.gamma;
    run.alpha = 2.0;
    run.seed = a.seed;
    run.protocol = a.trial_protocol;
    sim::AnalysisOptions analysis;
    sim::CatalogOptions copt;
    run.parameters = {{"n", a.n},
                      {"gamma", a.gamma},
                      {"alpha", 2.0},
                      {"seed", a.seed},
                      {"protocol", a.trial_protocol},
                      {"ms_threshold", analysis.ms_threshold},
                      {"phi_tolerance", copt.phi_tolerance},
                      {"fingerprint_tolerance", copt.fingerprint_tolerance},
                      {"position_tolerance", copt.position_tolerance},
                      {"check_interval", a.trial_chunk},
                      {"trial_begin", 0},
                      {"trial_end", 0},
                      {"trials", 0},
                      {"catalog", want}};
    run.parameters.update(io::protocol_parameters(trial_protocol));
    nlohmann::json pp = nlohmann::json::object();
    for (const auto& p : protocols) pp[p.name] = io::protocol_parameters(p.options);
    run.parameters["explore_protocols"] = pp;
    run.record = {{"phase", "trials"}, {"seconds", 0.0}, {"cpu_seconds", 0.0}, {"sessions", 0},
                  {"trial_chunks", nlohmann::json::array()}, {"explore_rounds", nlohmann::json::array()}};
  }
  run.result.complete = run.record.value("trials_stopped_on_eps", false);
  run.record["sessions"] = run.record.value("sessions", 0) + 1;
  const double seconds_before = run.record.value("seconds", 0.0), cpu_before = run.record.value("cpu_seconds", 0.0);
  // Write, then continue from what was written (identical whether or not a kill came between).
  auto checkpoint = [&](const std::string& phase) {
    run.record["phase"] = phase;
    run.record["completeness"] = completeness(run, a.until_complete);
    run.record["seconds"] = seconds_before + (cli::now_seconds() - wall0);
    run.record["cpu_seconds"] = cpu_before + (cli::process_cpu_seconds() - cpu0);
    io::write_catalog(a.output, "catalog", run);
    const nlohmann::json record = run.record;
    run = io::read_catalog(a.output);
    run.record = record;
    // The reader does not restore `complete` (enumerate's flag); the record keeps it.
    run.result.complete = run.record.value("trials_stopped_on_eps", false);
  };
  const sim::Potential pot(sim::Disks::bidisperse(a.n), sim::PairLaw{2.0});
  sim::AnalysisOptions analysis;
  analysis.ms_threshold = run.parameters.value("ms_threshold", analysis.ms_threshold);

  // 1. Trials, chunk by chunk, until the Good–Turing estimate over states falls below
  //    --trial-eps (with n ≥ 1/eps MS packings), or the cap.
  while (run.record.value("phase", "trials") == "trials") {
    const auto begin = static_cast<std::int64_t>(run.result.trials.size());
    const std::int64_t end = std::min(a.trial_cap, begin + a.trial_chunk);
    sim::EnumerationOptions opt;
    opt.n = a.n;
    opt.gamma = a.gamma;
    opt.seed = a.seed;
    opt.trial_begin = begin;
    opt.trial_end = end;
    opt.threads = xopt.threads;
    opt.protocol = trial_protocol;
    opt.analysis = analysis;
    opt.catalog = run.result.catalog.options();
    sim::EnumerationResult slice = sim::enumerate(opt);
    if (begin == 0) {
      run.result = std::move(slice);
    } else {
      std::vector<sim::EnumerationResult> parts;
      parts.push_back(std::move(run.result));
      parts.push_back(std::move(slice));
      run.result = sim::merge(std::move(parts), opt.catalog);
    }
    const sim::Richness rs = sim::state_richness(run.result.catalog);
    const bool done = static_cast<double>(run.result.ms_packings) * a.trial_eps >= 1.0 && rs.unseen_mass < a.trial_eps;
    run.result.complete = done;
    run.record["trials_stopped_on_eps"] = done;
    run.parameters["trial_end"] = end;
    run.parameters["trials"] = end;
    run.record["trial_chunks"].push_back({{"trials", end}, {"classes", run.result.catalog.distinct()},
                                          {"states", run.result.catalog.distinct_polarized()},
                                          {"unseen_mass", rs.unseen_mass},
                                          {"cpu_seconds", cpu_before + (cli::process_cpu_seconds() - cpu0)}});
    cli::note("catalog", fmt::format("trials {}: {} / {}, Good-Turing (states) {:.3g}", end, run.result.catalog.distinct(),
                                     run.result.catalog.distinct_polarized(), rs.unseen_mass));
    checkpoint(done || end >= a.trial_cap ? "explore" : "trials");
  }
  // 2. Exploration rounds with every protocol until each one's stop rule holds.
  sim::ExploreOptions one_round = xopt;
  one_round.max_rounds = 1;
  while (run.record.value("phase", "") == "explore") {
    sim::ExploreResult x = run.exploration.value_or(sim::ExploreResult{});
    x = sim::explore(run.result, pot, protocols, analysis, one_round, std::move(x));
    const sim::ExploreRound& r = x.rounds.back();
    // Per protocol (in /explore/protocols order): moves, CPU seconds and what they added,
    // for the discovery curves (tools/plot_catalog_discovery.py).
    const sim::RoundCost& cost = x.costs.back();
    run.record["explore_protocols"] = x.protocols;
    run.record["explore_rounds"].push_back({{"round", r.round}, {"kicks", r.kicks}, {"classes", r.classes},
                                            {"states", r.states}, {"unseen_mass", r.unseen_mass},
                                            {"cpu_seconds", cpu_before + (cli::process_cpu_seconds() - cpu0)},
                                            {"protocol_kicks", r.protocol_kicks},
                                            {"protocol_cpu_seconds", cost.protocol_cpu_seconds},
                                            {"protocol_new_classes", cost.protocol_new_classes},
                                            {"protocol_new_states", cost.protocol_new_states},
                                            {"protocol_paths", cost.protocol_paths},
                                            {"protocol_repeats", cost.protocol_repeats},
                                            {"images_cpu_seconds", cost.images_cpu_seconds}});
    cli::note("catalog", fmt::format("round {}: {} kicks -> {} / {}, unseen mass {:.3g}", r.round, r.kicks, r.classes,
                                     r.states, r.unseen_mass));
    const bool stop = x.closed || static_cast<int>(x.rounds.size()) >= a.max_rounds;
    run.exploration = std::move(x);
    checkpoint(stop ? "done" : "explore");
  }
  const nlohmann::json j = summary(run, a.until_complete);
  if (a.json) {
    cli::print_json(j);
  } else {
    std::cout << fmt::format("N = {}  gamma = {}  seed = {}: {} classes / {} states ({} predicted), {} trials, {} kicks, {}; "
                             "{:.1f} s, {:.1f} CPU-s\n",
                             a.n, a.gamma, a.seed, j["distinct"].get<int>(), j["distinct_polarized"].get<int>(),
                             j["predicted_polarized"].get<int>(), j["trials"].get<std::int64_t>(), j["kicks"].get<std::int64_t>(),
                             j["closed"].get<bool>() ? "closed" : "NOT closed (--max-rounds)", j["seconds"].get<double>(),
                             j["cpu_seconds"].get<double>());
    std::cout << j["completeness"]["judged"].get<std::string>() << "\n";
    std::cout << j["methods"].dump(1) << "\n" << j["audit"].dump(1) << "\n";
  }
}

void setup_catalog(CLI::App& app) {
  auto a = std::make_shared<CatalogArgs>();
  app.add_option("--n", a->n, "number of disks (even, >= 2)")->required();
  app.add_option("--gamma", a->gamma, "shear strain of the cell")->default_val(0.0);
  app.add_option("-o,--output", a->output, "catalog (HDF5); an existing file of an interrupted run is continued")->required();
  app.add_option("--seed", a->seed, "random seed (trials and kicks)")->default_val(1)->check(cli::seed_validator());
  cli::add_threads_option(app, a->threads);
  app.add_flag("--json", a->json, "print a JSON summary on stdout");
  app.add_option("--trial-protocol", a->trial_protocol, "protocol of the random trials NAME[:MINIMIZER]")->default_val("fast");
  app.add_option("--trial-eps", a->trial_eps,
                 "stop the trials when the Good-Turing unseen mass over states is below this (checked every --trial-chunk trials)")
      ->default_val(1e-3);
  app.add_option("--trial-chunk", a->trial_chunk, "trials per chunk (the file is rewritten after each)")->default_val(4096);
  app.add_option("--trial-cap", a->trial_cap, "at most this many trials")->default_val(10'000'000);
  app.add_option("--protocols", a->protocols, "re-jam protocols of the kicks, comma-separated NAME[:MINIMIZER], or none")
      ->default_val("fast,reference");
  app.add_option("--kicks", a->kicks, "kicks per class and round, one per protocol (or one for all)")->default_val("50,10");
  app.add_option("--break", a->breaks,
                 "re-jam protocols of the contact-breaking moves (one per contact of every isostatic state, made once), "
                 "comma-separated NAME[:MINIMIZER], or none")
      ->default_val("fast,reference");
  app.add_option("--break-decompress", a->break_decompress,
                 "decompressions in phi of the contact-breaking re-jams, comma-separated (each value is a move set of "
                 "its own with every --break protocol)")
      ->default_val("0.02");
  app.add_option("--break-depth", a->break_depth,
                 "per --break protocol, comma-separated (or one for all): 1, one contact-breaking move per edge of every "
                 "state; 2, also the edges of every end vertex whose re-jam left it (default: 2 for the first --break "
                 "protocol, 1 for the others)");
  app.add_option("--restarts", a->restarts,
                 "protocols of the random restarts of every exploration round (trials on streams of their own, a method of "
                 "the stop rule), comma-separated NAME[:MINIMIZER], or none")
      ->default_val("fast");
  app.add_option("--restarts-per-round", a->restarts_per_round, "random restarts per protocol and round")
      ->default_val(4096)
      ->check(CLI::Range(1, 100'000'000));
  app.add_option("--until-complete", a->until_complete,
                 "stop the exploration when, for every protocol, the Good-Turing estimate over its kicks (classes it "
                 "reached once or never, over its kicks) is below EPS")
      ->default_val(1e-5);
  app.add_option("--max-rounds", a->max_rounds, "cap on the exploration rounds (the file says whether it closed)")->default_val(200);
  app.callback([a] { run_catalog(*a); });
}

const bool registered_catalog = cli::register_command(
    {"catalog", "complete catalog at one strain: trials, then exploration with several protocols until closed (resumable)",
     setup_catalog});

}  // namespace
}  // namespace msfam
