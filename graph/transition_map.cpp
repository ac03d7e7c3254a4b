#include "graph/transition_map.hpp"

#include <stdexcept>

#include <nlohmann/json.hpp>

#include "io/h5.hpp"

namespace msfam::graph {

std::vector<StateId> TransitionMap::starts() const {
  std::vector<StateId> s(static_cast<std::size_t>(catalog_states));
  for (std::size_t i = 0; i < s.size(); ++i) s[i] = static_cast<StateId>(i);
  return s;
}

void TransitionMap::validate(const std::string& where) const {
  const auto k = static_cast<std::int64_t>(dest.size());
  auto fail = [&](const std::string& what) { throw io::InputError(where + ": " + what); };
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

namespace {
std::vector<std::int64_t> read_1d_int(const io::H5Reader& in, const std::string& path) {
  auto a = in.read_int(path);
  if (a.dims.size() != 1)
    throw io::InputError(in.path() + ": " + path + " must be one-dimensional");
  return std::move(a.data);
}
}  // namespace

TransitionMap read_transition_map(const std::string& path) {
  const io::H5Reader in(path);
  TransitionMap m;
  m.dest = read_1d_int(in, "/map/dest");
  auto phi = in.read_double("/map/phi_j");
  if (phi.dims.size() != 1)
    throw io::InputError(path + ": /map/phi_j must be one-dimensional");
  m.phi_j = std::move(phi.data);
  in.expect_open_interval("/map/phi_j", m.phi_j, 0, 1);  // φ_J of MS states
  m.n = in.attr_int("/", "n");
  const std::int64_t k = in.attr_int("/", "states");
  if (k != static_cast<std::int64_t>(m.dest.size()))
    throw io::InputError(path + ": attribute states = " + std::to_string(k) +
                             " but /map/dest has " + std::to_string(m.dest.size()) + " entries");
  m.catalog_states = in.attr_int("/", "catalog_states");
  // A slice of a map (`transitions --state-range`) leaves the other starts unknown (-1):
  // not a map to analyse until `msfam merge` has joined the slices.
  if (in.has_attr("/", "parameters")) {
    const auto p = nlohmann::json::parse(in.attr_string("/", "parameters"), nullptr, false);
    if (p.is_object() && p.contains("state_begin") && p.contains("state_end") &&
        (p["state_begin"] != 0 || p["state_end"] != m.catalog_states))
      throw std::runtime_error(path + " is a slice of a map (catalog states [" + p["state_begin"].dump() + ", " +
                               p["state_end"].dump() + ") of " + std::to_string(m.catalog_states) +
                               "): merge the slices first (msfam merge)");
  }
  m.repeats = in.attr_int("/", "repeats");
  m.transitions.states = k;
  if (in.exists("/map/transitions")) {
    m.transitions.from = read_1d_int(in, "/map/transitions/from");
    m.transitions.to = read_1d_int(in, "/map/transitions/to");
    m.transitions.count = read_1d_int(in, "/map/transitions/count");
  }
  m.validate(path);
  return m;
}

void write_transition_map(io::H5Writer& out, const TransitionMap& map) {
  out.write("/map/dest", map.dest);
  out.write("/map/phi_j", map.phi_j);
  out.write("/map/transitions/from", map.transitions.from);
  out.write("/map/transitions/to", map.transitions.to);
  out.write("/map/transitions/count", map.transitions.count);
  out.attr("/", "n", map.n);
  out.attr("/", "states", map.states());
  out.attr("/", "catalog_states", map.catalog_states);
  out.attr("/", "repeats", map.repeats);
}

}  // namespace msfam::graph
