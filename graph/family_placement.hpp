#pragma once
// Placing shear events on a family map (docs/methods.md §6/§7): the family left by an
// event is the one whose φ_J at γ_lo equals the event's φ_before, the family entered the
// one whose φ_J at γ_hi equals φ_after, both within a tolerance. φ_J(γ) of a family is the
// cubic Hermite interpolant of its samples (φ_J and dφ_J/dγ every ≤ 1e-3 in γ, so the
// interpolation error is ~1e-12, far below the ≥ 1e-5 that separates distinct families at
// one strain away from the symmetric strains).
#include <cstdint>
#include <vector>

namespace msfam::graph {

/// The families' sampled curves φ_J(γ), as a family map stores them.
struct FamilyCurves {
  std::vector<std::int64_t> offset;  ///< samples of family k: [offset[k], offset[k+1])
  std::vector<double> gamma, phi, dphi;
  std::vector<double> begin, end;    ///< each family's strain interval
  std::vector<std::int64_t> key;     ///< canonical network key hash (bits), as in a trajectory's /steps/network_key
};

/// φ_J of family k at strain g by cubic Hermite interpolation; NaN outside its interval.
[[nodiscard]] double phi_at(const FamilyCurves& c, std::size_t k, double g);

/// Result of match_family when no family matches / several do.
constexpr std::int64_t kNoFamily = -1;
constexpr std::int64_t kAmbiguousFamily = -2;

/// The one family whose φ_J at g is within tol of phi: its index, kNoFamily if none,
/// kAmbiguousFamily if several. Several (mirror images share φ_J at γ = 0 and 1/2) are
/// told apart by the canonical network key of the state, when it is known (has_key) and
/// leaves exactly one.
[[nodiscard]] std::int64_t match_family(const FamilyCurves& c, double g, double phi, double tol, bool has_key,
                                        std::int64_t key);

}  // namespace msfam::graph
