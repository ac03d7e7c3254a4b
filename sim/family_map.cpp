#include "sim/family_map.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include <omp.h>

namespace msfam::sim {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int grid_size(const FamilyMapOptions& o) {
  return std::max(0, static_cast<int>(std::llround((o.gamma_max - o.gamma_min) / o.dgamma)));
}

FamilyOptions family_options(const FamilyMapOptions& o) {
  FamilyOptions f = o.family;
  f.gamma_min = o.gamma_min;
  f.gamma_max = o.gamma_max;
  return f;
}

// Trace seeds in parallel; results in seed order.
std::vector<Family> trace_all(const Potential& pot, const std::vector<NetworkState>& seeds,
                              const FamilyOptions& fo, int threads) {
  std::vector<Family> out(seeds.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (std::size_t k = 0; k < seeds.size(); ++k) out[k] = trace_family(pot, seeds[k], fo);
  return out;
}

}  // namespace

GridStrain enumerate_strain(const FamilyMapOptions& opt, double gamma, std::uint64_t seed) {
  const FamilyOptions fo = family_options(opt);
  EnumerationOptions eo;
  eo.n = opt.n;
  eo.alpha = opt.alpha;
  eo.gamma = gamma;
  eo.seed = seed;
  eo.trial_begin = 0;
  eo.trial_end = opt.trials;
  eo.until_complete = opt.until_complete;
  eo.threads = opt.threads;
  eo.protocol = opt.enumeration_protocol;
  eo.catalog = opt.catalog;
  const EnumerationResult r = enumerate(eo);
  GridStrain g;
  g.gamma = eo.gamma;
  g.classes = r.catalog.distinct();
  for (const auto& st : r.catalog.states()) {
    g.phi.push_back(st.packing.phi_j);
    g.states.push_back(state_from_packing(st.packing, fo));
    g.keys.push_back(network_key_of(st.packing.diameter, g.states.back().backbone));
    g.family.push_back(-1);
  }
  if (opt.log)
    opt.log("enumerated gamma = " + std::to_string(g.gamma) + ": " + std::to_string(g.classes) + " classes, " +
            std::to_string(g.states.size()) + " states in " + std::to_string(r.trials.size()) + " trials" +
            (r.complete ? " (complete)" : ""));
  return g;
}

std::vector<GridStrain> enumerate_grid(const FamilyMapOptions& opt) {
  const int S = grid_size(opt);
  std::vector<GridStrain> grid;
  for (int s = 0; s <= S; ++s)
    grid.push_back(enumerate_strain(opt, s == S ? opt.gamma_max : opt.gamma_min + s * opt.dgamma,
                                    opt.seed + 1000003ULL * static_cast<std::uint64_t>(s)));
  return grid;
}

std::int64_t find_family(const Potential& pot, const std::vector<Family>& families, const NetworkKey& k,
                         const NetworkState& s) {
  for (std::size_t f = 0; f < families.size(); ++f)
    if (families[f].valid_seed && on_family(pot, families[f], k, s)) return static_cast<std::int64_t>(f);
  return -1;
}

FamilyMap build_family_map(const FamilyMapOptions& opt, std::vector<GridStrain> grid) {
  const auto t0 = std::chrono::steady_clock::now();
  FamilyMap map;
  map.options = opt;
  const Potential pot(Disks::bidisperse(opt.n), PairLaw{opt.alpha});
  const FamilyOptions fo = family_options(opt);
  auto& fam = map.families;

  // Merge traced families (in order) into the map; returns the index of each.
  auto merge = [&](std::vector<Family> traced, const std::vector<NetworkState>& seeds,
                   const std::vector<NetworkKey>& keys) {
    std::vector<std::int64_t> idx(traced.size(), -1);
    map.traces += static_cast<std::int64_t>(traced.size());
    for (std::size_t k = 0; k < traced.size(); ++k) {
      const std::int64_t known = find_family(pot, fam, keys[k], seeds[k]);
      if (known >= 0) {
        ++map.duplicates;
        idx[k] = known;
        continue;
      }
      fam.push_back(std::move(traced[k]));
      idx[k] = static_cast<std::int64_t>(fam.size()) - 1;
    }
    return idx;
  };

  // Step 2: the states of one enumerated strain; returns (states on no family before,
  // new valid families traced from them).
  auto assign = [&](GridStrain& g) {
    std::vector<std::size_t> todo;
    for (std::size_t k = 0; k < g.states.size(); ++k) {
      g.family[k] = find_family(pot, fam, g.keys[k], g.states[k]);
      if (g.family[k] < 0) todo.push_back(k);
    }
    std::vector<NetworkState> seeds;
    std::vector<NetworkKey> keys;
    for (auto k : todo) {
      seeds.push_back(g.states[k]);
      keys.push_back(g.keys[k]);
    }
    const std::size_t before = fam.size();
    auto traced = trace_all(pot, seeds, fo, opt.threads);
    // an invalid seed still becomes a (flagged) family record so that the state maps to it
    const auto idx = merge(std::move(traced), seeds, keys);
    for (std::size_t t = 0; t < todo.size(); ++t) {
      std::int64_t f = idx[t];
      if (f >= 0 && !fam[static_cast<std::size_t>(f)].valid_seed) f = -1;
      g.family[todo[t]] = f;
    }
    std::int64_t added = 0;
    for (std::size_t f = before; f < fam.size(); ++f) added += fam[f].valid_seed;
    if (opt.log)
      opt.log("gamma = " + std::to_string(g.gamma) + ": traced " + std::to_string(todo.size()) +
              ", families so far " + std::to_string(fam.size()));
    return std::pair<std::int64_t, std::int64_t>{static_cast<std::int64_t>(todo.size()), added};
  };

  // Step 3: neighbours across family ends, in rounds until no end leads to an untraced family.
  auto flood = [&]() {
    if (!opt.follow_neighbours) return;
    for (;;) {
      std::vector<NetworkState> seeds;
      std::vector<NetworkKey> keys;
      std::vector<std::pair<std::size_t, int>> owners;  // (family, 0 lower / 1 upper)
      for (std::size_t f = 0; f < fam.size(); ++f) {
        for (int side = 0; side < 2; ++side) {
          FamilyEnd& e = side ? fam[f].upper : fam[f].lower;
          if (!e.has_next || e.neighbour >= 0) continue;
          const double gn = e.next.cell.gamma;
          if (gn < opt.gamma_min || gn > opt.gamma_max) continue;
          const NetworkKey k = network_key_of(fam[f].diameter, e.next.backbone);
          const std::int64_t known = find_family(pot, fam, k, e.next);
          if (known >= 0) {
            e.neighbour = known;
            continue;
          }
          seeds.push_back(e.next);
          keys.push_back(k);
          owners.push_back({f, side});
        }
      }
      if (seeds.empty()) break;
      ++map.neighbour_rounds;
      auto traced = trace_all(pot, seeds, fo, opt.threads);
      const auto idx = merge(std::move(traced), seeds, keys);
      for (std::size_t t = 0; t < owners.size(); ++t) {
        FamilyEnd& e = owners[t].second ? fam[owners[t].first].upper : fam[owners[t].first].lower;
        e.neighbour = idx[t];
        if (e.neighbour < 0) e.has_next = false;
      }
      if (opt.log)
        opt.log("neighbour round " + std::to_string(map.neighbour_rounds) + ": traced " +
                std::to_string(seeds.size()) + ", families " + std::to_string(fam.size()));
    }
  };
  auto valid_families = [&]() {
    std::int64_t v = 0;
    for (const auto& f : fam) v += f.valid_seed;
    return v;
  };

  for (auto& g : grid) assign(g);
  flood();

  // Step 5: adaptive refinement of the sampled strains.
  std::vector<std::pair<double, double>> active;
  for (std::size_t s = 0; s + 1 < grid.size(); ++s) active.push_back({grid[s].gamma, grid[s + 1].gamma});
  const std::uint64_t seed_base = opt.seed + 1000003ULL * (static_cast<std::uint64_t>(grid_size(opt)) + 1);
  for (int round = 1; round <= opt.refine_rounds && !active.empty(); ++round) {
    RefineRound rr;
    const std::int64_t before = valid_families();
    std::vector<std::pair<double, double>> next;
    for (const auto& [a, b] : active) {
      const double m = 0.5 * (a + b);
      GridStrain g = enumerate_strain(opt, m, seed_base + 1000003ULL * map.refined.size());
      const auto [fresh, added] = assign(g);
      rr.gamma.push_back(m);
      rr.new_states.push_back(fresh);
      rr.new_families.push_back(added);
      if (added > 0) {
        next.push_back({a, m});
        next.push_back({m, b});
      }
      map.refined.push_back(std::move(g));
      map.refined_round.push_back(round);
    }
    flood();
    rr.families_added = valid_families() - before;
    if (opt.log)
      opt.log("refinement round " + std::to_string(round) + ": " + std::to_string(rr.gamma.size()) +
              " strains, " + std::to_string(rr.families_added) + " new families, " + std::to_string(next.size()) +
              " intervals active next");
    const bool none = rr.families_added == 0;
    map.rounds.push_back(std::move(rr));
    if (none) {
      map.refine_converged = true;
      break;
    }
    active = std::move(next);
  }
  map.grid = std::move(grid);
  map.seconds_trace = seconds_since(t0);
  return map;
}

std::vector<std::pair<std::int64_t, std::int64_t>> overlapping_records(const Potential& pot,
                                                                      const std::vector<Family>& families) {
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < families.size(); ++k)
    if (families[k].valid_seed) order.push_back(k);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (families[a].key.hash != families[b].key.hash) return families[a].key.hash < families[b].key.hash;
    return a < b;
  });
  std::vector<std::pair<std::int64_t, std::int64_t>> out;
  for (std::size_t u = 0; u < order.size(); ++u)
    for (std::size_t v = u + 1; v < order.size() && families[order[v]].key.hash == families[order[u]].key.hash; ++v) {
      const Family& A = families[order[u]];
      const Family& B = families[order[v]];
      if (!(A.key == B.key)) continue;
      const double lo = std::max(A.gamma_begin(), B.gamma_begin()), hi = std::min(A.gamma_end(), B.gamma_end());
      if (lo > hi) continue;
      NetworkState sa, sb;
      const double g = 0.5 * (lo + hi);
      if (!family_state_at(pot, A, g, sa) || !family_state_at(pot, B, g, sb)) continue;
      if (same_state(geometry_of(A.diameter, sa), geometry_of(B.diameter, sb), 1e-6))
        out.push_back({static_cast<std::int64_t>(std::min(order[u], order[v])),
                       static_cast<std::int64_t>(std::max(order[u], order[v]))});
    }
  std::sort(out.begin(), out.end());
  return out;
}

