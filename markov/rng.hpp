#pragma once
// Counter-based seeding for reproducible parallel random streams.
//
// Every random quantity in markov/ comes from a std::mt19937_64 whose seed is a
// splitmix64 hash of (seed, stream indices...), e.g. (seed, subdomain) for the disorder of
// one subdomain. A stream therefore depends only on *what* it is for, never on which
// thread draws it or in which order, so results are identical for any --threads value.
//
// splitmix64: Steele, Lea & Flood, "Fast splittable pseudorandom number generators",
// OOPSLA 2014 (the finaliser constants are those of Vigna's reference implementation).
#include <cstdint>
#include <initializer_list>
#include <random>

namespace msfam::markov {

/// One splitmix64 step: a bijective 64-bit mix with good avalanche.
[[nodiscard]] constexpr std::uint64_t splitmix64(std::uint64_t x) noexcept {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// Hash of (seed, i1, i2, ...): fold each index in with a splitmix64 round.
[[nodiscard]] constexpr std::uint64_t stream_seed(std::uint64_t seed,
                                                  std::initializer_list<std::uint64_t> ids) noexcept {
  std::uint64_t h = splitmix64(seed);
  for (std::uint64_t id : ids) h = splitmix64(h ^ splitmix64(id + 0x632be59bd9b4e019ULL));
  return h;
}

/// The generator of one stream.
[[nodiscard]] inline std::mt19937_64 make_rng(std::uint64_t seed,
                                              std::initializer_list<std::uint64_t> ids) {
  return std::mt19937_64(stream_seed(seed, ids));
}

/// Uniform double in [0, 1) from the top 53 bits (std::uniform_real_distribution is
/// not specified bit-for-bit across standard libraries; this is).
[[nodiscard]] inline double uniform01(std::mt19937_64& g) {
  return static_cast<double>(g() >> 11) * 0x1.0p-53;
}

}  // namespace msfam::markov
