// msfam shear — quasistatic shear at zero pressure of catalog packings (docs/methods.md §5): φ_J(γ)
// per step, contact-network keys, positions at a stride, family-switch events. The file
// (data/schema/trajectory.md) is rewritten atomically every --checkpoint steps and holds
// the full state of every path, so `--resume` continues a killed run to the same result.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <fmt/core.h>
#include <unistd.h>

#include "io/catalog_file.hpp"
#include "io/cli.hpp"
#include "io/parameters.hpp"
#include "io/files.hpp"
#include "io/trajectory_file.hpp"
#include "sim/shear.hpp"

namespace msfam {
namespace {

using cli::UsageError;

struct ShearArgs {
  std::string input;
  std::vector<int> index;
  bool all = false;
  double gamma_max = 1.0;
  double dgamma = 1e-3;
  // Default re-jam: the reference protocol's φ bisection with LM minimizations (as fast
  // as, and more robust than, "fast" after small strain steps; bench/notes/2026-12-lab-notebook.md "## shear").
  std::string protocol = "reference";
  std::string minimizer = "lm";
  double noise = 0;
  std::uint64_t seed = 1;
  int frame_stride = 10;
  std::int64_t checkpoint = 200;
  bool resume = false;
  bool no_continuation = false;
  bool no_refine = false;
  bool no_rattler_replacement = false;
  int threads = 0;
  std::string output;
  bool json = false;
};


/// Restore the paths of a (checkpoint) file: the stored states analysed again (their
/// packing and network are not stored), recoveries and re-jam from the last record.
std::vector<sim::ShearPath> restore_paths(io::Trajectories stored, const sim::Potential& pot,
                                          const sim::ShearOptions& opt, int frame_stride) {
  for (auto& p : stored.paths) {
    p.frame_stride = frame_stride;
    sim::ShearState& s = p.current;
    sim::evaluate(pot, s, opt);
    if (!p.records.empty()) {
      s.recoveries = p.records.back().recoveries;
      s.rejam = p.records.back().rejam;
    }
  }
  return std::move(stored.paths);
}

/// Steps of one trajectory beyond which a run is refused as a typo (1e8 steps of the
/// N = 6 system take days; the step count must also fit the int64 step counters).
constexpr double kMaxShearSteps = 1e8;

nlohmann::json run_params(const ShearArgs& a, const sim::ShearOptions& opt, const std::vector<int>& starts) {
  nlohmann::json j = {{"input", a.input},       {"starts", starts}, {"gamma_max", a.gamma_max},
                      {"dgamma", a.dgamma},     {"protocol", a.protocol}, {"noise", a.noise},
                      {"seed", a.seed},         {"frame_stride", a.frame_stride}};
  j.update(io::shear_parameters(opt));
  return j;
}

void run_shear(const ShearArgs& a) {
  if (a.input.empty()) throw UsageError("--in CATALOG.h5 is required");
  if (a.output.empty()) throw UsageError("-o FILE.h5 is required");
  if (a.all == !a.index.empty()) throw UsageError("give exactly one of --index I (repeatable) or --all");
  cli::check_strain("--gamma-max", a.gamma_max);
  if (!(a.dgamma > 0 && a.dgamma <= 0.1)) throw UsageError("--dgamma must be in (0, 0.1]");
  if (!(a.noise >= 0) || !std::isfinite(a.noise)) throw UsageError("--noise must be >= 0");
  if (a.frame_stride < 0) throw UsageError("--frame-stride must be >= 0");
  if (a.checkpoint < 1) throw UsageError("--checkpoint must be >= 1");
  sim::ShearOptions opt;
  try {
    opt = sim::ShearOptions::for_protocol(a.protocol);
    if (!a.minimizer.empty()) opt.protocol.set_minimizer(a.minimizer);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  opt.dgamma = a.dgamma;
  opt.noise = a.noise;
  opt.seed = a.seed;
  opt.continuation = !a.no_continuation;
  opt.refine_events = !a.no_refine;
  opt.rattler_replacement = !a.no_rattler_replacement;
  if (const std::string why = opt.validate(); !why.empty()) throw UsageError(why);
  cli::check_output_path(a.output, {a.input});
  io::CatalogRun cat;
  try {
    cat = io::read_catalog(a.input);
  } catch (const std::exception& e) {
    throw UsageError(std::string("cannot read catalog: ") + e.what());
  }
  const auto& states = cat.result.catalog.states();
  const int K = static_cast<int>(states.size());
  if (K == 0) throw UsageError("catalog has no states");
  std::vector<int> starts;
  if (a.all)
    for (int k = 0; k < K; ++k) starts.push_back(k);
  else
    for (int i : a.index) {
      if (i < 0 || i >= K) throw UsageError(fmt::format("--index {} is out of range [0, {})", i, K));
      starts.push_back(i);
    }
  for (int s : starts)
    if (!(a.gamma_max > states[static_cast<std::size_t>(s)].packing.cell.gamma))
      throw UsageError("--gamma-max must exceed the catalog's strain");
  for (int s : starts)
    if ((a.gamma_max - states[static_cast<std::size_t>(s)].packing.cell.gamma) / a.dgamma > kMaxShearSteps)
      throw UsageError(fmt::format("--gamma-max / --dgamma would take more than {:g} steps per trajectory", kMaxShearSteps));
  const std::vector<double> diameter = states.front().packing.diameter;
  const sim::Potential pot(sim::Disks{diameter}, sim::PairLaw{cat.alpha});
  const nlohmann::json params = run_params(a, opt, starts);
  const int threads = cli::resolve_threads(a.threads);

  std::vector<sim::ShearPath> paths;
  bool resumed = false;
  if (a.resume && !std::filesystem::exists(a.output))
    std::fprintf(stderr, "msfam: warning: --resume: %s does not exist yet; starting from the catalog\n", a.output.c_str());
  if (a.resume && std::filesystem::exists(a.output)) {
    io::allow_rewrite(a.output);  // continued in place
    io::Trajectories stored;
    try {
      stored = io::read_trajectory_file(a.output);
    } catch (const io::InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw UsageError("--resume: cannot read " + a.output + ": " + e.what());
    }
    if (stored.parameters != params) throw UsageError("--resume: " + a.output + " was made with other parameters");
    if (stored.n != pot.n()) throw io::InputError(a.output + ": n = " + std::to_string(stored.n) + ", the catalog has " + std::to_string(pot.n()));
    paths = restore_paths(std::move(stored), pot, opt, a.frame_stride);
    resumed = true;
  } else {
    for (int s : starts) {
      const auto& p = states[static_cast<std::size_t>(s)].packing;
      paths.push_back(sim::start_path(sim::initial_state(pot, p.cell, p.x, opt), a.gamma_max,
                                      a.frame_stride, opt));
    }
  }
  const double t0 = cli::now_seconds();
  std::int64_t remaining = 0;
  for (const auto& p : paths) remaining += p.total_steps - p.current.step;
  cli::Progress progress("shear", remaining);
  const auto T = static_cast<std::int64_t>(paths.size());
  auto all_done = [&] {
    for (const auto& p : paths)
      if (!p.done()) return false;
    return true;
  };
  while (!all_done()) {
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (std::int64_t t = 0; t < T; ++t) {
      auto& p = paths[static_cast<std::size_t>(t)];
      sim::ShearOptions po = opt;
      po.stream = static_cast<std::uint64_t>(starts[static_cast<std::size_t>(t)]) << 32;
      const std::int64_t before = p.current.step;
      sim::advance_path(pot, p, a.checkpoint, po);
      progress.tick(p.current.step - before);
    }
    io::write_trajectory_file(a.output, params, cat.n, starts, paths, diameter, all_done());
  }
  if (paths.empty() || resumed) io::write_trajectory_file(a.output, params, cat.n, starts, paths, diameter, true);
  progress.finish();
  const double seconds = cli::now_seconds() - t0;
  std::int64_t jumps = 0, kinks = 0, cont = 0, viol = 0, notms = 0, steps = 0;
  for (const auto& p : paths) {
    for (const auto& e : p.events) {
      jumps += e.type == sim::EventType::Jump;
      kinks += e.type == sim::EventType::Kink;
      cont += e.type == sim::EventType::Continuous;
      viol += e.phi_violation;
    }
    for (const auto& r : p.records) notms += !r.ms;
    steps += p.current.step;
  }
  if (a.json) {
    cli::print_json({{"n", cat.n},
                     {"trajectories", paths.size()},
                     {"steps", steps},
                     {"jumps", jumps},
                     {"kinks", kinks},
                     {"continuous", cont},
                     {"jump_phi_violations", viol},
                     {"not_ms_steps", notms},
                     {"resumed", resumed},
                     {"seconds", seconds},
                     {"protocol", a.protocol},
                     {"dgamma", a.dgamma},
                     {"gamma_max", a.gamma_max},
                     {"noise", a.noise},
                     {"seed", a.seed}});
  } else {
    std::cout << fmt::format("N = {}  {} trajectories  {} steps  {} jumps  {} kinks  {} other  "
                             "{} jumps lowering phi_J  {} non-MS steps  {:.2f} s{}\n",
                             cat.n, paths.size(), steps, jumps, kinks, cont, viol, notms, seconds,
                             resumed ? "  (resumed)" : "");
  }
}

void setup_shear(CLI::App& app) {
  auto a = std::make_shared<ShearArgs>();
  app.add_option("--in", a->input, "catalog of MS packings (enumerate)")->required();
  app.add_option("--index", a->index, "catalog state to shear (repeatable)");
  app.add_flag("--all", a->all, "shear every catalog state");
  app.add_option("--gamma-max", a->gamma_max, "final strain")->default_val(1.0);
  app.add_option("--dgamma", a->dgamma, "strain step")->default_val(1e-3);
  app.add_option("--protocol", a->protocol, "re-jam protocol: reference | fast | fast-adaptive | fast-coarse (sim::ProtocolOptions::named)")->default_val("reference");
  app.add_option("--minimizer", a->minimizer, "minimizer of the re-jams: cg | fire | lm | gn (cg = the published reference protocol; gn = lm on the Gauss-Newton matrix)")->default_val("lm");
  app.add_option("--noise", a->noise, "Gaussian displacement width after each step (small diameters)")->default_val(0.0);
  app.add_option("--seed", a->seed, "noise seed")->default_val(1)->check(cli::seed_validator());
  app.add_option("--frame-stride", a->frame_stride, "store positions every K steps (0: never)")->default_val(10);
  app.add_option("--checkpoint", a->checkpoint, "rewrite the output every K steps")->default_val(200);
  app.add_flag("--resume", a->resume, "continue the run stored in the output file");
  app.add_flag("--no-continuation", a->no_continuation, "re-jam with the protocol at every step");
  app.add_flag("--no-refine", a->no_refine, "do not bisect event strains");
  app.add_flag("--no-rattler-replacement", a->no_rattler_replacement,
               "do not re-place rattlers that overlap their cage when a continued network fails to be placed");
  cli::add_threads_option(app, a->threads);
  app.add_option("-o,--output", a->output, "trajectory file (HDF5, data/schema/trajectory.md)")->required();
  app.add_flag("--json", a->json, "print a JSON summary on stdout");
  app.callback([a] { run_shear(*a); });
}

const bool registered = cli::register_command(
    {"shear", "quasistatic shear of catalog packings: phi_J(gamma), events", setup_shear});

}  // namespace
}  // namespace msfam
