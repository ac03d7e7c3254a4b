#include "sim/network_key.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>

#include <Eigen/Eigenvalues>

#include <nauty.h>

namespace msfam::sim {

namespace {

// Generators of the automorphism group, collected by nauty's callback (one list per
// thread: the callback has no user pointer; nauty's own state is thread-local).
thread_local std::vector<std::vector<int>>* tl_generators = nullptr;
thread_local int tl_generator_size = 0;

void collect_generator(int /*count*/, int* perm, int* /*orbits*/, int /*numorbits*/,
                       int /*stabvertex*/, int n) {
  if (!tl_generators) return;
  tl_generators->emplace_back(perm, perm + std::min(n, tl_generator_size));
}

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

struct Half {  // one end of a contact: neighbour and the offset from this particle to it
  int v;
  int m, n;
};

// Gauge-fixed contact list for the labelling `label` (vertex → canonical position) and
// sign s of the offsets (see the header, step 2). Vertices with label < 0 have no contacts.
std::vector<std::int32_t> gauge_fixed(const std::vector<std::vector<Half>>& adj,
                                      const std::vector<NetworkEdge>& edges,
                                      const std::vector<int>& label,
                                      const std::vector<int>& by_label, int s) {
  const std::size_t nv = adj.size();
  std::vector<int> wm(nv, 0), wn(nv, 0);
  std::vector<char> seen(nv, 0);
  std::vector<int> queue;
  queue.reserve(nv);
  std::vector<std::pair<int, std::pair<int, int>>> nb;  // (label of v, offset)
  for (int root : by_label) {
    if (seen[static_cast<std::size_t>(root)]) continue;
    seen[static_cast<std::size_t>(root)] = 1;
    queue.assign(1, root);
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const int u = queue[q];
      nb.clear();
      for (const Half& h : adj[static_cast<std::size_t>(u)])
        nb.push_back({label[static_cast<std::size_t>(h.v)], {s * h.m, s * h.n}});
      std::sort(nb.begin(), nb.end());  // by neighbour label, then offset (lex-min first)
      for (const auto& [lv, o] : nb) {
        const int v = by_label[static_cast<std::size_t>(lv)];
        if (seen[static_cast<std::size_t>(v)]) continue;
        seen[static_cast<std::size_t>(v)] = 1;
        // o' = o + w_u − w_v = 0 for the smallest u→v offset
        wm[static_cast<std::size_t>(v)] = wm[static_cast<std::size_t>(u)] + o.first;
        wn[static_cast<std::size_t>(v)] = wn[static_cast<std::size_t>(u)] + o.second;
        queue.push_back(v);
      }
    }
  }
  std::vector<std::array<std::int32_t, 4>> rows;
  rows.reserve(edges.size());
  for (const NetworkEdge& e : edges) {
    const auto i = static_cast<std::size_t>(e.i), j = static_cast<std::size_t>(e.j);
    int m = s * e.m + wm[i] - wm[j], n = s * e.n + wn[i] - wn[j];
    int a = label[i], b = label[j];
    if (a > b || (a == b && std::pair(m, n) < std::pair(0, 0))) {  // (j, i, −o) ≡ (i, j, o)
      std::swap(a, b);
      m = -m;
      n = -n;
    }
    rows.push_back({a, b, m, n});
  }
  std::sort(rows.begin(), rows.end());
  std::vector<std::int32_t> out;
  out.reserve(4 * rows.size());
  for (const auto& r : rows) out.insert(out.end(), r.begin(), r.end());
  return out;
}

}  // namespace

std::string NetworkKey::hex() const {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
  return buf;
}

