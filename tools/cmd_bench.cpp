// msfam bench protocols — speed of the jamming protocols on one core: trials and MS
// packings per second, energy/gradient and Hessian evaluations per MS packing, MS yield.
// (bench accuracy: tools/bench_accuracy.cpp; bench saturation: tools/bench_saturation.cpp.)
// (Figures go into bench/RESULTS.md; speed is never asserted in tests.)
#include <iostream>
#include <sstream>

#include <fmt/core.h>

#include "io/cli.hpp"
#include "sim/packing.hpp"

namespace msfam {
void setup_bench_accuracy(CLI::App& bench);    // `bench accuracy`, tools/bench_accuracy.cpp
void setup_bench_saturation(CLI::App& bench);  // `bench saturation`, tools/bench_saturation.cpp

namespace {
using cli::UsageError;

/// Items of a comma-separated list; an empty item (",," or a trailing comma) is a usage
/// error rather than skipped, so "6,,10" is not silently "6,10".
std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) {
    if (item.empty()) throw UsageError("empty item in the list '" + s + "'");
    out.push_back(item);
  }
  if (!s.empty() && s.back() == ',') throw UsageError("empty item in the list '" + s + "'");
  return out;
}
}  // namespace

/// "NAME" or "NAME:MINIMIZER" (e.g. reference:gn) items of a comma-separated list, labelled
/// as given; UsageError for an unknown one. Shared with `bench saturation`.
std::vector<std::pair<std::string, sim::ProtocolOptions>> bench_protocols(const std::string& list) {
  std::vector<std::pair<std::string, sim::ProtocolOptions>> protocols;
  for (const auto& p : split(list)) {
    try {
      protocols.emplace_back(p, sim::ProtocolOptions::from_spec(p));
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
  }
  return protocols;
}

namespace {

struct BenchArgs {
  std::string sizes = "6,10,16,32";
  std::string protocols = "fast,reference";
  std::int64_t max_trials = 2000;
  double seconds = 5.0;
  std::uint64_t seed = 1;
  double gamma = 0;
  bool json = false;
};

void run_bench(const BenchArgs& a) {
  if (a.max_trials < 1) throw UsageError("--trials must be >= 1");
  if (!(a.seconds > 0)) throw UsageError("--seconds must be > 0");
  cli::check_strain("--gamma", a.gamma);
  std::vector<int> sizes;
  for (const auto& s : split(a.sizes)) {
    int n = 0;
    std::size_t used = 0;
    try {
      n = std::stoi(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (s.empty() || used != s.size())
      throw UsageError("--n takes a comma-separated list of even sizes, got '" + a.sizes + "'");
    cli::check_disks("--n", n);
    sizes.push_back(n);
  }
  if (sizes.empty()) throw UsageError("--n takes a comma-separated list of even sizes, got '" + a.sizes + "'");
  const auto protocols = bench_protocols(a.protocols);
  nlohmann::json rows = nlohmann::json::array();
  if (!a.json)
    std::cout << fmt::format("{:>4} {:>14} {:>7} {:>10} {:>12} {:>11} {:>12} {:>12} {:>10}\n", "N",
                             "protocol", "trials", "MS yield", "trials/cpu-s", "MS/cpu-s", "evals/MS",
                             "hessians/MS", "mins/MS");
  for (int n : sizes) {
    const sim::Potential pot(sim::Disks::bidisperse(n));
    for (const auto& [label, proto] : protocols) {
      std::int64_t trials = 0, ms = 0, evals = 0, hess = 0, mins = 0;
      const double t0 = cli::now_seconds(), c0 = cli::thread_cpu_seconds();
      double elapsed = 0;
      while (trials < a.max_trials && elapsed < a.seconds) {
        const sim::Packing p = sim::run_trial(pot, a.gamma, proto, a.seed, trials);
        ++trials;
        ms += p.mechanically_stable ? 1 : 0;
        evals += p.evaluations;
        hess += p.hessian_evaluations;
        mins += p.minimizations;
        elapsed = cli::now_seconds() - t0;
      }
      const double cpu = cli::thread_cpu_seconds() - c0;
      const double per_ms = ms ? 1.0 / static_cast<double>(ms) : 0.0;
      nlohmann::json row = {{"n", n},
                            {"protocol", label},
                            {"trials", trials},
                            {"ms_packings", ms},
                            {"ms_yield", static_cast<double>(ms) / static_cast<double>(trials)},
                            {"wall_seconds", elapsed},
                            {"cpu_seconds", cpu},
                            {"trials_per_cpu_second", static_cast<double>(trials) / cpu},
                            {"ms_per_cpu_second", static_cast<double>(ms) / cpu},
                            {"evaluations_per_ms", static_cast<double>(evals) * per_ms},
                            {"hessians_per_ms", static_cast<double>(hess) * per_ms},
                            {"minimizations_per_ms", static_cast<double>(mins) * per_ms}};
      rows.push_back(row);
      if (!a.json)
        std::cout << fmt::format("{:>4} {:>14} {:>7} {:>10.4f} {:>12.1f} {:>11.1f} {:>12.0f} {:>12.0f} {:>10.0f}\n",
                                 n, label, trials, row["ms_yield"].get<double>(),
                                 row["trials_per_cpu_second"].get<double>(),
                                 row["ms_per_cpu_second"].get<double>(),
                                 row["evaluations_per_ms"].get<double>(),
                                 row["hessians_per_ms"].get<double>(),
                                 row["minimizations_per_ms"].get<double>());
    }
  }
  if (a.json) cli::print_json({{"benchmark", "protocols"}, {"threads", 1}, {"gamma", a.gamma}, {"rows", rows}});
}

void setup_bench(CLI::App& app) {
  app.require_subcommand(1);
  CLI::App* p = app.add_subcommand("protocols", "jamming-protocol speed on one core");
  auto a = std::make_shared<BenchArgs>();
  p->add_option("--n", a->sizes, "comma-separated system sizes")->default_val("6,10,16,32");
  p->add_option("--protocols", a->protocols, "comma-separated protocols, each NAME or NAME:MINIMIZER (e.g. reference:gn)")->default_val("fast,reference");
  p->add_option("--trials", a->max_trials, "at most this many trials per row")->default_val(2000);
  p->add_option("--seconds", a->seconds, "at most this long (wall) per row")->default_val(5.0);
  p->add_option("--seed", a->seed, "random seed")->default_val(1)->check(cli::seed_validator());
  p->add_option("--gamma", a->gamma, "strain")->default_val(0.0);
  p->add_flag("--json", a->json, "print JSON on stdout");
  p->callback([a] { run_bench(*a); });
  setup_bench_accuracy(app);
  setup_bench_saturation(app);
}

const bool registered = cli::register_command({"bench", "benchmarks (protocols, accuracy, saturation)", setup_bench});

}  // namespace
}  // namespace msfam
