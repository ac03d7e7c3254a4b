#pragma once
// Purely repulsive finite-range pair law (docs/methods.md §1):
//   V2(r) = (ε/α) (1 − r/σ_ij)^α   for r < σ_ij, else 0,  ε = 1,
// σ_ij = (σ_i + σ_j)/2. α = 2 (linear springs) is the default; α = 5/2 is Hertz.
// With δ = 1 − r/σ (the relative overlap):
//   t(r) = dV2/dr   = −δ^(α−1)/σ           (negative: repulsive)
//   c(r) = d²V2/dr² = (α−1) δ^(α−2)/σ²
#include <cmath>

namespace msfam::sim {

struct PairLaw {
  double alpha = 2.0;

  [[nodiscard]] bool is_harmonic() const { return alpha == 2.0; }

  [[nodiscard]] double energy(double delta) const {
    return is_harmonic() ? 0.5 * delta * delta : std::pow(delta, alpha) / alpha;
  }
  /// dV2/dr at overlap delta for contact diameter sigma.
  [[nodiscard]] double dvdr(double delta, double sigma) const {
    return is_harmonic() ? -delta / sigma : -std::pow(delta, alpha - 1.0) / sigma;
  }
  /// d²V2/dr².
  [[nodiscard]] double d2vdr2(double delta, double sigma) const {
    return is_harmonic() ? 1.0 / (sigma * sigma)
                         : (alpha - 1.0) * std::pow(delta, alpha - 2.0) / (sigma * sigma);
  }
  /// The same from 1/σ (the pair loops hold 1/σ_ij per pair: a multiplication where a
  /// division was).
  [[nodiscard]] double dvdr_inv(double delta, double inv_sigma) const {
    return is_harmonic() ? -delta * inv_sigma : -std::pow(delta, alpha - 1.0) * inv_sigma;
  }
  [[nodiscard]] double d2vdr2_inv(double delta, double inv_sigma) const {
    const double inv_s2 = inv_sigma * inv_sigma;
    return is_harmonic() ? inv_s2 : (alpha - 1.0) * std::pow(delta, alpha - 2.0) * inv_s2;
  }
};

}  // namespace msfam::sim
