// msfam orbits --map MAP.h5 [--json] [-o REPORT.h5]
//
// Periodic orbits, transients and basins of the integer-strain transition map written by
// `msfam transitions` (data/schema/map.md), docs/methods.md §7. Prints the orbit table (N, γ_t^max,
// T, <φ_J>, basin size) and the basin report; with --json one JSON object instead; with
// -o the full report (data/schema/orbits.md). When the observed transitions show
// splitting (or with --classes always) also SCCs, closed classes and absorption
// probabilities of the stochastic map. The analysis is O(K) and single-threaded;
// --threads is accepted for uniformity with the other stages.
#include <iostream>

#include "graph/orbit_report.hpp"
#include "graph/transition_map.hpp"
#include "io/cli.hpp"
#include "io/h5.hpp"
#include "io/map_file.hpp"
#include "io/orbits_file.hpp"

namespace {

struct Options {
  std::string map;
  std::string output;
  bool json = false;
  std::string classes = "auto";
  std::int64_t contraction_strain = -1;
  int threads = 0;
};

void run(const Options& opt) {
  namespace g = msfam::graph;
  (void)msfam::cli::resolve_threads(opt.threads);  // validates; the analysis is serial
  if (opt.contraction_strain < -1)
    throw msfam::cli::UsageError("--contraction-strain must be >= 0 (or -1 = automatic)");
  g::OrbitReportOptions ro;
  if (opt.classes == "auto")
    ro.classes = g::ClassesMode::automatic;
  else if (opt.classes == "always")
    ro.classes = g::ClassesMode::always;
  else if (opt.classes == "never")
    ro.classes = g::ClassesMode::never;
  else
    throw msfam::cli::UsageError("--classes must be auto, always or never, got '" + opt.classes + "'");
  ro.contraction_max_strain = opt.contraction_strain;
  if (!opt.output.empty()) msfam::cli::check_output_path(opt.output, {opt.map});

  const double t0 = msfam::cli::now_seconds();
  msfam::cli::note("orbits", "reading " + opt.map);
  const g::TransitionMap map = msfam::io::read_transition_map(opt.map);
  msfam::cli::note("orbits", "analysing " + std::to_string(map.states()) + " states");
  const g::OrbitReport report = g::make_orbit_report(map, ro);

  if (!opt.output.empty()) {
    msfam::io::H5Writer out(opt.output);
    msfam::cli::write_provenance(out, "orbits",
                                 {{"map", opt.map},
                                  {"classes", opt.classes},
                                  {"contraction_strain", opt.contraction_strain}});
    msfam::io::write_orbit_report(out, report);
    out.commit();
    msfam::cli::note("orbits", "wrote " + opt.output);
  }
  if (opt.json)
    msfam::cli::print_json(msfam::io::orbit_report_json(report));
  else
    std::cout << g::report_table(report);
  msfam::cli::note("orbits", "done in " + std::to_string(msfam::cli::now_seconds() - t0) + " s");
}

void setup(CLI::App& sub) {
  auto opt = std::make_shared<Options>();
  sub.add_option("--map", opt->map, "transition map file (msfam transitions)")->required();
  sub.add_option("-o,--output", opt->output, "write the report to this HDF5 file");
  sub.add_flag("--json", opt->json, "print one JSON object instead of the table");
  sub.add_option("--classes", opt->classes,
                 "stochastic analysis (SCCs, closed classes, absorption): auto (if the "
                 "transitions show splitting or repeats > 1), always, never")
      ->capture_default_str();
  sub.add_option("--contraction-strain", opt->contraction_strain,
                 "length of the contraction curve in strain units (-1 = until every start "
                 "is on its orbit)")
      ->capture_default_str();
  msfam::cli::add_threads_option(sub, opt->threads);
  sub.callback([opt] { run(*opt); });
}

const bool registered = msfam::cli::register_command(
    {"orbits", "periodic orbits, transients and basins of a transition map", setup});

}  // namespace
