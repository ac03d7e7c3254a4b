#include "sim/catalog.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace msfam::sim {

bool Catalog::same_class(const Packing& a, const Packing& b) const {
  if (a.backbone_size != b.backbone_size) return false;
  if (std::abs(a.phi_j - b.phi_j) > opt_.phi_tolerance) return false;
  if (a.fingerprint.size() != b.fingerprint.size()) return false;
  const double scale = std::max(a.fingerprint.maxCoeff(), b.fingerprint.maxCoeff());
  return ((a.fingerprint - b.fingerprint).array().abs() <= opt_.fingerprint_tolerance * scale).all();
}

double Catalog::fingerprint_distance(const Packing& a, const Packing& b) {
  if (a.fingerprint.size() != b.fingerprint.size() || a.fingerprint.size() == 0)
    return std::numeric_limits<double>::infinity();
  const double scale = std::max(a.fingerprint.maxCoeff(), b.fingerprint.maxCoeff());
  return (a.fingerprint - b.fingerprint).array().abs().maxCoeff() / scale;
}

int Catalog::add(Packing p, std::int64_t trial, std::int64_t count) {
  StateGeometry geom = state_geometry(p);
  for (std::size_t c = 0; c < classes_.size(); ++c) {
    EigenClass& cls = classes_[c];
    if (!same_class(states_[static_cast<std::size_t>(cls.states.front())].packing, p)) continue;
    cls.count += count;
    for (int s : cls.states) {
      CatalogState& st = states_[static_cast<std::size_t>(s)];
      if (same_state(st.geometry, geom, opt_.position_tolerance)) {
        st.fingerprint_spread = std::max(st.fingerprint_spread, fingerprint_distance(st.packing, p));
        st.count += count;
        st.first_trial = std::min(st.first_trial, trial);
        return s;
      }
    }
    const int index = static_cast<int>(states_.size());
    states_.push_back({std::move(p), std::move(geom), count, trial, static_cast<int>(c),
                       static_cast<int>(cls.states.size())});
    cls.states.push_back(index);
    return index;
  }
  const int index = static_cast<int>(states_.size());
  states_.push_back({std::move(p), std::move(geom), count, trial,
                     static_cast<int>(classes_.size()), 0});
  EigenClass cls;
  cls.states.push_back(index);
  cls.count = count;
  classes_.push_back(std::move(cls));
  return index;
}

std::vector<int> Catalog::finalize() {
  std::vector<int> order(states_.size());
  std::iota(order.begin(), order.end(), 0);
  // The polarizations of one class share φ_J up to rounding (~1e-16), so sorting states
  // by their own φ_J would order them by rounding noise: any change of arithmetic
  // renumbered them. Sort by the φ_J of the class (its first-found state) instead, then
  // by first trial: a class's states are contiguous, in polarization order.
  auto class_phi = [&](const CatalogState& st) {
    return states_[static_cast<std::size_t>(classes_[static_cast<std::size_t>(st.class_id)].states.front())].packing.phi_j;
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const auto& sa = states_[static_cast<std::size_t>(a)];
    const auto& sb = states_[static_cast<std::size_t>(b)];
    const double pa = class_phi(sa), pb = class_phi(sb);
    if (pa != pb) return pa > pb;
    if (sa.class_id != sb.class_id) return sa.class_id < sb.class_id;
    return sa.first_trial < sb.first_trial;
  });
  std::vector<int> old_to_new(states_.size());
  std::vector<CatalogState> sorted;
  sorted.reserve(states_.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    old_to_new[static_cast<std::size_t>(order[k])] = static_cast<int>(k);
    sorted.push_back(std::move(states_[static_cast<std::size_t>(order[k])]));
  }
  states_ = std::move(sorted);
  // Renumber classes in order of their first state; polarization index by first trial.
  std::vector<int> class_map(classes_.size(), -1);
  std::vector<EigenClass> classes;
  for (std::size_t s = 0; s < states_.size(); ++s) {
    int& c = class_map[static_cast<std::size_t>(states_[s].class_id)];
    if (c < 0) {
      c = static_cast<int>(classes.size());
      EigenClass cls;
      cls.count = classes_[static_cast<std::size_t>(states_[s].class_id)].count;
      classes.push_back(cls);
    }
    states_[s].class_id = c;
    classes[static_cast<std::size_t>(c)].states.push_back(static_cast<int>(s));
  }
  for (auto& cls : classes) {
    std::stable_sort(cls.states.begin(), cls.states.end(), [&](int a, int b) {
      return states_[static_cast<std::size_t>(a)].first_trial <
             states_[static_cast<std::size_t>(b)].first_trial;
    });
    for (std::size_t k = 0; k < cls.states.size(); ++k)
      states_[static_cast<std::size_t>(cls.states[k])].polarization = static_cast<int>(k);
    cls.predicted_states = count_polarizations(
        states_[static_cast<std::size_t>(cls.states.front())].geometry, opt_.position_tolerance);
  }
  classes_ = std::move(classes);
  // Uncertain classifications (see catalog.hpp).
  const double f = opt_.uncertain_factor;
  for (auto& st : states_) {
    st.nearest_class = std::numeric_limits<double>::infinity();
    st.uncertain = st.fingerprint_spread > opt_.fingerprint_tolerance / f;
    const Eigen::VectorXd& fp = st.packing.fingerprint;
    if (fp.size() > 2 && fp[2] < f * opt_.ms_threshold * fp.maxCoeff()) st.uncertain = true;
  }
  for (std::size_t a = 0; a < classes_.size(); ++a) {
    const Packing& pa = states_[static_cast<std::size_t>(classes_[a].states.front())].packing;
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t b = 0; b < classes_.size(); ++b) {
      if (a == b) continue;
      const Packing& pb = states_[static_cast<std::size_t>(classes_[b].states.front())].packing;
      if (pa.backbone_size != pb.backbone_size || std::abs(pa.phi_j - pb.phi_j) > f * opt_.phi_tolerance)
        continue;
      nearest = std::min(nearest, fingerprint_distance(pa, pb));
    }
    const auto& members = classes_[a].states;
    for (int s : members) {
      CatalogState& st = states_[static_cast<std::size_t>(s)];
      st.nearest_class = nearest;
      if (nearest <= f * opt_.fingerprint_tolerance) st.uncertain = true;
      for (int o : members)
        if (o != s && same_state(st.geometry, states_[static_cast<std::size_t>(o)].geometry,
                                 f * opt_.position_tolerance))
          st.uncertain = true;
    }
  }
  return old_to_new;
}

int Catalog::uncertain() const {
  return static_cast<int>(std::count_if(states_.begin(), states_.end(),
                                        [](const CatalogState& s) { return s.uncertain; }));
}

int Catalog::predicted_polarized() const {
  int total = 0;
  for (const auto& c : classes_) total += std::max(c.predicted_states, static_cast<int>(c.states.size()));
  return total;
}

}  // namespace msfam::sim
