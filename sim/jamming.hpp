#pragma once
// Jamming protocols: from a random start to a packing at the jamming onset, i.e. at a
// minimum with 1e-16 < V/N < 2e-16 (SPEC §2). Registered by name:
//
//  "reference" — the published protocol (SPEC §2): start at φ0 = 0.50, minimize, then
//      compress (V/N < lo) or decompress (V/N > hi) by Δφ, Δφ = 1e-4 halved at every
//      change of direction, until lo < V/N < hi at a minimum. Conjugate gradients by
//      default (the published method); any minimizer can be chosen.
//  "fast" — compresses from the last unjammed state only ("back up and refine", SPEC
//      §10.14): try φ_lo + Δφ; if that jams, return to the unjammed state at φ_lo and
//      halve Δφ. Once the jammed bracket is narrow, Newton-solve the contact network
//      for the exact φ_J and place the packing in the target window by one small
//      compression from the exact jamming point. Levenberg–Marquardt minimizations on
//      the Gauss–Newton matrix (MinimizeOptions::gauss_newton: the full Hessian of the
//      floppy states of a compression is indefinite and made 65% of the factorisations
//      fail).
//      Step size and coverage (SPEC §10.14): which packing a compression ends in
//      depends on the step all the way up, not only near the onset. At N = 6 steps of
//      Δφ = 2e-2 from φ0 = 0.5 never reach 5 of the 26 classes at γ = 0.23 in 3e4
//      trials (the reference protocol finds them in 2e3); 5e-3 finds those 26 but
//      misses 3 of 29 at γ = 0.5; 1e-3 finds 29 at γ = 0.5 like the reference
//      protocol. "fast" uses 1e-3 (≈640 evaluations per trial at N = 6),
//      "fast-coarse" 5e-3 (≈280; complete at γ = 0 and 0.23 only). bench/RESULTS.md.
#include <cstdint>
#include <string>
#include <vector>

#include "sim/minimize.hpp"
#include "sim/potential.hpp"

namespace msfam::sim {

struct ProtocolOptions {
  std::string name = "fast";           ///< "reference", "fast" or "fast-coarse"
  MinimizerKind minimizer = MinimizerKind::LM;
  double phi_start = 0.50;             ///< φ of the random start
  double dphi_initial = 1e-4;          ///< reference: first Δφ
  double window_lo = 1e-16;            ///< target V/N window (SPEC §2)
  double window_hi = 2e-16;
  // fast protocol
  double fast_dphi_initial = 1e-3;     ///< compression step until the first jam (see above)
  double fast_bracket = 1e-3;          ///< Newton-solve once the jammed bracket is below this
  double fast_coarse_zero_energy = 1e-12;  ///< V/N counted as unjammed before the first jam
  MinimizeOptions minimize;            ///< per-minimization options
  int max_minimizations = 200000;

  /// Defaults of a protocol by name; throws std::invalid_argument for unknown names.
  static ProtocolOptions named(const std::string& name);
  [[nodiscard]] std::string validate() const;
};

/// Names accepted by ProtocolOptions::named.
std::vector<std::string> protocol_names();

struct JamResult {
  bool success = false;
  std::string failure;
  Cell cell;            ///< cell at the stop (its L gives phi)
  Vec x;                ///< positions at the stop
  double phi = 0;       ///< φ where the protocol stopped
  double energy_per_particle = 0;
  int minimizations = 0;
  std::int64_t evaluations = 0;
  std::int64_t hessian_evaluations = 0;
};

/// Run the protocol from positions x at φ = opt.phi_start in a cell of strain gamma.
JamResult jam(const Potential& pot, double gamma, Vec x, const ProtocolOptions& opt);

/// Re-jam from a given state (cell and positions, e.g. a packing after an affine strain
/// step, SPEC §5): the protocol starts at the cell's current φ. The reference protocol
/// starts with Δφ = dphi_initial; the fast one first decompresses (doubling the step
/// from fast_dphi_initial) until it finds an unjammed state if the start is jammed,
/// then compresses from below with the bracket it found. For a re-jam after a small
/// strain step set fast_dphi_initial to ~1e-4 (the start is close to jamming).
JamResult jam_from(const Potential& pot, Cell cell, Vec x, const ProtocolOptions& opt);

/// Uniform random positions in the cell (SPEC §2 step 1): x = L(u + γv), y = Lv.
template <class Rng>
Vec random_positions(int n, const Cell& cell, Rng& rng) {
  Vec x(2 * n);
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform(), v = rng.uniform();
    x[2 * i] = cell.L * (u + cell.gamma * v);
    x[2 * i + 1] = cell.L * v;
  }
  return x;
}

/// Rescale positions and cell from φ_old to φ_new (positions scale with the cell).
void rescale(const Disks& disks, Cell& cell, Vec& x, double phi_new);

}  // namespace msfam::sim