int states_at(const Potential& pot, const std::vector<Family>& families, double gamma) {
  std::vector<StateGeometry> seen;
  for (const auto& f : families) {
    if (!f.valid_seed) continue;
    NetworkState s;
    if (!family_state_at(pot, f, gamma, s)) continue;
    const StateGeometry g = geometry_of(f.diameter, s);
    bool dup = false;
    for (const auto& h : seen)
      if (h.position.size() == g.position.size() && same_state(h, g, 1e-6)) {
        dup = true;
        break;
      }
    if (!dup) seen.push_back(g);
  }
  return static_cast<int>(seen.size());
}

FamilyStatistics family_statistics(const FamilyMap& map, int curve_points) {
  FamilyStatistics st;
  const auto& o = map.options;
  const double range = o.gamma_max - o.gamma_min;
  double total_length = 0, uncensored = 0, curv = 0;
  int ncurv = 0;
  std::vector<const Family*> real;
  for (std::size_t k = 0; k < map.families.size(); ++k) {
    const Family& f = map.families[k];
    if (!f.valid_seed) {
      ++st.n_invalid;
      continue;
    }
    for (const FamilyEnd* e : {&f.lower, &f.upper}) {
      switch (e->type) {
        case EndType::Kink: ++st.ends_kink; break;
        case EndType::Jump: ++st.ends_jump; if (e->phi_next < e->phi_end - 1e-12) ++st.jumps_down; break;
        case EndType::Continuous: ++st.ends_continuous; break;
        case EndType::Failed: ++st.ends_failed; break;
        case EndType::Range: ++st.ends_range; break;
      }
      if (e->candidates_valid > 1) ++st.ambiguous_ends;
    }
    if (f.length() < 1e-7) {
      ++st.n_junctions;
      continue;
    }
    ++st.n_families;
    real.push_back(&f);
    total_length += f.length();
    const bool clipped = f.lower.type == EndType::Range || f.upper.type == EndType::Range;
    if (clipped) ++st.censored; else uncensored += 1;
    const double c = f.mean_curvature();
    if (std::isfinite(c)) {
      curv += c;
      ++ncurv;
    }
    if (f.min_curvature() < -o.concavity_tolerance) {
      ++st.n_nonconcave;
      st.nonconcave.push_back(static_cast<std::int64_t>(k));
    }
  }
  st.mean_distinct_polarized = range > 0 ? total_length / range : 0;
  st.mean_length = st.n_families ? total_length / st.n_families : 0;
  st.xi = uncensored > 0 ? total_length / uncensored : std::numeric_limits<double>::infinity();
  st.mean_curvature = ncurv ? curv / ncurv : 0;
  // N_s^p(γ) and mean φ_J(γ) on a fine grid, by linear interpolation of the samples.
  double phi_integral = 0;
  int phi_points = 0;
  for (int k = 0; k < curve_points; ++k) {
    const double g = o.gamma_min + range * k / std::max(1, curve_points - 1);
    std::int64_t count = 0;
    double sphi = 0;
    for (const Family* f : real) {
      if (g < f->gamma_begin() || g > f->gamma_end()) continue;
      const auto& p = f->points;
      auto it = std::lower_bound(p.begin(), p.end(), g, [](const FamilyPoint& q, double v) { return q.gamma < v; });
      double phi;
      if (it == p.begin()) phi = it->phi;
      else if (it == p.end()) phi = p.back().phi;
      else {
        const auto& a = *(it - 1);
        const auto& b = *it;
        const double t = (b.gamma - a.gamma) > 0 ? (g - a.gamma) / (b.gamma - a.gamma) : 0;
        phi = a.phi + t * (b.phi - a.phi);
      }
      ++count;
      sphi += phi;
    }
    st.curve_gamma.push_back(g);
    st.curve_count.push_back(count);
    st.curve_phi.push_back(count ? sphi / static_cast<double>(count) : std::numeric_limits<double>::quiet_NaN());
    if (count) {
      phi_integral += sphi / static_cast<double>(count);
      ++phi_points;
    }
  }
  st.mean_phi_j = phi_points ? phi_integral / phi_points : 0;
  return st;
}

