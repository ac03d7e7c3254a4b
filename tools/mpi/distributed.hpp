#pragma once
// The msfam stages that run over the ranks of an MPI job (docs/methods.md §12), each a
// drop-in for its serial function: at the root the serial result, bit for bit, for any
// number of ranks and threads; on the other ranks an empty result (only the root writes
// and prints). Outside a distributed run (mpi.hpp) each simply calls the serial function.
//
// Results travel between ranks as in-memory HDF5 files in the layout of the slice files
// (io::H5Writer(InMemory), data/schema/catalog.md, data/schema/map.md), so the root
// assembles exactly what `msfam merge` assembles from slice files.
#include <string>

#include <nlohmann/json.hpp>

#include "io/catalog_file.hpp"
#include "sim/enumerate.hpp"
#include "sim/transitions.hpp"

namespace msfam::mpi {

/// sim::enumerate: rank r runs block r (mpi::block) of the trials [opt.trial_begin,
/// opt.trial_end); the root merges the slices in trial order (sim::merge). `header` is
/// the run's catalog file without its result (n, gamma, alpha, seed, protocol,
/// parameters): what a slice file needs. The adaptive stop (until_complete) is not
/// distributed: a usage error under more than one rank.
sim::EnumerationResult enumerate(const sim::EnumerationOptions& opt, const io::CatalogRun& header);

/// sim::transition_map, round by round (docs/methods.md §12.2): the root replays every
/// finished path (opt.finished, then the paths gathered so far) through
/// sim::transition_map and lists the unfinished tasks of the first round that has any —
/// they and their state numbers are then those of the serial run; the ranks shear them
/// round-robin, the root gathers the paths (and hands each to opt.path_done, e.g. the
/// checkpoint) and replays again, until no task is left: that last replay is the result.
/// `parameters` (the map file's) must agree on every rank.
sim::TransitionResult transition_map(const sim::Potential& pot, const sim::Catalog& catalog,
                                     const sim::TransitionOptions& opt, const nlohmann::json& parameters);

/// The commands that run over ranks (enumerate, transitions); msfam refuses the others
/// under mpirun, whose every rank would write the same output.
bool distributes(const std::string& command);
std::string distributed_commands();

/// After a distributed run, at the root: ranks, rounds and every rank's communication
/// volume (bytes sent and received), for --json summaries; null otherwise.
nlohmann::json last_report();

}  // namespace msfam::mpi