NetworkKey canonical_network_key(const std::vector<double>& diameter,
                                 std::span<const NetworkEdge> edges_in,
                                 const NetworkKeyOptions& opt) {
  const int N = static_cast<int>(diameter.size());
  std::vector<NetworkEdge> edges(edges_in.begin(), edges_in.end());
  for (const NetworkEdge& e : edges) {
    if (e.i < 0 || e.j < 0 || e.i >= N || e.j >= N)
      throw std::invalid_argument("network edge with particle index out of range");
    if (e.i == e.j && e.m == 0 && e.n == 0)
      throw std::invalid_argument("network edge of a particle with itself at zero offset");
  }
  // Colours: index of the diameter among the distinct diameters (ascending).
  std::vector<double> sizes(diameter);
  std::sort(sizes.begin(), sizes.end());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  std::vector<int> colour(static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i)
    colour[static_cast<std::size_t>(i)] = static_cast<int>(
        std::lower_bound(sizes.begin(), sizes.end(), diameter[static_cast<std::size_t>(i)]) -
        sizes.begin());

  // Contacted particles get nauty vertices 0..np−1; pairs follow.
  std::vector<int> vid(static_cast<std::size_t>(N), -1), vpart;
  std::map<std::pair<int, int>, int> pair_mult;  // unordered pair (or self-loop) → contacts
  for (const NetworkEdge& e : edges) {
    for (int p : {e.i, e.j})
      if (vid[static_cast<std::size_t>(p)] < 0) {
        vid[static_cast<std::size_t>(p)] = static_cast<int>(vpart.size());
        vpart.push_back(p);
      }
    ++pair_mult[{std::min(e.i, e.j), std::max(e.i, e.j)}];
  }
  const int np = static_cast<int>(vpart.size());
  const int nv = np + static_cast<int>(pair_mult.size());

  // Adjacency of the contacted particles (nauty ids), offsets from each end.
  std::vector<std::vector<Half>> adj(static_cast<std::size_t>(np));
  std::vector<NetworkEdge> local;
  local.reserve(edges.size());
  for (const NetworkEdge& e : edges) {
    const int a = vid[static_cast<std::size_t>(e.i)], b = vid[static_cast<std::size_t>(e.j)];
    local.push_back({a, b, e.m, e.n});
    adj[static_cast<std::size_t>(a)].push_back({b, e.m, e.n});
    adj[static_cast<std::size_t>(b)].push_back({a, -e.m, -e.n});
  }

  std::vector<int> label(static_cast<std::size_t>(np)), by_label(static_cast<std::size_t>(np));
  std::vector<std::vector<int>> group;  // automorphisms restricted to particles
  if (np > 0) {
    const int m = SETWORDSNEEDED(nv);
    nauty_check(WORDSIZE, m, nv, NAUTYVERSIONID);
    std::vector<setword> g(static_cast<std::size_t>(m) * static_cast<std::size_t>(nv), 0);
    int pv = np;
    // Vertex order for the partition: particles by colour, then pairs by multiplicity.
    std::vector<std::pair<std::pair<int, int>, int>> order;  // ((class, colour), vertex)
    for (int a = 0; a < np; ++a)
      order.push_back({{0, colour[static_cast<std::size_t>(vpart[static_cast<std::size_t>(a)])]}, a});
    for (const auto& [pr, mult] : pair_mult) {
      const int a = vid[static_cast<std::size_t>(pr.first)], b = vid[static_cast<std::size_t>(pr.second)];
      ADDONEEDGE(g.data(), a, pv, m);
      if (b != a) {  // (a self-image contact gives a pair vertex with one neighbour)
        ADDONEEDGE(g.data(), b, pv, m);
      }
      order.push_back({{1, mult}, pv});
      ++pv;
    }
    std::sort(order.begin(), order.end());
    std::vector<int> lab(static_cast<std::size_t>(nv)), ptn(static_cast<std::size_t>(nv)),
        orbits(static_cast<std::size_t>(nv));
    for (int k = 0; k < nv; ++k) {
      lab[static_cast<std::size_t>(k)] = order[static_cast<std::size_t>(k)].second;
      ptn[static_cast<std::size_t>(k)] =
          (k + 1 < nv && order[static_cast<std::size_t>(k + 1)].first == order[static_cast<std::size_t>(k)].first) ? 1 : 0;
    }
    std::vector<setword> canon(g.size());
    DEFAULTOPTIONS_GRAPH(options);
    options.getcanon = TRUE;
    options.defaultptn = FALSE;
    options.userautomproc = collect_generator;
    statsblk stats;
    std::vector<std::vector<int>> generators;
    tl_generators = &generators;
    tl_generator_size = np;
    densenauty(g.data(), lab.data(), ptn.data(), orbits.data(), &options, &stats, m, nv,
               canon.data());
    tl_generators = nullptr;
    // Particles keep their colour cells, which come first: lab[0..np) are particles.
    for (int k = 0; k < np; ++k) {
      by_label[static_cast<std::size_t>(k)] = lab[static_cast<std::size_t>(k)];
      label[static_cast<std::size_t>(lab[static_cast<std::size_t>(k)])] = k;
    }
    // Group closure (on particles; an automorphism is determined by its action on them
    // because every pair vertex is fixed by its two ends).
    std::vector<int> id(static_cast<std::size_t>(np));
    for (int a = 0; a < np; ++a) id[static_cast<std::size_t>(a)] = a;
    std::set<std::vector<int>> seen{id};
    group.push_back(id);
    for (std::size_t q = 0; q < group.size(); ++q) {
      for (const auto& gen : generators) {
        std::vector<int> c(static_cast<std::size_t>(np));
        for (int a = 0; a < np; ++a)
          c[static_cast<std::size_t>(a)] = gen[static_cast<std::size_t>(group[q][static_cast<std::size_t>(a)])];
        if (seen.insert(c).second) {
          group.push_back(std::move(c));
          if (group.size() > opt.max_group)
            throw std::runtime_error("canonical_network_key: automorphism group larger than " +
                                     std::to_string(opt.max_group));
        }
      }
    }
  }

  // Smallest gauge-fixed contact list over the group and the sign.
  std::vector<std::int32_t> best;
  bool have = false;
  std::vector<int> lab_a(static_cast<std::size_t>(np)), by_a(static_cast<std::size_t>(np));
  for (const auto& alpha : group) {
    for (int a = 0; a < np; ++a) {
      lab_a[static_cast<std::size_t>(a)] = label[static_cast<std::size_t>(alpha[static_cast<std::size_t>(a)])];
      by_a[static_cast<std::size_t>(lab_a[static_cast<std::size_t>(a)])] = a;
    }
    for (int s : {1, -1}) {
      if (s < 0 && !opt.half_turn) continue;
      auto rows = gauge_fixed(adj, local, lab_a, by_a, s);
      if (!have || rows < best) {
        best = std::move(rows);
        have = true;
      }
    }
  }

  NetworkKey key;
  auto& c = key.certificate;
  c.push_back(N);
  c.push_back(static_cast<std::int32_t>(sizes.size()));
  for (double d : sizes) c.push_back(static_cast<std::int32_t>(std::llround(d * 1e9)));
  // colours of the contacted particles in canonical order, then of the others (sorted)
  for (int k = 0; k < np; ++k)
    c.push_back(colour[static_cast<std::size_t>(vpart[static_cast<std::size_t>(by_label[static_cast<std::size_t>(k)])])]);
  std::vector<int> rest;
  for (int i = 0; i < N; ++i)
    if (vid[static_cast<std::size_t>(i)] < 0) rest.push_back(colour[static_cast<std::size_t>(i)]);
  std::sort(rest.begin(), rest.end());
  c.insert(c.end(), rest.begin(), rest.end());
  c.push_back(static_cast<std::int32_t>(edges.size()));
  c.insert(c.end(), best.begin(), best.end());
  std::uint64_t h = splitmix(0x6e65746b6579ULL);  // "netkey"
  for (std::int32_t w : c) h = splitmix(h ^ static_cast<std::uint32_t>(w));
  key.hash = h;
  return key;
}

std::vector<double> connectivity_spectrum(int n, std::span<const NetworkEdge> edges) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  for (const NetworkEdge& e : edges) {
    if (e.i < 0 || e.j < 0 || e.i >= n || e.j >= n)
      throw std::invalid_argument("network edge with particle index out of range");
    if (e.i == e.j) continue;
    A(e.i, e.j) = A(e.j, e.i) = 1.0;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A, Eigen::EigenvaluesOnly);
  const Eigen::VectorXd& ev = es.eigenvalues();
  return {ev.data(), ev.data() + ev.size()};
}

bool same_spectrum(const std::vector<double>& a, const std::vector<double>& b, double tolerance) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (std::abs(a[k] - b[k]) > tolerance) return false;
  return true;
}

}  // namespace msfam::sim
