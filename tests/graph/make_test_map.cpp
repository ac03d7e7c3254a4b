// Writes small transition-map files (data/schema/map.md) with the project's H5Writer, for
// cli_test.sh (msfam transitions does not exist yet). Usage:
//   make_test_map small|small_open|small_moved|many_orbits|noisy|bad_dest|no_phi OUT.h5
//   make_test_map random OUT.h5 K SEED
#include <cstdlib>
#include <iostream>
#include <random>
#include <string>

#include "graph/transition_map.hpp"
#include "io/cli.hpp"
#include "io/h5.hpp"
#include "io/map_file.hpp"
#include "io/orbits_file.hpp"

int main(int argc, char** argv) {
  using msfam::graph::TransitionMap;
  if (argc < 3) {
    std::cerr << "usage: make_test_map small|small_open|small_moved|many_orbits|noisy|bad_dest|no_phi|random OUT.h5 [K SEED]\n";
    return 2;
  }
  msfam::cli::set_command_line(argc, argv);
  const std::string kind = argv[1];
  TransitionMap m;
  m.n = 6;
  if (kind == "small" || kind == "small_open" || kind == "small_moved" || kind == "bad_dest" ||
      kind == "no_phi") {
    // 0 -> 1 -> 2 -> 2, 3 <-> 4, 5 -> unknown; catalog = 0..4 (same as test_orbit_report);
    // small_open: catalog = 0..5, so one start (5) is undetermined; small_moved: 0 -> 3
    // instead (start 0 moves to the other orbit, as a change of numerics might move it).
    m.catalog_states = kind == "small_open" ? 6 : 5;
    m.dest = {kind == "small_moved" ? 3 : 1, 2, 2, 4, 3, -1};
    m.phi_j = {0.80, 0.81, 0.84, 0.82, 0.83, 0.79};
    if (kind == "bad_dest") m.dest[3] = 17;
    m.transitions = msfam::graph::counts_from_functional(m.dest);
  } else if (kind == "many_orbits") {
    // Six fixed points whose basins hold 1, 1, 1, 2, 2 and 3 starts (f1 = 3, f2 = 2).
    m.catalog_states = 10;
    m.dest = {0, 1, 2, 3, 3, 5, 5, 7, 7, 7};
    m.phi_j = {0.80, 0.81, 0.82, 0.83, 0.84, 0.85, 0.86, 0.87, 0.88, 0.89};
    m.transitions = msfam::graph::counts_from_functional(m.dest);
  } else if (kind == "noisy") {
    m.n = 8;
    m.catalog_states = 3;
    m.repeats = 4;
    m.dest = {1, 1, 2, -1};
    m.phi_j = {0.8, 0.85, 0.83, 0.81};
    m.transitions.states = 4;
    m.transitions.from = {0, 0, 1, 2, 2, 3};
    m.transitions.to = {1, 2, 1, 2, 3, 3};
    m.transitions.count = {3, 1, 4, 2, 2, 4};
  } else if (kind == "random" && argc >= 5) {
    const std::int64_t k = std::atoll(argv[3]);
    std::mt19937_64 rng(static_cast<std::uint64_t>(std::atoll(argv[4])));
    m.catalog_states = k;
    m.dest.resize(static_cast<std::size_t>(k));
    m.phi_j.resize(static_cast<std::size_t>(k));
    for (std::int64_t i = 0; i < k; ++i) {
      std::uniform_int_distribution<std::int64_t> back(std::max<std::int64_t>(0, i - 3), std::max<std::int64_t>(0, i - 1));
      m.dest[static_cast<std::size_t>(i)] = i < 2 ? 1 - i : back(rng);
      m.phi_j[static_cast<std::size_t>(i)] = 0.8 + 0.05 * std::generate_canonical<double, 53>(rng);
    }
    m.transitions = msfam::graph::counts_from_functional(m.dest);
  } else {
    std::cerr << "make_test_map: unknown kind " << kind << "\n";
    return 2;
  }
  msfam::io::H5Writer out(argv[2]);
  msfam::cli::write_provenance(out, "transitions", {{"test_map", kind}});
  if (kind == "no_phi") {
    out.write("/map/dest", m.dest);
    out.attr("/", "n", m.n);
    out.attr("/", "states", m.states());
    out.attr("/", "catalog_states", m.catalog_states);
    out.attr("/", "repeats", m.repeats);
  } else {
    msfam::io::write_transition_map(out, m);
  }
  out.commit();
  return 0;
}
