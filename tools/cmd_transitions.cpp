// msfam transitions — the integer-strain transition map of a γ = 0 catalog (docs/methods.md §5):
// every state sheared quasistatically to γ = 1 and identified in the catalog. Output:
// data/schema/map.md (read by `msfam orbits` and `msfam master chain`).
//
// Slices and checkpoints (docs/methods.md §5.2): `--state-range A:B` shears only catalog
// states A..B-1 (and the new states they lead to); `msfam merge` of the slices writes the
// whole run's file. The finished paths are written atomically to OUT.checkpoint.h5 every
// --checkpoint-every seconds; `--resume` restores them (or the paths of a finished OUT)
// and shears only the rest, so a killed run continues to the file the uninterrupted run
// writes.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <mutex>

#include <fmt/core.h>

#include "io/catalog_file.hpp"
#include "io/cli.hpp"
#include "io/files.hpp"
#include "io/map_file.hpp"
#include "mpi/distributed.hpp"
#include "mpi/mpi.hpp"
#include "sim/transitions.hpp"

namespace msfam {
namespace {

using cli::UsageError;

struct TransitionsArgs {
  io::TransitionsSettings settings;
  std::string output;
  std::string state_range;
  int threads = 0;
  double checkpoint_every = 300;
  bool resume = false;
  bool json = false;
};

/// The checkpoint beside the output: OUT.checkpoint.h5.
std::string checkpoint_path(const std::string& output) { return output + ".checkpoint.h5"; }

void run_transitions(const TransitionsArgs& a) {
  io::TransitionsSettings settings = a.settings;
  if (settings.catalog.empty()) throw UsageError("--catalog FILE.h5 is required");
  if (a.output.empty()) throw UsageError("-o FILE.h5 is required");
  if (!(a.checkpoint_every >= 0) || !std::isfinite(a.checkpoint_every))
    throw UsageError("--checkpoint-every must be >= 0 seconds");
  (void)settings.options();  // bad settings are reported before the catalog is read
  if (mpi::root()) cli::check_output_path(a.output, {settings.catalog});  // only the root writes
  io::CatalogRun cat;
  try {
    cat = io::read_catalog(settings.catalog);
  } catch (const std::exception& e) {
    throw UsageError(std::string("cannot read catalog: ") + e.what());
  }
  if (std::abs(cat.gamma - std::nearbyint(cat.gamma)) > 1e-12)
    throw UsageError(fmt::format("catalog is at gamma = {}, the map needs an integer-strain catalog", cat.gamma));
  const int C = cat.result.catalog.distinct_polarized();
  if (C == 0) throw UsageError("catalog has no states");
  settings.state_end = C;
  if (!a.state_range.empty()) {
    std::tie(settings.state_begin, settings.state_end) = cli::parse_range("--state-range", a.state_range);
    if (settings.state_end > C || settings.state_begin == settings.state_end)
      throw UsageError(fmt::format("--state-range {}: need 0 <= A < B <= {} (the catalog's states)", a.state_range, C));
  }
  sim::TransitionOptions opt = settings.options();
  opt.threads = cli::resolve_threads(a.threads);
  const nlohmann::json params = settings.parameters(cat, opt);

  // Restore the finished paths of a checkpoint, else of a finished map at -o (its path
  // table is a complete checkpoint), made with the same parameters.
  const std::string ckpt = checkpoint_path(a.output);
  io::allow_rewrite(ckpt);  // a resumed run reads its checkpoint and writes it again
  if (a.resume) io::allow_rewrite(a.output);  // --resume of a finished map reads -o and writes it
  io::FinishedPaths finished(settings.noise > 0);
  std::vector<io::StoredPath> done;  // what the next checkpoint holds
  const std::string source = !a.resume ? "" : std::filesystem::exists(ckpt) ? ckpt
                                            : std::filesystem::exists(a.output) ? a.output : "";
  if (!source.empty()) {
    io::Checkpoint c;
    try {
      c = io::read_checkpoint(source);
    } catch (const std::exception& e) {
      throw UsageError("--resume: cannot read " + source + ": " + e.what());
    }
    if (c.parameters != params)
      throw UsageError("--resume: " + source + " was made with other parameters (" +
                       io::first_difference(c.parameters, params) + " differs)");
    done = std::move(c.paths);
    for (const auto& p : done) finished.add(p);
  }
  const bool resumed = !source.empty();
  const std::size_t restored = done.size();
  std::mutex checkpoint_mutex;
  std::int64_t checkpoints = 0;
  double last_checkpoint = cli::now_seconds();
  opt.finished = [&](const sim::Packing& start, int state, int repeat) { return finished.find(start, state, repeat); };
  opt.path_done = [&](const sim::Packing& start, const sim::PathOutcome& o) {
    const std::lock_guard<std::mutex> lock(checkpoint_mutex);
    done.push_back({o, start.cell, start.x});
    if (cli::now_seconds() - last_checkpoint >= a.checkpoint_every) {
      io::write_checkpoint(ckpt, params, cat.n, done);
      last_checkpoint = cli::now_seconds();
      ++checkpoints;
    }
  };
  const sim::Potential pot(sim::Disks{cat.result.catalog.states().front().packing.diameter},
                           sim::PairLaw{cat.alpha});
  cli::Progress progress("transitions", (settings.state_end - settings.state_begin) * settings.repeats);
  opt.progress = [&](std::int64_t k) { progress.tick(k); };
  // sim::transition_map, split over MPI ranks under mpirun (the root checkpoints).
  const sim::TransitionResult res = mpi::transition_map(pot, cat.result.catalog, opt, params);
  progress.finish();
  if (!mpi::root()) return;
  io::write_map_file(a.output, params, cat.n, res, settings);
  std::error_code ignored;
  std::filesystem::remove(ckpt, ignored);  // the map holds everything the checkpoint did

  if (a.json) {
    nlohmann::json j = io::map_summary(res, cat.n, settings, opt.shear.event_driven);
    j.update({{"slice", settings.state_begin != 0 || settings.state_end != C},
              {"resumed", resumed},
              {"restored_paths", restored},
              {"sheared_paths", res.paths.size() - restored},
              {"checkpoints_written", checkpoints},
              {"checkpoint_every", a.checkpoint_every}});
    if (mpi::distributed()) j["mpi"] = mpi::last_report();
    cli::print_json(j);
  } else {
    io::print_map_table(res, cat.n, settings);
  }
}

void setup_transitions(CLI::App& app) {
  auto a = std::make_shared<TransitionsArgs>();
  io::TransitionsSettings& s = a->settings;
  app.add_option("--catalog", s.catalog, "catalog of MS packings at gamma = 0 (enumerate)")->required();
  app.add_option("-o,--output", a->output, "output map (HDF5, data/schema/map.md)")->required();
  app.add_option("--dgamma", s.dgamma, "strain step")->default_val(1e-3);
  app.add_option("--protocol", s.protocol, "re-jam protocol: reference | fast")->default_val("reference");
  app.add_option("--minimizer", s.minimizer, "minimizer of the re-jams: cg | fire | lm | gn (cg = the published reference protocol; gn = lm on the Gauss-Newton matrix)")->default_val("lm");
  app.add_option("--noise", s.noise, "Gaussian displacement width after each step (small diameters)")->default_val(0.0);
  app.add_option("--repeats", s.repeats, "noisy runs per start")->default_val(1);
  app.add_option("--seed", s.seed, "noise seed")->default_val(1)->check(cli::seed_validator());
  cli::add_threads_option(app, a->threads);
  app.add_option("--max-new", s.max_new, "largest number of new states to append")->default_val(1000);
  app.add_flag("!--no-follow-new", s.follow_new, "do not shear the new states found");
  app.add_option("--event-resolution", s.event_resolution, "bisection resolution of event strains")->default_val(1e-6);
  app.add_flag("--no-refine", s.no_refine, "do not bisect events (bracket = one strain step)");
  app.add_flag("--no-continuation", s.no_continuation, "re-jam with the protocol at every step");
  app.add_flag("--no-rattler-replacement", s.no_rattler_replacement,
               "do not re-place rattlers that overlap their cage when a continued network fails to be placed");
  app.add_flag("--stepping", s.stepping,
               "fixed strain steps of --dgamma with bisected events instead of the event-driven continuation");
  app.add_option("--max-step", s.max_step, "event-driven: largest strain step along a contact network")->default_val(0.02);
  app.add_option("--event-tolerance", s.event_tolerance, "event-driven: event strains located to within this")->default_val(1e-12);
  app.add_option("--jump-offset", s.jump_offset, "event-driven: a jump is re-jammed from the event state strained by this")->default_val(1e-6);
  app.add_option("--state-range", a->state_range,
                 "shear only catalog states A..B-1 (and the new states they reach): a slice for msfam merge");
  app.add_option("--checkpoint-every", a->checkpoint_every,
                 "write the finished paths to OUT.checkpoint.h5 every this many seconds (0: after every path)")
      ->default_val(300);
  app.add_flag("--resume", a->resume, "restore the paths of OUT.checkpoint.h5, else of a finished OUT (same parameters), and shear only the rest");
  app.add_flag("--json", a->json, "print a JSON summary on stdout");
  app.callback([a] { run_transitions(*a); });
}

const bool registered = cli::register_command(
    {"transitions", "integer-strain transition map of a gamma = 0 catalog", setup_transitions});

}  // namespace
}  // namespace msfam
