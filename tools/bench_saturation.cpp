// msfam bench saturation — time to a complete catalog on one core (docs/methods.md §9,
// §10.14: a protocol is judged by its time to a complete catalog, not by packings per second).
//
// For each seed, trials 0, 1, 2, … of `msfam enumerate --seed S --threads 1` run one
// after another (run_trial, then Catalog::add, exactly as enumerate does) until the
// catalog holds the target numbers of eigenvalue classes and states — by default the
// published counts (docs/methods.md §4: N = 4 → 3/6, N = 6 → 20/68 at integer strain) — or
// --max-trials is reached. Reported per seed: the trials it took, their energy/gradient
// evaluations (deterministic, so comparable across the VM's speed swings) and the thread
// CPU time they took; per protocol: median, mean and largest of those over the seeds. The time
// is the catalog's making only (no HDF5 file, no finalize), i.e. what
// `enumerate --trials T --threads 1` spends in its trials for the T reported.
// --explore-every T interleaves exploration (sim/explore.hpp, `msfam explore`): after
// every T trials that left the catalog short of the target, one round of kicks (--kicks
// per class) and symmetry images; the kicks' evaluations and CPU time are counted with
// the trials'. It measures the time to a complete catalog by trials and exploration
// together (the frequencies then come from the trials alone).
// --threads K runs K seeds at once, each on one thread with its own CPU clock; the
// trials do not depend on K, the times may (two busy hardware threads can share a core),
// so the default is 1.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "io/cli.hpp"
#include "sim/catalog.hpp"
#include "sim/explore.hpp"
#include "sim/packing.hpp"

