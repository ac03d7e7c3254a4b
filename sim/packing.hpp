#pragma once
// One jammed packing and everything we learn about it: the protocol's state in the
// target window, its backbone and MS test, the exact jamming point and the fingerprint.
#include <cstdint>
#include <string>
#include <vector>

#include "sim/jamming.hpp"
#include "sim/jamming_point.hpp"
#include "sim/stability.hpp"

namespace msfam::sim {

struct AnalysisOptions {
  double ms_threshold = 1e-10;  ///< relative eigenvalue threshold of the MS test (docs/methods.md §10.3)
  /// docs/methods.md §10.15: reject a backbone that cannot carry a pressure at its jamming
  /// point — fewer than 2N' − 1 contacts (hypostatic), a force-balance residual above
  /// balance_tolerance, or a non-positive force of an isostatic network — however its
  /// MS test at the stop came out.
  bool reject_unjammed = true;
  double balance_tolerance = 1e-9;
};

struct Packing {
  bool mechanically_stable = false;
  std::string failure;           ///< why not MS (empty if MS)
  std::vector<double> diameter;  ///< of every disk (σ_s = 1)
  // the protocol's stopping state (inside the target window)
  Cell cell;
  Vec x;                         ///< positions wrapped into the cell
  double phi_protocol = 0;
  double energy_per_particle = 0;
  // structure at the stop
  std::vector<std::uint8_t> rattler;
  std::vector<Contact> contacts; ///< backbone contacts at the stop
  int backbone_size = 0;
  StabilityReport stability;
  // exact jamming point (docs/methods.md §2) and fingerprint (docs/methods.md §4)
  double phi_j = 0;
  Cell jam_cell;
  Vec x_jam;                     ///< backbone at the exact jamming point, wrapped
  std::vector<double> forces;    ///< contact forces at jamming (normalised), per contact
  double jam_residual = 0;
  Eigen::VectorXd fingerprint;   ///< ascending eigenvalues of the jamming-point stiffness matrix
  int recoveries = 0;             ///< nudge + re-jam attempts that run_trial needed (ProtocolOptions::trial_recoveries)
  // cost (recoveries included)
  int minimizations = 0;
  std::int64_t evaluations = 0;
  std::int64_t hessian_evaluations = 0;
};

/// Wrap positions into the cell: fractional coordinates in [0, 1) of the basis
/// (a1, a2(γ − trunc γ)), the same lattice as (a1, a2(γ)) with |x| < 2L at any strain.
void wrap_positions(const Cell& cell, Vec& x);

/// Analyse a protocol result: contacts, rattlers, MS test with the actual pair law,
/// Newton jamming point, fingerprint.
Packing analyze(const Potential& pot, const JamResult& jr, const AnalysisOptions& opt = {});

/// One enumeration trial: random start from stream (seed, trial), protocol, analysis; a
/// stop at a non-MS state is nudged and re-jammed (ProtocolOptions::trial_recoveries).
Packing run_trial(const Potential& pot, double gamma, const ProtocolOptions& protocol,
                  std::uint64_t seed, std::int64_t trial, const AnalysisOptions& opt = {});

}  // namespace msfam::sim
