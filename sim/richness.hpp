#pragma once
// Completeness of an enumeration from the frequencies of what it found (docs/methods.md §9): the
// sample is the n MS packings reached, each "species" a distinct state (or eigenvalue
// class), with counts c_k. f1 = number of species seen exactly once, f2 = twice.
//
//  * Good–Turing estimate of the probability mass of unseen species (I. J. Good,
//    Biometrika 40, 237 (1953)): P_unseen ≈ f1 / n, the chance that the next MS packing
//    is one not yet in the catalog.
//  * Chao1 lower-bound estimate of the total number of species (A. Chao, Biometrics 43,
//    783 (1987)):  S = S_obs + f1² / (2 f2)  for f2 > 0, with variance
//      var = f2 [ (f1/f2)²/2 + (f1/f2)³ + (f1/f2)⁴/4 ]     (Chao 1987, eq. 9);
//    for f2 = 0 the bias-corrected form S = S_obs + f1 (f1 − 1)/2 · (n−1)/n with
//      var = a f1(f1−1)/2 + a² f1(2f1−1)²/4 − a² f1⁴/(4 S),  a = (n−1)/n
//    (Chao 2005, Encyclopedia of Statistical Sciences; EstimateS user guide, eq. 2 and 6).
//    The 95% interval is Chao's log-normal one (Chao 1987, eq. 13): with T = S − S_obs,
//    K = exp(1.96 sqrt(ln(1 + var/T²))), [S_obs + T/K, S_obs + T K]; [S_obs, S_obs] if
//    T = 0.
#include <cstdint>
#include <vector>

namespace msfam::sim {

struct Richness {
  std::int64_t sample = 0;   ///< n: individuals observed (Σ counts)
  int observed = 0;          ///< S_obs: species with count > 0
  std::int64_t f1 = 0;       ///< species seen once
  std::int64_t f2 = 0;       ///< species seen twice
  double unseen_mass = 1.0;  ///< Good–Turing f1/n (1 when n = 0: nothing is known yet)
  double chao1 = 0;          ///< estimated total number of species
  double chao1_variance = 0;
  double chao1_sd = 0;       ///< sqrt(chao1_variance)
  double chao1_lower = 0;    ///< 95% log-normal interval (Chao 1987)
  double chao1_upper = 0;
};

/// Estimates from the species' counts (zeros are ignored).
Richness richness(const std::vector<std::int64_t>& counts);

}  // namespace msfam::sim
