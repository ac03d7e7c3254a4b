#include "graph/transition_map.hpp"

#include <stdexcept>

namespace msfam::graph {

std::vector<StateId> TransitionMap::starts() const {
  std::vector<StateId> s(static_cast<std::size_t>(catalog_states));
  for (std::size_t i = 0; i < s.size(); ++i) s[i] = static_cast<StateId>(i);
  return s;
}

void TransitionMap::validate(const std::string& where) const {
  const auto k = static_cast<std::int64_t>(dest.size());
  auto fail = [&](const std::string& what) { throw std::invalid_argument(where + ": " + what); };
  if (phi_j.size() != dest.size())
    fail("/map/phi_j has " + std::to_string(phi_j.size()) + " entries, /map/dest has " +
         std::to_string(k));
  if (catalog_states < 0 || catalog_states > k)
    fail("catalog_states = " + std::to_string(catalog_states) + " is not in [0, " +
         std::to_string(k) + "]");
  if (transitions.states != k)
    fail("transition counts are for " + std::to_string(transitions.states) + " states, map has " +
         std::to_string(k));
  {
    for (std::size_t i = 0; i < dest.size(); ++i)
      if (dest[i] != kUnknownState && (dest[i] < 0 || dest[i] >= k))
        fail("/map/dest[" + std::to_string(i) + "] = " + std::to_string(dest[i]) +
             " is out of range [0, " + std::to_string(k) + ") (-1 = unknown)");
    const auto& t = transitions;
    if (t.from.size() != t.to.size() || t.from.size() != t.count.size())
      fail("/map/transitions/from, /to and /count have different lengths");
    for (std::size_t e = 0; e < t.from.size(); ++e) {
      if (t.from[e] < 0 || t.from[e] >= k || t.to[e] < 0 || t.to[e] >= k)
        fail("/map/transitions entry " + std::to_string(e) + " (" + std::to_string(t.from[e]) +
             " -> " + std::to_string(t.to[e]) + ") is out of range [0, " + std::to_string(k) +
             ")");
      if (t.count[e] < 0)
        fail("/map/transitions/count[" + std::to_string(e) + "] = " +
             std::to_string(t.count[e]) + " is negative");
    }
  }
}

}  // namespace msfam::graph
