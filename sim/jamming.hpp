#pragma once
// Jamming protocols: from a random start to a packing at the jamming onset, i.e. at a
// minimum with 1e-16 < V/N < 2e-16 (docs/methods.md §2). Registered by name:
//
//  "reference" — the published protocol (docs/methods.md §2): start at φ0 = 0.50, minimize, then
//      compress (V/N < lo) or decompress (V/N > hi) by Δφ, Δφ = 1e-4 halved at every
//      change of direction, until lo < V/N < hi at a minimum. Conjugate gradients by
//      default (the published method); any minimizer can be chosen.
//  "fast" — compresses from the last unjammed state only ("back up and refine",
//      docs/methods.md §10.14): try φ_lo + Δφ; if that jams, return to the unjammed state
//      at φ_lo and halve Δφ. Once the jammed bracket is narrow, Newton-solve the contact
//      network for the exact φ_J and place the packing in the target window by one small
//      compression from the exact jamming point. Levenberg–Marquardt minimizations on
//      the Gauss–Newton matrix (MinimizeOptions::gauss_newton): the full Hessian of the
//      floppy states of a compression is indefinite, so its factorisations fail and the
//      damping has to be raised again and again.
//      Step size and coverage (docs/methods.md §10.14): which packing a compression ends
//      in depends on the step all the way up, not only near the onset; coarse steps never
//      reach some narrow-basin classes at some strains, however many trials. "fast" uses
//      Δφ = 1e-3, the largest step found complete at every strain tested; "fast-coarse" a
//      fixed 5e-3 (complete at some strains only). Coverage per step: bench/RESULTS.md.
//  "fast-adaptive" — "fast" with a step schedule from a random start: the step need
//      only be fine once the packing is close to rigid. Counting the touching pairs m
//      of the relaxed unjammed state (within σ(1 + fast_near_tolerance)) against
//      m_iso = 2N − 2, the step is
//        Δφ = fast_dphi_initial · 2^(10 (1 − m/m_iso)),  at most fast_dphi_max = 8e-3,
//      so at N = 6 it doubles for every touching pair fewer than 10: 1e-3 at m ≥ 10,
//      2e-3 at 9, 4e-3 at 8, 8e-3 below. A state with few touching pairs is far below
//      its φ_J, so the big steps skip no jamming point; but they change which basin the
//      compression ends in, so narrow-basin states at γ = 1/2 become rarer than with
//      "fast" (the big early steps decide, not the last ones) and a complete γ = 1/2
//      catalog takes longer. Frequencies and cost: bench/RESULTS.md.
#include <cstdint>
#include <string>
#include <vector>

#include "sim/minimize.hpp"
#include "sim/potential.hpp"

namespace msfam::sim {

struct ProtocolOptions {
  std::string name = "fast";           ///< "reference", "fast", "fast-adaptive" or "fast-coarse"
  MinimizerKind minimizer = MinimizerKind::LM;
  double phi_start = 0.50;             ///< φ of the random start
  double dphi_initial = 1e-4;          ///< reference: first Δφ
  double window_lo = 1e-16;            ///< target V/N window (docs/methods.md §2)
  double window_hi = 2e-16;
  // fast protocol
  double fast_dphi_initial = 1e-3;     ///< compression step near jamming (see above)
  /// Largest compression step from a random start, taken while the relaxed packing is
  /// far from rigid ("fast-adaptive" above); 0 = every step is fast_dphi_initial.
  double fast_dphi_max = 0;
  double fast_near_tolerance = 1e-4;   ///< pairs within σ(1 + this) count as touching
  double fast_bracket = 1e-3;          ///< Newton-solve once the jammed bracket is below this
  double fast_coarse_zero_energy = 1e-12;  ///< V/N counted as unjammed before the first jam
  /// When the Newton placement into the window fails (the solved network misses a disk
  /// that carries load), bisect φ down to the window from the unjammed state instead of
  /// giving the trial up (jam_fast step 5). false reproduces the binaries before it.
  bool fast_window_fallback = true;
  /// A random-start trial (run_trial) that stops in the window at a state that is not MS
  /// — a saddle with one negative mode of ~1e-8 relative, which Gauss–Newton cannot see,
  /// or a chain (docs/methods.md §10.9) — is nudged along its softest mode by ±trial_nudge σ_s,
  /// ±2·trial_nudge, … and re-jammed (jam_from), at most trial_recoveries times; 0 = off.
  /// (The shear stage has its own: ShearOptions::max_recoveries, nudge.)
  int trial_recoveries = 6;
  double trial_nudge = 1e-4;
  MinimizeOptions minimize;            ///< per-minimization options
  int max_minimizations = 200000;

  /// Defaults of a protocol by name; throws std::invalid_argument for unknown names.
  static ProtocolOptions named(const std::string& name);
  /// Choose the minimizer by name (the CLI's --minimizer): "cg", "fire", "lm" (also
  /// "newton": Levenberg–Marquardt on the protocol's model matrix, the full Hessian for
  /// "reference" and the Gauss–Newton one for the fast protocols) or "gn" (Levenberg–
  /// Marquardt on the Gauss–Newton matrix whatever the protocol). "reference" with "gn"
  /// is the published Δφ schedule with a Newton-type minimizer: from a compression step's
  /// small overlaps (an unjammed, zero-residual problem) one Gauss–Newton step reaches
  /// V/N < 1e-16, where CG needs about one iteration per overlapping contact. It reaches
  /// other frequencies than CG, and can stop at a saddle (the Gauss–Newton matrix drops
  /// the negative tangential curvature), which run_trial nudges off (trial_recoveries
  /// below). Throws std::invalid_argument for other names.
  void set_minimizer(const std::string& minimizer_name);
  /// "NAME" or "NAME:MINIMIZER" (e.g. "reference:gn"): named(NAME), then set_minimizer.
  static ProtocolOptions from_spec(const std::string& spec);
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

/// Run the protocol from positions x at φ = opt.phi_start in a cell of strain gamma
/// (a random start: the fast protocol uses its step schedule).
JamResult jam(const Potential& pot, double gamma, Vec x, const ProtocolOptions& opt);

/// Re-jam from a given state (cell and positions, e.g. a packing after an affine strain
/// step, docs/methods.md §5): the protocol starts at the cell's current φ. The reference protocol
/// starts with Δφ = dphi_initial; the fast one first decompresses (doubling the step
/// from fast_dphi_initial) until it finds an unjammed state if the start is jammed,
/// then compresses from below with the bracket it found, in fixed steps (no step
/// schedule: a re-jammed state is close to jamming already). For a re-jam after a small
/// strain step set fast_dphi_initial to ~1e-4 (the start is close to jamming).
JamResult jam_from(const Potential& pot, Cell cell, Vec x, const ProtocolOptions& opt);

/// As jam, from given positions in a given cell (e.g. a decompressed and displaced
/// packing, sim/explore.hpp): the protocol starts at the cell's φ, and the fast
/// protocols use their random-start step schedule.
JamResult jam_from_start(const Potential& pot, Cell cell, Vec x, const ProtocolOptions& opt);

/// Uniform random positions in the cell (docs/methods.md §2): x = L(u + γv), y = Lv.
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
