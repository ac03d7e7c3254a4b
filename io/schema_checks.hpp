#pragma once
// Validation at the door of the files that more than one stage reads (docs/methods.md
// §11 "Robustness"): each function checks shapes, lengths, index ranges, monotone
// offsets and finite values of one schema and throws io::InputError
// "FILE: DATASET: problem" (exit code 2) at the first violation, before any use.
// Catalogs are validated inside io::read_catalog, transition maps inside
// io::read_transition_map (io/map_file).
#include <cstdint>

#include "io/h5.hpp"

namespace msfam::io {

/// A shear trajectory file (data/schema/trajectory.md) with `n` disks: /trajectories,
/// /steps, /events (and /events/contacts), /frames and /state agree in length and shape;
/// trajectory and event indices are in range; event types are 0, 1 or 2; strains, φ_J
/// of MS events, positions and box lengths are finite. Returns T (trajectories).
std::size_t validate_trajectory_file(const H5Reader& in, std::int64_t n);

/// A family map (data/schema/families.md): /families/* of length F, sample_offset a
/// monotone CSR offset table over the S samples, samples and ends finite with
/// gamma_begin <= gamma_end. Returns F (families).
std::size_t validate_families_file(const H5Reader& in);

}  // namespace msfam::io
