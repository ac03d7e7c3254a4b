#pragma once
// A catalog of distinct MS packings at one strain (docs/methods.md §4): eigenvalue classes (N_s)
// and, inside each, the distinct states with polarizations told apart (N_s^p).
//
// Identity is decided in two steps:
//  1. class: same backbone size, φ_J within phi_tolerance (a cheap first key) and
//     sorted fingerprints within fingerprint_tolerance·λ_max eigenvalue by eigenvalue;
//  2. state: the backbones map onto each other by translation, same-size relabeling
//     and rotation by π (symmetry.hpp).
// Fingerprints come from the Newton-solved jamming geometry, so the same packing reached
// from different trials agrees to ~1e-13 relative; distinct classes at N ≤ 10 differ by
// > 1e-6 (bench/RESULTS.md has the measured spread).
// 1e-8 sits between with margins of ~1e5 and ~1e2.
//
// Insertion order decides which trial's packing represents a state (the first), and
// finalize() sorts deterministically (class φ_J descending, then first trial), so a catalog
// built from trials in order does not depend on how they were scheduled.
//
// Uncertain classification (docs/methods.md §9; flagged, never silently merged or split): finalize()
// marks a state `uncertain` when its identity hangs on a tolerance, i.e. when
//  * another class would be the same class at uncertain_factor × the φ and fingerprint
//    tolerances (nearest_class: the smallest max_k |Δλ_k|/λ_max to a class of the same
//    backbone size with |Δφ_J| ≤ uncertain_factor·phi_tolerance; +inf if none), or
//  * another state of its class would be the same state at uncertain_factor ×
//    position_tolerance, or
//  * the packings merged into it spread by more than fingerprint_tolerance /
//    uncertain_factor (fingerprint_spread: the largest max_k |Δλ_k|/λ_max of a merged
//    packing from the stored one, over the packings added in this run — a class about to
//    split at a tighter tolerance), or
//  * its softest mode is within uncertain_factor of the MS threshold: fingerprint[2] /
//    fingerprint.max() < uncertain_factor · ms_threshold (the stiffness eigenvalues at
//    the jamming point, ascending, the two translation modes first) — whether it is MS
//    at all hangs on that threshold (docs/methods.md §10.3).
#include <cstdint>
#include <limits>
#include <vector>

#include "sim/packing.hpp"
#include "sim/symmetry.hpp"

namespace msfam::sim {

/// first_trial of a state no trial has reached (found by exploration, sim/explore.hpp):
/// sorts after every trial, and add(p, kNoTrial, 0) leaves an existing state unchanged.
/// Files store it as −1.
inline constexpr std::int64_t kNoTrial = std::numeric_limits<std::int64_t>::max();

struct CatalogOptions {
  double phi_tolerance = 1e-10;         ///< |Δφ_J| for the same class
  double fingerprint_tolerance = 1e-8;  ///< max |Δλ_k| / λ_max for the same class
  double position_tolerance = 1e-7;     ///< per-disk distance for the same state (σ_s)
  double uncertain_factor = 10;         ///< margin below which a classification is flagged
  double ms_threshold = AnalysisOptions{}.ms_threshold;  ///< of the MS test the packings passed
};

struct CatalogState {
  Packing packing;
  StateGeometry geometry;
  std::int64_t count = 0;
  std::int64_t first_trial = 0;
  int class_id = 0;
  int polarization = 0;  ///< index of this state inside its class (order of discovery)
  double fingerprint_spread = 0;  ///< largest relative fingerprint deviation of a merged packing
  double nearest_class = 0;       ///< relative fingerprint distance to the nearest other class (after finalize)
  bool uncertain = false;         ///< classification within uncertain_factor of a tolerance (after finalize)
};

struct EigenClass {
  std::vector<int> states;       ///< indices into Catalog::states()
  std::int64_t count = 0;
  int predicted_states = 0;      ///< distinct lattice-symmetry images of the representative
};

class Catalog {
 public:
  explicit Catalog(CatalogOptions opt = {}) : opt_(opt) {}

  /// Insert an MS packing reached `count` times, first at `trial`. Returns the state index.
  int add(Packing p, std::int64_t trial, std::int64_t count = 1);

  /// Sort states (φ_J of their class descending, then first trial), renumber classes in order of their
  /// first state, and predict polarizations per class. Returns old→new state indices.
  std::vector<int> finalize();

  [[nodiscard]] const std::vector<CatalogState>& states() const { return states_; }
  [[nodiscard]] const std::vector<EigenClass>& classes() const { return classes_; }
  [[nodiscard]] int distinct() const { return static_cast<int>(classes_.size()); }
  [[nodiscard]] int distinct_polarized() const { return static_cast<int>(states_.size()); }
  /// Σ over classes of predicted_states (valid after finalize): the N_s^p a saturated
  /// enumeration must reach (docs/methods.md §10.7).
  [[nodiscard]] int predicted_polarized() const;
  /// States flagged uncertain (valid after finalize).
  [[nodiscard]] int uncertain() const;
  /// max_k |Δλ_k| / λ_max of two fingerprints (+inf if their sizes differ).
  [[nodiscard]] static double fingerprint_distance(const Packing& a, const Packing& b);
  [[nodiscard]] const CatalogOptions& options() const { return opt_; }

  /// True iff the two packings are in the same eigenvalue class.
  [[nodiscard]] bool same_class(const Packing& a, const Packing& b) const;

 private:
  CatalogOptions opt_;
  std::vector<CatalogState> states_;
  std::vector<EigenClass> classes_;
};

}  // namespace msfam::sim