namespace msfam {
/// "NAME" or "NAME:MINIMIZER" items of a comma-separated list, labelled as given
/// (tools/cmd_bench.cpp); UsageError for an unknown one.
std::vector<std::pair<std::string, sim::ProtocolOptions>> bench_protocols(const std::string& list);

namespace {

using cli::UsageError;

struct SaturationArgs {
  int n = 6;
  double gamma = 0;
  std::string protocols = "fast-adaptive";
  int seeds = 12;
  std::uint64_t first_seed = 1;
  int classes = 0;  ///< 0: the published count for (n, gamma)
  int states = 0;
  std::int64_t max_trials = 200000;
  std::int64_t explore_every = 0;  ///< 0: trials only
  sim::ExploreOptions explore;     ///< kicks, decompress, amplitude of those rounds
  int threads = 1;
  bool json = false;
};

/// Published (N_s, N_s^p) at integer strain (docs/methods.md §4), the default targets.
std::optional<std::pair<int, int>> published_counts(int n, double gamma) {
  if (gamma != std::round(gamma)) return std::nullopt;
  if (n == 4) return std::pair{3, 6};
  if (n == 6) return std::pair{20, 68};
  return std::nullopt;
}

struct SeedRun {
  std::uint64_t seed = 0;
  bool reached = false;
  std::int64_t trials = 0;  ///< trials run (without exploration, the last one completed the catalog if reached)
  std::int64_t kicks = 0;   ///< exploration kicks run
  int classes = 0, states = 0;
  std::int64_t evaluations = 0;  ///< energy/gradient evaluations of those trials
  double cpu_seconds = 0;
};

SeedRun run_seed(const sim::Potential& pot, double gamma, const sim::ProtocolOptions& proto,
                 std::uint64_t seed, int classes, int states, std::int64_t max_trials,
                 std::int64_t explore_every, sim::ExploreOptions explore) {
  SeedRun r;
  r.seed = seed;
  sim::CatalogOptions catalog_options;
  catalog_options.ms_threshold = sim::AnalysisOptions{}.ms_threshold;  // as enumerate()
  sim::EnumerationResult run{sim::Catalog(catalog_options), {}, 0, 0, false};
  sim::Catalog& catalog = run.catalog;
  explore.seed = seed;
  explore.max_rounds = 1;  // one round per call, continued from the last
  sim::ExploreResult exploration;
  auto complete = [&] { return catalog.distinct() >= classes && catalog.distinct_polarized() >= states; };
  const double c0 = cli::thread_cpu_seconds();
  while (r.trials < max_trials && !r.reached) {
    sim::Packing p = sim::run_trial(pot, gamma, proto, seed, r.trials);
    r.evaluations += p.evaluations;
    if (p.mechanically_stable) catalog.add(std::move(p), r.trials);
    ++r.trials;
    r.reached = complete();
    if (!r.reached && explore_every > 0 && r.trials % explore_every == 0) {
      exploration = sim::explore(run, pot, proto, {}, explore, std::move(exploration));
      r.kicks += exploration.rounds.back().kicks;
      r.evaluations += exploration.rounds.back().evaluations;
      r.reached = complete();
    }
  }
  r.cpu_seconds = cli::thread_cpu_seconds() - c0;
  r.classes = catalog.distinct();
  r.states = catalog.distinct_polarized();
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t k = v.size() / 2;
  return v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

void run_saturation(const SaturationArgs& a) {
  cli::check_disks("--n", a.n);
  cli::check_strain("--gamma", a.gamma);
  if (a.seeds < 1) throw UsageError("--seeds must be >= 1");
  if (a.max_trials < 1) throw UsageError("--max-trials must be >= 1");
  if (a.explore_every < 0) throw UsageError("--explore-every must be >= 0");
  if (const std::string why = a.explore.validate(); !why.empty()) throw UsageError(why);
  if (a.classes < 0 || a.states < 0) throw UsageError("--classes and --states must be >= 0");
  int classes = a.classes, states = a.states;
  if (classes == 0 || states == 0) {
    const auto published = published_counts(a.n, a.gamma);
    if (!published)
      throw UsageError(fmt::format("no published counts for N = {} at gamma = {}: give --classes and --states", a.n, a.gamma));
    if (classes == 0) classes = published->first;
    if (states == 0) states = published->second;
  }
  const auto protocols = bench_protocols(a.protocols);
  if (protocols.empty()) throw UsageError("--protocols is empty");
  const int threads = cli::resolve_threads(a.threads);
  const sim::Potential pot(sim::Disks::bidisperse(a.n));
  nlohmann::json rows = nlohmann::json::array();
  if (!a.json)
    std::cout << fmt::format("target: {} classes, {} states (N = {}, gamma = {}); each seed on one thread\n", classes, states, a.n, a.gamma)
              << fmt::format("{:>14} {:>6} {:>8} {:>8} {:>9} {:>12} {:>10}\n", "protocol", "seed", "trials", "kicks", "found", "evaluations", "cpu-s");
  cli::note("bench saturation", fmt::format("{} seeds × {} protocols on {} threads", a.seeds, protocols.size(), threads));
  for (const auto& [label, proto] : protocols) {
    std::vector<SeedRun> runs(static_cast<std::size_t>(a.seeds));
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (int k = 0; k < a.seeds; ++k)
      runs[static_cast<std::size_t>(k)] = run_seed(pot, a.gamma, proto, a.first_seed + static_cast<std::uint64_t>(k),
                                                   classes, states, a.max_trials, a.explore_every, a.explore);
    std::vector<double> seconds, trials, evaluations;
    nlohmann::json per_seed = nlohmann::json::array();
    int reached = 0;
    for (const SeedRun& r : runs) {
      reached += r.reached ? 1 : 0;
      // A seed that did not get there within --max-trials counts with its budget: the
      // median and mean are then lower bounds, and the output says so (reached < seeds).
      seconds.push_back(r.cpu_seconds);
      trials.push_back(static_cast<double>(r.trials));
      evaluations.push_back(static_cast<double>(r.evaluations));
      per_seed.push_back({{"seed", r.seed}, {"reached", r.reached}, {"trials", r.trials}, {"kicks", r.kicks},
                          {"classes", r.classes}, {"states", r.states}, {"evaluations", r.evaluations},
                          {"cpu_seconds", r.cpu_seconds}});
      if (!a.json)
        std::cout << fmt::format("{:>14} {:>6} {:>8} {:>8} {:>4}/{:<4} {:>12} {:>10.3f}{}\n", label, r.seed, r.trials, r.kicks, r.classes,
                                 r.states, r.evaluations, r.cpu_seconds, r.reached ? "" : "  (not reached)");
    }
    double sum = 0;
    for (double s : seconds) sum += s;
    const nlohmann::json row = {{"protocol", label},
                                {"seeds", a.seeds},
                                {"reached", reached},
                                {"median_trials", median(trials)},
                                {"median_evaluations", median(evaluations)},
                                {"median_cpu_seconds", median(seconds)},
                                {"mean_cpu_seconds", sum / static_cast<double>(seconds.size())},
                                {"max_cpu_seconds", *std::max_element(seconds.begin(), seconds.end())},
                                {"per_seed", per_seed}};
    rows.push_back(row);
    if (!a.json)
      std::cout << fmt::format("{:>14} reached {}/{}; median {:.0f} trials, {:.0f} evaluations, {:.3f} s; mean {:.3f} s; max {:.3f} s\n",
                               label, reached, a.seeds, median(trials), median(evaluations), median(seconds),
                               row["mean_cpu_seconds"].get<double>(), row["max_cpu_seconds"].get<double>());
  }
  if (a.json)
    cli::print_json({{"benchmark", "saturation"}, {"n", a.n}, {"gamma", a.gamma}, {"classes", classes},
                     {"explore_every", a.explore_every}, {"kicks", a.explore.kicks},
                     {"decompress", a.explore.decompress}, {"amplitude", a.explore.amplitude},
                     {"states", states}, {"threads", threads}, {"first_seed", a.first_seed}, {"rows", rows}});
}

}  // namespace

void setup_bench_saturation(CLI::App& bench) {
  CLI::App* s = bench.add_subcommand("saturation", "time to a complete catalog on one core, over seeds");
  auto a = std::make_shared<SaturationArgs>();
  s->add_option("--n", a->n, "number of disks")->default_val(6);
  s->add_option("--gamma", a->gamma, "strain")->default_val(0.0);
  s->add_option("--protocols", a->protocols, "comma-separated protocols, each NAME or NAME:MINIMIZER")->default_val("fast-adaptive");
  s->add_option("--seeds", a->seeds, "number of seeds (first-seed, first-seed + 1, ...)")->default_val(12);
  s->add_option("--first-seed", a->first_seed, "first seed")->default_val(1);
  s->add_option("--classes", a->classes, "target eigenvalue classes N_s (default: the published count)");
  s->add_option("--states", a->states, "target states N_s^p (default: the published count)");
  s->add_option("--max-trials", a->max_trials, "give a seed up after this many trials")->default_val(200000);
  s->add_option("--explore-every", a->explore_every, "after every T trials short of the target, one round of exploration kicks (0 = trials only)")->default_val(0);
  s->add_option("--kicks", a->explore.kicks, "exploration kicks per class and round (2-5 measured best at N = 6, bench/RESULTS.md)")->default_val(3);
  s->add_option("--decompress", a->explore.decompress, "exploration: start each re-jam at phi_J - this")->default_val(0.1);
  s->add_option("--amplitude", a->explore.amplitude, "exploration: largest random displacement per disk")->default_val(0.5);
  s->add_option("--threads", a->threads, "seeds run at once, one per thread (0 = all cores; times are per thread, default 1 = a quiet core)")->default_val(1)->check(cli::threads_validator());
  s->add_flag("--json", a->json, "print JSON on stdout");
  s->callback([a] { run_saturation(*a); });
}

}  // namespace msfam