std::vector<GridFamily> grid_families(const Potential& pot, const FamilyMap& map, const GridMethodOptions& gopt) {
  const auto& grid = map.grid;
  FamilyOptions fo = family_options(map.options);
  // union-find over (strain, state)
  std::vector<std::size_t> base(grid.size() + 1, 0);
  for (std::size_t s = 0; s < grid.size(); ++s) base[s + 1] = base[s] + grid[s].states.size();
  std::vector<std::size_t> parent(base.back());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  std::vector<std::vector<std::vector<double>>> spectra(grid.size());
  for (std::size_t s = 0; s < grid.size(); ++s)
    for (const auto& st : grid[s].states)
      spectra[s].push_back(connectivity_spectrum(pot.n(), network_edges(st.backbone.contacts)));
  for (std::size_t s = 0; s + 1 < grid.size(); ++s) {
    const double g1 = grid[s + 1].gamma;
    for (std::size_t a = 0; a < grid[s].states.size(); ++a) {
      // follow state a's network to the next grid strain (within the range of its family)
      FamilyOptions f1 = fo;
      f1.gamma_min = grid[s].gamma;
      f1.gamma_max = g1;
      const Family f = trace_family(pot, grid[s].states[a], f1);
      if (!f.valid_seed || f.upper.type != EndType::Range) continue;  // network did not survive
      NetworkState at;
      double phi_at = 0;
      if (!family_state_at(pot, f, g1, at, &phi_at)) continue;
      int best = -1;
      double best_d = std::numeric_limits<double>::infinity();
      for (std::size_t b = 0; b < grid[s + 1].states.size(); ++b) {
        const bool equal = gopt.exact_key ? grid[s].keys[a] == grid[s + 1].keys[b]
                                          : same_spectrum(spectra[s][a], spectra[s + 1][b], 1e-9);
        if (!equal) continue;
        const double dphi = std::abs(grid[s + 1].phi[b] - phi_at);
        if (dphi < best_d) {
          best_d = dphi;
          best = static_cast<int>(b);
        }
      }
      if (best >= 0) parent[find(base[s] + a)] = find(base[s + 1] + static_cast<std::size_t>(best));
    }
  }
  std::map<std::size_t, std::size_t> root_index;
  std::vector<GridFamily> out;
  for (std::size_t s = 0; s < grid.size(); ++s)
    for (std::size_t a = 0; a < grid[s].states.size(); ++a) {
      const std::size_t r = find(base[s] + a);
      auto [it, fresh] = root_index.emplace(r, out.size());
      if (fresh) {
        out.emplace_back();
        out.back().gamma_begin = grid[s].gamma;
        out.back().exact_family = grid[s].family[a];
      }
      GridFamily& gf = out[it->second];
      gf.members.push_back({static_cast<int>(s), static_cast<int>(a)});
      gf.gamma_end = grid[s].gamma;
    }
  for (auto& gf : out) {
    std::vector<std::int64_t> ex;
    double sphi = 0;
    for (auto [s, a] : gf.members) {
      ex.push_back(grid[static_cast<std::size_t>(s)].family[static_cast<std::size_t>(a)]);
      sphi += grid[static_cast<std::size_t>(s)].phi[static_cast<std::size_t>(a)];
    }
    std::sort(ex.begin(), ex.end());
    gf.exact_families_spanned = static_cast<int>(std::unique(ex.begin(), ex.end()) - ex.begin());
    gf.mean_phi_j = sphi / static_cast<double>(gf.members.size());
  }
  return out;
}

}  // namespace msfam::sim
