#include "sim/richness.hpp"

#include <cmath>

namespace msfam::sim {

Richness richness(const std::vector<std::int64_t>& counts) {
  Richness r;
  for (std::int64_t c : counts) {
    if (c <= 0) continue;
    r.sample += c;
    ++r.observed;
    if (c == 1) ++r.f1;
    if (c == 2) ++r.f2;
  }
  const double s_obs = r.observed;
  if (r.sample == 0) {
    r.unseen_mass = 1.0;
    return r;
  }
  const double n = static_cast<double>(r.sample);
  const double f1 = static_cast<double>(r.f1), f2 = static_cast<double>(r.f2);
  r.unseen_mass = f1 / n;  // Good (1953)
  if (r.f2 > 0) {
    // Chao (1987): S = S_obs + f1²/(2 f2), var = f2 (q²/2 + q³ + q⁴/4), q = f1/f2.
    const double q = f1 / f2;
    r.chao1 = s_obs + f1 * f1 / (2.0 * f2);
    r.chao1_variance = f2 * (0.5 * q * q + q * q * q + 0.25 * q * q * q * q);
  } else {
    // Bias-corrected form for f2 = 0 (Chao 2005; EstimateS eq. 2 and 6), a = (n−1)/n.
    const double a = (n - 1.0) / n;
    r.chao1 = s_obs + a * f1 * (f1 - 1.0) / 2.0;
    r.chao1_variance = r.f1 > 0 ? a * f1 * (f1 - 1.0) / 2.0 +
                                      a * a * f1 * (2.0 * f1 - 1.0) * (2.0 * f1 - 1.0) / 4.0 -
                                      a * a * f1 * f1 * f1 * f1 / (4.0 * r.chao1)
                                : 0.0;
    if (r.chao1_variance < 0) r.chao1_variance = 0;
  }
  r.chao1_sd = std::sqrt(r.chao1_variance);
  const double t = r.chao1 - s_obs;
  if (t > 0 && r.chao1_variance > 0) {
    // Log-normal interval (Chao 1987, eq. 13): the lower end never falls below S_obs.
    const double k = std::exp(1.96 * std::sqrt(std::log(1.0 + r.chao1_variance / (t * t))));
    r.chao1_lower = s_obs + t / k;
    r.chao1_upper = s_obs + t * k;
  } else {
    r.chao1_lower = r.chao1;
    r.chao1_upper = r.chao1;
  }
  return r;
}

}  // namespace msfam::sim
