// msfam orbits --map MAP.h5 [--json] [-o REPORT.h5]
//
// Periodic orbits, transients and basins of the integer-strain transition map written by
// `msfam transitions` (data/schema/map.md), docs/methods.md §7. Prints the orbit table (N, γ_t^max,
// T, <φ_J>, basin size) and the basin report; with --json one JSON object instead; with
// -o the full report (data/schema/orbits.md); with --csv the orbit table as CSV (one row
// per orbit, with the map's provenance and how the starts were chosen). When the observed transitions show
// splitting (or with --classes always) also SCCs, closed classes and absorption
// probabilities of the stochastic map. The analysis is O(K) and single-threaded;
// --threads is accepted for uniformity with the other stages.
#include <fstream>
#include <iostream>

#include "graph/orbit_report.hpp"
#include "graph/transition_map.hpp"
#include "io/cli.hpp"
#include "io/files.hpp"
#include "io/map_file.hpp"
#include "io/orbits_file.hpp"
#include "msfam_version.hpp"

namespace {

struct Options {
  std::string map;
  std::string output;
  std::string csv;
  std::string start_selection;
  bool json = false;
  std::string classes = "auto";
  std::int64_t contraction_strain = -1;
  int threads = 0;
};

/// The CSV's comment lines: this command, the map's and (when it can still be read) its
/// catalog's command lines; and the start_selection column: --start-selection, else "every
/// state of the catalog".
msfam::io::OrbitTableProvenance table_provenance(const Options& opt,
                                                 const msfam::graph::OrbitReport& report) {
  msfam::io::OrbitTableProvenance p;
  p.comments.emplace_back("stage", "orbits --csv");
  p.comments.emplace_back("command_line", msfam::cli::command_line());
  p.comments.emplace_back("msfam_version", std::string(MSFAM_VERSION) + " " + MSFAM_GIT_DESCRIBE);
  p.comments.emplace_back("map", opt.map);
  const msfam::cli::FileProvenance map = msfam::cli::read_provenance(opt.map);
  for (const auto& [key, value] : map.strings)
    if (key != "stage") p.comments.emplace_back("map_" + key, value);
  std::string catalog;
  if (map.parameters.is_object() && map.parameters.contains("catalog") && map.parameters["catalog"].is_string())
    catalog = map.parameters["catalog"].get<std::string>();
  if (!catalog.empty()) {
    p.comments.emplace_back("catalog", catalog);
    try {  // the catalog is provenance only: a moved or deleted catalog is not an error
      const std::string line = msfam::cli::read_provenance(catalog).get("command_line");
      if (!line.empty()) p.comments.emplace_back("catalog_command_line", line);
    } catch (const std::exception&) {
      p.comments.emplace_back("catalog_command_line", "(catalog file not readable here)");
    }
  }
  p.start_selection = !opt.start_selection.empty()
                          ? opt.start_selection
                          : "every state of the catalog (" + std::to_string(report.catalog_states) + " states)";
  return p;
}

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
  if (!opt.csv.empty()) msfam::cli::check_output_path(opt.csv, {opt.map});
  if (!opt.csv.empty() && opt.csv == opt.output)
    throw msfam::cli::UsageError("--csv and -o name the same file " + opt.csv);

  const double t0 = msfam::cli::now_seconds();
  msfam::cli::note("orbits", "reading " + opt.map);
  const g::TransitionMap map = msfam::io::read_transition_map(opt.map);
  msfam::cli::note("orbits", "analysing " + std::to_string(map.states()) + " states");
  const g::OrbitReport report = g::make_orbit_report(map, ro);

  if (!opt.output.empty()) {
    msfam::io::write_orbits_file(opt.output,
                                 {{"map", opt.map}, {"classes", opt.classes}, {"contraction_strain", opt.contraction_strain}},
                                 report);
    msfam::cli::note("orbits", "wrote " + opt.output);
  }
  if (!opt.csv.empty()) {
    msfam::io::TempOutput out(opt.csv);  // removed on every error path and on SIGTERM
    std::ofstream f(out.path());
    msfam::io::write_orbit_table_csv(f, report, table_provenance(opt, report));
    f.close();
    if (!f) throw std::runtime_error("cannot write " + out.path());
    out.commit();
    msfam::cli::note("orbits", "wrote " + opt.csv);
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
  sub.add_option("--csv", opt->csv,
                 "write the orbit table (one row per orbit) to this CSV file (data/schema/orbits.md)");
  sub.add_option("--start-selection", opt->start_selection,
                 "how the start states were chosen, for the CSV's start_selection column "
                 "(default: every state of the catalog)");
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
