#include "graph/family_placement.hpp"

#include <algorithm>
#include <cmath>

namespace msfam::graph {

double phi_at(const FamilyCurves& c, std::size_t k, double g) {
  const auto a = static_cast<std::size_t>(c.offset[k]), b = static_cast<std::size_t>(c.offset[k + 1]);
  if (b <= a || g < c.gamma[a] - 1e-12 || g > c.gamma[b - 1] + 1e-12) return std::nan("");
  if (b - a == 1) return c.phi[a];
  const auto it = std::upper_bound(c.gamma.begin() + static_cast<std::ptrdiff_t>(a),
                                   c.gamma.begin() + static_cast<std::ptrdiff_t>(b), g);
  std::size_t i = static_cast<std::size_t>(it - c.gamma.begin());
  i = std::clamp(i, a + 1, b - 1);  // interval [i−1, i]
  const double h = c.gamma[i] - c.gamma[i - 1];
  if (!(h > 0)) return c.phi[i];
  // Hermite basis h00 = 2t³ − 3t² + 1, h10 = t³ − 2t² + t, h01 = −2t³ + 3t², h11 = t³ − t²
  const double t = std::clamp((g - c.gamma[i - 1]) / h, 0.0, 1.0), t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * c.phi[i - 1] + (t3 - 2 * t2 + t) * h * c.dphi[i - 1] +
         (-2 * t3 + 3 * t2) * c.phi[i] + (t3 - t2) * h * c.dphi[i];
}

std::int64_t match_family(const FamilyCurves& c, double g, double phi, double tol, bool has_key, std::int64_t key) {
  std::vector<std::int64_t> found;
  for (std::size_t k = 0; k + 1 < c.offset.size(); ++k) {
    if (g < c.begin[k] - 1e-12 || g > c.end[k] + 1e-12) continue;
    if (std::abs(phi_at(c, k, g) - phi) <= tol) found.push_back(static_cast<std::int64_t>(k));
  }
  if (found.empty()) return kNoFamily;
  if (found.size() == 1) return found.front();
  if (!has_key) return kAmbiguousFamily;
  std::int64_t by_key = kNoFamily;
  for (const std::int64_t k : found)
    if (c.key[static_cast<std::size_t>(k)] == key) {
      if (by_key >= 0) return kAmbiguousFamily;
      by_key = k;
    }
  return by_key >= 0 ? by_key : kAmbiguousFamily;
}

}  // namespace msfam::graph
