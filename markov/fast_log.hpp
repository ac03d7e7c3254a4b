#pragma once
// A natural logarithm that the compiler can vectorise (std::log is a scalar libm call
// unless -ffast-math, which this project does not use). The entropy of every subdomain
// distribution is needed at every master-equation step, m logs per subdomain per step,
// which with std::log would cost about ten times the m×m matrix-vector product itself.
//
// Method (as in musl/fdlibm log): write x = 2^e · f with f in [√½, √2) by integer
// arithmetic on the IEEE-754 bits, then ln f = 2 atanh(s), s = (f−1)/(f+1), |s| < 0.1716,
// from the odd series 2(s + s³/3 + … + s¹⁹/19); the truncation error is below
// 2·0.1716²¹/21 ≈ 1.1e-17, so the result is within a few ulp of ln x.
// Valid for normal positive x; callers clamp x ≥ 1e-300 (subnormals and 0 give P·ln P ≈ 0).
#include <bit>
#include <cstdint>

namespace msfam::markov {

[[nodiscard]] inline double fast_log(double x) noexcept {
  constexpr std::uint64_t kSqrtHalfBits = 0x3fe6a09e667f3bcdULL;  // bits of √½
  constexpr double kLn2 = 0.6931471805599453094;
  const std::uint64_t u = std::bit_cast<std::uint64_t>(x) - kSqrtHalfBits;
  const auto e = static_cast<double>(static_cast<std::int64_t>(u) >> 52);
  const double f = std::bit_cast<double>((u & 0x000fffffffffffffULL) + kSqrtHalfBits);
  const double s = (f - 1.0) / (f + 1.0);
  const double z = s * s;
  // Horner form of 1 + z/3 + z²/5 + ... + z⁹/19.
  double p = 1.0 / 19.0;
  p = p * z + 1.0 / 17.0;
  p = p * z + 1.0 / 15.0;
  p = p * z + 1.0 / 13.0;
  p = p * z + 1.0 / 11.0;
  p = p * z + 1.0 / 9.0;
  p = p * z + 1.0 / 7.0;
  p = p * z + 1.0 / 5.0;
  p = p * z + 1.0 / 3.0;
  p = p * z + 1.0;
  return e * kLn2 + 2.0 * s * p;
}

}  // namespace msfam::markov
