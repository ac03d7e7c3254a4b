#pragma once
// Test fixture: an N = 6 catalog at γ = 0 from `trials` trials of the default protocol, one
// thread (shared by the audit and contact-breaking tests).
#include <cstdint>

#include "sim/enumerate.hpp"

namespace msfam::sim::testing {

inline EnumerationResult six_disks(std::int64_t trials, std::uint64_t seed) {
  EnumerationOptions o;
  o.n = 6;
  o.trial_end = trials;
  o.seed = seed;
  o.threads = 1;
  return enumerate(o);
}

}  // namespace msfam::sim::testing
