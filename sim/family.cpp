#include "sim/family.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>

#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "sim/branch.hpp"
#include "sim/jamming_point.hpp"

namespace msfam::sim {

const char* to_string(EndType t) {
  switch (t) {
    case EndType::Range: return "range";
    case EndType::Kink: return "kink";
    case EndType::Jump: return "jump";
    case EndType::Continuous: return "continuous";
    case EndType::Failed: return "failed";
  }
  return "?";
}

const char* to_string(EndCause c) {
  switch (c) {
    case EndCause::Range: return "range";
    case EndCause::Force: return "force";
    case EndCause::Contact: return "contact";
    case EndCause::Unstable: return "unstable";
    case EndCause::NoSolution: return "no_solution";
  }
  return "?";
}

namespace {

using Key4 = std::tuple<int, int, int, int>;

Key4 key4(const Contact& c) { return {c.i, c.j, c.m, c.n}; }

// Contact vector of (i, j, m, n) in cell at positions x.
void contact_vector(const Cell& cell, const Vec& x, int i, int j, int m, int n, double& vx, double& vy) {
  vx = x[2 * j] - x[2 * i] + cell.L * (m + n * cell.gamma);
  vy = x[2 * j + 1] - x[2 * i + 1] + cell.L * n;
}

Contact make_contact(const Disks& d, const Cell& cell, const Vec& x, int i, int j, int m, int n) {
  Contact c;
  c.i = i;
  c.j = j;
  c.m = m;
  c.n = n;
  contact_vector(cell, x, i, j, m, n, c.vx, c.vy);
  c.r = std::hypot(c.vx, c.vy);
  c.sigma = d.sigma(i, j);
  return c;
}

Backbone backbone_from(const Disks& d, const Cell& cell, const Vec& x, std::vector<Contact> cs) {
  Backbone b = find_backbone(cs, d.n());
  for (auto& c : b.contacts) c = make_contact(d, cell, x, c.i, c.j, c.m, c.n);
  return b;
}

// Tangent of the network's solution curve: min-norm t with J_{x,L} t = −∂r/∂γ.
// Returns dx/dγ for every particle (rattlers affine: (y, 0) + (L'/L) x) and dL/dγ.
void tangent(const Disks& d, const Cell& cell, const Vec& x, const Backbone& b, Vec& tx, double& tL,
             Mat* J_out = nullptr) {
  const auto idx = b.index();
  const int nb = b.size;
  const auto nc = static_cast<Eigen::Index>(b.contacts.size());
  Mat J = Mat::Zero(nc, 2 * nb + 1);
  Vec rhs(nc);
  for (Eigen::Index k = 0; k < nc; ++k) {
    const Contact& c = b.contacts[static_cast<std::size_t>(k)];
    double vx, vy;
    contact_vector(cell, x, c.i, c.j, c.m, c.n, vx, vy);
    const double r = std::hypot(vx, vy), nx = vx / r, ny = vy / r;
    const int a = idx[static_cast<std::size_t>(c.i)], bb = idx[static_cast<std::size_t>(c.j)];
    J(k, 2 * bb) += nx;
    J(k, 2 * bb + 1) += ny;
    J(k, 2 * a) -= nx;
    J(k, 2 * a + 1) -= ny;
    J(k, 2 * nb) = nx * (c.m + c.n * cell.gamma) + ny * c.n;
    rhs[k] = -nx * cell.L * c.n;  // −∂r/∂γ
  }
  (void)d;
  if (J_out) *J_out = J;
  Eigen::CompleteOrthogonalDecomposition<Mat> cod(J);
  const Vec t = nc > 0 ? Vec(cod.solve(rhs)) : Vec::Zero(2 * nb + 1);
  tL = t[2 * nb];
  tx.resize(x.size());
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    if (idx[i] >= 0) {
      tx[2 * ii] = t[2 * idx[i]];
      tx[2 * ii + 1] = t[2 * idx[i] + 1];
    } else {
      tx[2 * ii] = x[2 * ii + 1] + tL / cell.L * x[2 * ii];
      tx[2 * ii + 1] = tL / cell.L * x[2 * ii + 1];
    }
  }
}

// Hyperstatic networks have self-stresses: force balance fixes f only up to f0 + N t
// (N spans the null space of Jᵀ). The network is held by repulsive contacts iff some
// such f has every component positive, so take the t that maximises min_c f_c: a small
// linear programme, solved by enumerating its vertices (k+1 active constraints for a
// k-dimensional self-stress space; k ≤ 2, else the minimum-norm f is kept).
Vec most_positive_forces(const Mat& J, const Vec& f0) {
  const Eigen::Index nc = J.rows();
  if (nc == 0) return f0;
  Eigen::JacobiSVD<Mat> svd(J.transpose(), Eigen::ComputeFullV);
  const Vec& sv = svd.singularValues();
  const double tol = 1e-10 * (sv.size() ? sv[0] : 1.0);
  Eigen::Index rank = 0;
  for (Eigen::Index k = 0; k < sv.size(); ++k) rank += sv[k] > tol;
  const Eigen::Index k = nc - rank;
  if (k == 0 || k > 2) return f0;
  const Mat N = svd.matrixV().rightCols(k);  // nc × k self-stresses
  double best_s = -std::numeric_limits<double>::infinity();
  Vec best = f0;
  // constraints f0_c + N_c t ≥ s; vertices: k+1 of them active
  std::vector<Eigen::Index> pick(static_cast<std::size_t>(k + 1));
  auto try_vertex = [&]() {
    Mat A(k + 1, k + 1);
    Vec rhs(k + 1);
    for (Eigen::Index r = 0; r <= k; ++r) {
      const Eigen::Index c = pick[static_cast<std::size_t>(r)];
      A.row(r).head(k) = N.row(c);
      A(r, k) = -1.0;  // N_c t − s = −f0_c
      rhs[r] = -f0[c];
    }
    Eigen::FullPivLU<Mat> lu(A);
    if (lu.rank() < k + 1) return;
    const Vec sol = lu.solve(rhs);
    const Vec f = f0 + N * sol.head(k);
    const double s = f.minCoeff();
    if (s > best_s + 1e-15) {
      best_s = s;
      best = f;
    }
  };
  if (k == 1) {
    for (Eigen::Index a = 0; a < nc; ++a)
      for (Eigen::Index b = a + 1; b < nc; ++b) {
        pick = {a, b};
        try_vertex();
      }
  } else {
    for (Eigen::Index a = 0; a < nc; ++a)
      for (Eigen::Index b = a + 1; b < nc; ++b)
        for (Eigen::Index c = b + 1; c < nc; ++c) {
          pick = {a, b, c};
          try_vertex();
        }
  }
  return best_s > f0.minCoeff() ? best : f0;
}

bool relax_rattlers(const Disks& d, const Cell& cell, Vec& x, const Backbone& b);

struct Probe {
  bool valid = false;
  EndCause cause = EndCause::NoSolution;
  int force_contact = -1;      // contact with the smallest force
  NetworkEdge gap_pair{};      // pair image with the smallest gap
  double min_force = 0, min_gap = 0;
  NetworkState state;          // solved state (when converged)
  double dphi = 0, phi = 0;
  Vec tx;
  double tL = 0;
  bool rattler_caged = false;
};

// Smallest gap over backbone pair images that are not contacts; also lists images with
// gap below `near` into *near_list.
double min_gap(const Disks& d, const Cell& cell, const Vec& x, const Backbone& b, NetworkEdge& which,
               double near = -1, std::vector<NetworkEdge>* near_list = nullptr) {
  std::set<Key4> in;
  for (const auto& c : b.contacts) in.insert(key4(c));
  double best = std::numeric_limits<double>::infinity();
  const int n = d.n();
  for (int i = 0; i < n; ++i) {
    if (b.rattler[static_cast<std::size_t>(i)]) continue;
    for (int j = i + 1; j < n; ++j) {
      if (b.rattler[static_cast<std::size_t>(j)]) continue;
      const double s = d.sigma(i, j);
      const double dx = x[2 * j] - x[2 * i], dy = x[2 * j + 1] - x[2 * i + 1];
      cell.for_each_image(dx, dy, s + 0.5, [&](double vx, double vy, double r2, int, int) {
        int m, nn;
        cell.image_offsets(dx, dy, vx, vy, m, nn);
        if (in.count({i, j, m, nn})) return;
        const double g = std::sqrt(r2) - s;
        if (g < best) {
          best = g;
          which = {i, j, m, nn};
        }
        if (near_list && g < near) near_list->push_back({i, j, m, nn});
      });
    }
  }
  return std::isfinite(best) ? best : 0.5;
}

// Solve the network of `b` at strain gamma from the predictor (x0, L0) and check validity.
Probe probe(const Disks& d, const Vec& x0, double L0, double gamma, const Backbone& b,
            const FamilyOptions& opt, double max_move) {
  Probe p;
  const Cell cell{L0, gamma};
  const JammingPoint jp = solve_jamming_point(d, cell, x0, b, 4e-16, 60);
  if (!jp.converged || jp.max_residual > 1e-12) return p;
  // a corrector far from the predictor went to another branch
  double move = 0;
  const auto idx = b.index();
  for (std::size_t i = 0; i < idx.size(); ++i)
    if (idx[i] >= 0)
      move = std::max(move, std::hypot(jp.x[2 * static_cast<Eigen::Index>(i)] - x0[2 * static_cast<Eigen::Index>(i)],
                                       jp.x[2 * static_cast<Eigen::Index>(i) + 1] - x0[2 * static_cast<Eigen::Index>(i) + 1]));
  if (move > max_move) return p;
  p.state.cell = jp.cell;
  p.state.x = jp.x;
  p.state.backbone = b;
  p.state.backbone.contacts = jp.contacts;
  p.phi = jp.phi_j;
  p.min_gap = min_gap(d, jp.cell, jp.x, b, p.gap_pair);
  Mat J;
  tangent(d, jp.cell, jp.x, p.state.backbone, p.tx, p.tL, &J);
  p.dphi = -2.0 * p.phi * p.tL / jp.cell.L;
  // Jammed (a strict maximum of φ on the network): force balance J_xᵀ f = 0, J_Lᵀ f = 1
  // must hold. A network with too few contacts (floppy with L free) fails here.
  {
    const Vec f = Eigen::Map<const Vec>(jp.forces.data(), static_cast<Eigen::Index>(jp.forces.size()));
    Vec res = J.transpose() * f;
    res[res.size() - 1] -= 1.0;
    if (!(res.cwiseAbs().maxCoeff() < 1e-8 * std::max(1.0, f.cwiseAbs().maxCoeff()))) {
      p.cause = EndCause::Unstable;
      return p;
    }
    const Vec fp = most_positive_forces(J, f);
    p.min_force = std::numeric_limits<double>::infinity();
    for (Eigen::Index k = 0; k < fp.size(); ++k)
      if (fp[k] < p.min_force) {
        p.min_force = fp[k];
        p.force_contact = static_cast<int>(k);
      }
  }
  if (!(p.min_force > 0)) {
    p.cause = EndCause::Force;
    return p;
  }
  if (p.min_gap < 0) {
    p.cause = EndCause::Contact;
    return p;
  }
  if (!relax_rattlers(d, p.state.cell, p.state.x, b)) {
    p.cause = EndCause::Contact;  // a rattler's cage closed on it
    p.rattler_caged = true;
    return p;
  }
  const StabilityReport st = check_stability(stiffness_matrix(p.state.backbone), b.size, opt.ms_threshold);
  if (!st.mechanically_stable) {
    p.cause = EndCause::Unstable;
    return p;
  }
  p.valid = true;
  return p;
}

FamilyPoint point_of(const Probe& p) {
  FamilyPoint q;
  q.gamma = p.state.cell.gamma;
  q.L = p.state.cell.L;
  q.phi = p.phi;
  q.dphi = p.dphi;
  q.min_force = p.min_force;
  q.min_gap = p.min_gap;
  q.x = p.state.x;
  return q;
}

// Largest non-affine displacement of backbone particles between state a (positions xa in
// cell ca) and b, comparing fractional coordinates modulo the lattice, mean removed.
double nonaffine(const Cell& ca, const Vec& xa, const Cell& cb, const Vec& xb,
                 const std::vector<std::uint8_t>& ra, const std::vector<std::uint8_t>& rb) {
  const std::size_t n = ra.size();
  std::vector<std::array<double, 2>> ds;
  std::vector<std::size_t> who;
  for (std::size_t i = 0; i < n; ++i) {
    if (ra[i] || rb[i]) continue;
    const auto ii = static_cast<Eigen::Index>(i);
    auto frac = [](const Cell& c, double x, double y) {
      const double v = y / c.L;
      return std::array<double, 2>{x / c.L - c.gamma * v, v};
    };
    const auto fa = frac(ca, xa[2 * ii], xa[2 * ii + 1]), fb = frac(cb, xb[2 * ii], xb[2 * ii + 1]);
    double du = fb[0] - fa[0], dv = fb[1] - fa[1];
    du -= std::round(du);
    dv -= std::round(dv);
    ds.push_back({du, dv});
    who.push_back(i);
  }
  if (ds.empty()) return 0;
  // mean on the torus: take the first as reference to avoid wrap splits
  double mu = 0, mv = 0;
  for (auto& e : ds) {
    e[0] -= std::round(e[0] - ds[0][0]);
    e[1] -= std::round(e[1] - ds[0][1]);
    mu += e[0];
    mv += e[1];
  }
  mu /= static_cast<double>(ds.size());
  mv /= static_cast<double>(ds.size());
  double best = 0;
  for (const auto& e : ds) {
    const double u = e[0] - mu, v = e[1] - mv;
    best = std::max(best, std::hypot(cb.L * (u + cb.gamma * v), cb.L * v));
  }
  return best;
}

// Largest clearance of rattler i anywhere in the cell, the other particles held fixed:
//   s* = max_p c(p),   c(p) = min over particles j ≠ i and images of |p − c_j| − σ_ij,
// c_j = x_j + m·a1 + n·a2. c has no interior maximum along one or two active circles, so
// s* is attained where three exclusion circles |p − c_k| = σ_k + s meet (a vertex of the
// additively weighted Voronoi diagram): subtracting the equation of circle 1 from those of
// circles 2, 3 gives p = u + w·s (linear), then |p − c_1| = σ_1 + s is a quadratic in s.
// Every triple of circles within reach of the cell around x_i is tried, and a vertex
// counts only if no circle is nearer than s. Returns s* (−∞ if no vertex) and its p.
double largest_clearance(const Disks& d, const Cell& cell, const Vec& x, int i, double& px, double& py) {
  const int n = d.n();
  const auto ii = static_cast<Eigen::Index>(i);
  const double x0 = x[2 * ii], y0 = x[2 * ii + 1];
  // points of the cell centred on x_i are within ρ = |a1 + a2|/2 ≤ ~0.81 L of it (γ ≤ 1/2);
  // a vertex with clearance s uses circles within ρ + σ + s
  const double rho = 0.5 * cell.L * std::hypot(1.0 + std::abs(cell.gamma), 1.0);
  double smax = 0;
  for (double v : d.diameter) smax = std::max(smax, v);
  const double reach = rho + smax + 0.5;
  struct Circle {
    double cx, cy, r;
  };
  std::vector<Circle> cs;
  for (int j = 0; j < n; ++j) {
    if (j == i) continue;
    const double s = d.sigma(i, j);
    const auto jj = static_cast<Eigen::Index>(j);
    cell.for_each_image(x[2 * jj] - x0, x[2 * jj + 1] - y0, reach,
                        [&](double vx, double vy, double, int, int) { cs.push_back({vx, vy, s}); });
  }
  double best = -std::numeric_limits<double>::infinity();
  const std::size_t m = cs.size();
  auto clearance = [&](double qx, double qy) {
    double c = std::numeric_limits<double>::infinity();
    for (const auto& k : cs) c = std::min(c, std::hypot(qx - k.cx, qy - k.cy) - k.r);
    return c;
  };
  for (std::size_t a = 0; a < m; ++a)
    for (std::size_t b = a + 1; b < m; ++b)
      for (std::size_t c = b + 1; c < m; ++c) {
        const Circle& c1 = cs[a];
        // relative to c1: 2 (c_k − c_1)·q = |c_k − c_1|² − σ_k² + σ_1² − 2 (σ_k − σ_1) s
        const double ax = cs[b].cx - c1.cx, ay = cs[b].cy - c1.cy, bx = cs[c].cx - c1.cx, by = cs[c].cy - c1.cy;
        const double det = 2 * (ax * by - ay * bx);
        if (std::abs(det) < 1e-12) continue;
        const double r1 = ax * ax + ay * ay - cs[b].r * cs[b].r + c1.r * c1.r, k1 = -2 * (cs[b].r - c1.r);
        const double r2 = bx * bx + by * by - cs[c].r * cs[c].r + c1.r * c1.r, k2 = -2 * (cs[c].r - c1.r);
        // q = u + w s with [2a; 2b] q = (r + k s)
        const double ux = (r1 * by - r2 * ay) / det, uy = (ax * r2 - bx * r1) / det;
        const double wx = (k1 * by - k2 * ay) / det, wy = (ax * k2 - bx * k1) / det;
        // |u + w s|² = (σ_1 + s)²
        const double A = wx * wx + wy * wy - 1, B = 2 * (ux * wx + uy * wy - c1.r), C = ux * ux + uy * uy - c1.r * c1.r;
        double roots[2];
        int nr = 0;
        if (std::abs(A) < 1e-14) {
          if (std::abs(B) > 1e-14) roots[nr++] = -C / B;
        } else {
          const double disc = B * B - 4 * A * C;
          if (disc < 0) continue;
          const double sq = std::sqrt(disc), qq = -0.5 * (B + (B >= 0 ? sq : -sq));
          roots[nr++] = qq / A;
          if (qq != 0) roots[nr++] = C / qq;
        }
        for (int t = 0; t < nr; ++t) {
          const double sv = roots[t];
          if (!(sv > best) || sv + c1.r <= 0) continue;
          const double qx = c1.cx + ux + wx * sv, qy = c1.cy + uy + wy * sv;
          if (std::hypot(qx, qy) > rho + 1e-9) continue;  // outside the cell around x_i (an image of another vertex)
          if (clearance(qx, qy) < sv - 1e-10) continue;  // a nearer circle: not a vertex of the diagram
          best = sv;
          px = x0 + qx;
          py = y0 + qy;
        }
      }
  return best;
}

// Rattlers ride along affinely; where that makes one overlap, move it inside its cage
// (backbone frozen): x_i ← x_i − ½ Σ_j (σ_ij − r_ij) n̂_ij, the gradient step of the
// harmonic overlap energy, until no overlap is left (1e-12 σ_s). Where that does not
// converge in 2000 steps (a narrow pocket, or a cage that has closed), the rattler is put
// at its largest-clearance point in the whole cell (largest_clearance); false if that
// clearance is negative: there is no room for it anywhere. So whether a family ends on a
// rattler depends on the backbone alone, not on where the rattler happened to ride
// (three traces of one N = 6 family ended at γ = 0.0876, 0.0900, 0.0904 by where
// their rattler sat).
bool relax_rattlers(const Disks& d, const Cell& cell, Vec& x, const Backbone& b) {
  const int n = d.n();
  std::vector<int> rattlers;
  for (int i = 0; i < n; ++i)
    if (b.rattler[static_cast<std::size_t>(i)]) rattlers.push_back(i);
  if (push_off_overlaps(d, cell, x, rattlers)) return true;
  // each rattler in turn at its largest clearance (the others held where they are)
  for (int i : rattlers) {
    double px = 0, py = 0;
    const double s = largest_clearance(d, cell, x, i, px, py);
    if (!(s >= -1e-12)) return false;
    x[2 * i] = px;
    x[2 * i + 1] = py;
  }
  return true;
}

// True iff no rattler of b overlaps any other particle (r ≥ σ − 1e-9).
bool rattlers_fit(const Disks& d, const Cell& cell, const Vec& x, const Backbone& b) {
  const int n = d.n();
  for (int i = 0; i < n; ++i) {
    if (!b.rattler[static_cast<std::size_t>(i)]) continue;
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const double s = d.sigma(i, j);
      bool overlap = false;
      cell.for_each_image(x[2 * j] - x[2 * i], x[2 * j + 1] - x[2 * i + 1], s - 1e-9,
                          [&](double, double, double, int, int) { overlap = true; });
      if (overlap) return false;
    }
  }
  return true;
}

NetworkEdge edge_of(const Contact& c) { return {c.i, c.j, c.m, c.n}; }

// Contacts of `before` missing from `after` (lost, in the gauge of before) and of `after`
// missing from `before` (gained, in the gauge of after), for two states less than
// `tolerance` apart: a contact is the same if it joins the same particles (i < j in both)
// with separation vectors closer than tolerance (σ_s) — distinct images of one pair differ
// by a lattice vector, of length ≥ L.
void network_change(const Backbone& before, const Backbone& after, double tolerance,
                    std::vector<NetworkEdge>& lost, std::vector<NetworkEdge>& gained) {
  auto same = [&](const Contact& a, const Contact& b) {
    return a.i == b.i && a.j == b.j && std::hypot(a.vx - b.vx, a.vy - b.vy) < tolerance;
  };
  lost.clear();
  gained.clear();
  for (const Contact& a : before.contacts)
    if (std::none_of(after.contacts.begin(), after.contacts.end(), [&](const Contact& b) { return same(a, b); }))
      lost.push_back(edge_of(a));
  for (const Contact& b : after.contacts)
    if (std::none_of(before.contacts.begin(), before.contacts.end(), [&](const Contact& a) { return same(a, b); }))
      gained.push_back(edge_of(b));
}

// Classify the end at `end` (valid) with the invalid probe's cause; dir = ±1.
void classify(const Potential& pot, const Probe& end, const Probe& bad, int dir,
              const FamilyOptions& opt, FamilyEnd& e) {
  const Disks& d = pot.disks();
  e.cause = bad.cause;
  e.phi_end = end.phi;
  const Backbone& b = end.state.backbone;
  NetworkEdge dummy;
  std::vector<NetworkEdge> near;
  min_gap(d, end.state.cell, end.state.x, b, dummy, opt.near_gap, &near);
  if (bad.cause == EndCause::Contact) {
    const NetworkEdge& g = bad.gap_pair;
    if (std::find(near.begin(), near.end(), g) == near.end()) near.push_back(g);
  }
  const int nc = static_cast<int>(b.contacts.size());
  bool found = false;
  // Candidate changes: remove a set S of contacts (|S| ≤ 2) and add a set A of near
  // pair images (|A| ≤ 2), smallest change first; the first valid one is taken, and the
  // valid candidates of that size are counted (more than one: ambiguous).
  std::vector<std::vector<int>> subsets_s{{}}, subsets_a{{}};
  for (int k = 0; k < nc; ++k) subsets_s.push_back({k});
  for (int k = 0; k < nc; ++k)
    for (int l = k + 1; l < nc; ++l) subsets_s.push_back({k, l});
  const int nn = static_cast<int>(near.size());
  for (int k = 0; k < nn; ++k) subsets_a.push_back({k});
  for (int k = 0; k < nn; ++k)
    for (int l = k + 1; l < nn; ++l) subsets_a.push_back({k, l});
  // Continuations are tried just past the end first (just_past, far beyond the end's
  // location tolerance), then `past` beyond it. Only the first is sure to reach
  // the adjacent family: a neighbour shorter than `past` is skipped by the second (at N = 4
  // a 5.6e-9-long hyperstatic family between two others was), which then links to the
  // family after it. The second is kept for ends where the first finds nothing valid.
  for (const double distance : {opt.just_past, opt.past}) {
    if (found) break;
    e.candidates_valid = 0;
    const double target = end.state.cell.gamma + dir * distance;
    for (std::size_t size = 1; size <= 4 && !found; ++size) {
      for (const auto& S : subsets_s) {
        for (const auto& A : subsets_a) {
          if (S.size() + A.size() != size) continue;
          std::vector<Contact> cs;
          for (int k = 0; k < nc; ++k)
            if (std::find(S.begin(), S.end(), k) == S.end()) cs.push_back(b.contacts[static_cast<std::size_t>(k)]);
          for (int a : A) {
            const NetworkEdge& g = near[static_cast<std::size_t>(a)];
            cs.push_back(make_contact(d, end.state.cell, end.state.x, g.i, g.j, g.m, g.n));
          }
          Backbone nb = backbone_from(d, end.state.cell, end.state.x, cs);
          // A change that makes a rattler is accepted only if the new rattler overlaps
          // nothing at the end (its cage is not tracked further, header comment).
          if (nb.size != b.size && !rattlers_fit(d, end.state.cell, end.state.x, nb)) continue;
          Vec tx;
          double tL;
          tangent(d, end.state.cell, end.state.x, nb, tx, tL);
          const double h = target - end.state.cell.gamma;
          Probe p = probe(d, end.state.x + h * tx, end.state.cell.L + h * tL, target, nb, opt, 1e-5);
          if (p.valid) {  // a removed contact must open (not stay at r = σ by redundancy)
            for (int k : S) {
              const Contact& c = b.contacts[static_cast<std::size_t>(k)];
              double vx, vy;
              contact_vector(p.state.cell, p.state.x, c.i, c.j, c.m, c.n, vx, vy);
              if (std::hypot(vx, vy) - c.sigma < 1e-12) p.valid = false;
            }
          }
          if (!p.valid) continue;
          ++e.candidates_valid;
          if (found) continue;
          found = true;
          e.has_next = true;
          e.next = p.state;
          e.next_ms = true;
          e.phi_next = p.phi;
          e.lost.clear();
          e.gained.clear();
          for (int k : S) e.lost.push_back(edge_of(b.contacts[static_cast<std::size_t>(k)]));
          for (int a : A) e.gained.push_back(near[static_cast<std::size_t>(a)]);
          e.type = (!S.empty() && !A.empty()) ? EndType::Kink : EndType::Continuous;
        }
      }
    }
  }
  if (found) {
    // φ_J of the new network at the end strain itself (as `transitions` records a kink's φ
    // after), from its state just_past beyond.
    const Cell at_end{e.next.cell.L, end.state.cell.gamma};
    const JammingPoint jp = solve_jamming_point(d, at_end, e.next.x, e.next.backbone, 4e-16, 60);
    if (jp.converged && jp.max_residual <= 1e-12) e.phi_next = jp.phi_j;
    return;
  }
  // No stable continuation: the protocol re-jams from the end state strained by jump_offset.
  const double h = opt.jump_offset * dir;
  Cell cell = end.state.cell;
  Vec x = end.state.x;
  for (int i = 0; i < d.n(); ++i) x[2 * i] += h * x[2 * i + 1];
  cell.gamma += h;
  // The protocol, and the fast protocol if it fails or stops in a non-MS state (docs/methods.md §10.9).
  e.type = EndType::Jump;
  Packing pk;
  bool ok = false;
  if (!x.allFinite() || !std::isfinite(cell.L)) {
    e.type = EndType::Failed;
    return;
  }
  for (int attempt = 0; attempt < 2 && !ok; ++attempt) {
    const ProtocolOptions po = attempt == 0 ? opt.protocol : ProtocolOptions::named("fast");
    const JamResult jr = jam_from(pot, cell, x, po);
    if (!jr.success) continue;
    pk = analyze(pot, jr, opt.analysis);
    ok = pk.mechanically_stable;
  }
  if (!ok) {
    e.type = EndType::Failed;
    return;
  }
  e.has_next = true;
  e.next_ms = true;
  e.next = state_from_packing(pk, opt);
  e.phi_next = pk.phi_j;
  e.displacement = nonaffine(cell, x, e.next.cell, e.next.x, b.rattler, e.next.backbone.rattler);
  // A landing without finite displacement is a continuous change the candidate search
  // missed (typically a rattler joining the backbone, which adds three contacts at once):
  // a kink. Jumps move 0.01 … 1 σ_s, continuous changes over `past` ~1e-7 (docs/methods.md §10.10).
  // Its contacts lost and gained are read off by comparing the two networks.
  if (e.displacement < 1e-5) {
    e.type = EndType::Kink;
    network_change(b, e.next.backbone, 1e-4, e.lost, e.gained);
  }
}

// The backbone of a family state as a system of its own, for Branch (sim/branch.hpp): the
// backbone disks only (rattlers stay with the family: they ride affinely and are put back
// into their cage at every sample, relax_rattlers), mirrored by x → −x for dir = −1
// (γ → −γ, image offsets (m, n) → (−m, n): docs/methods.md §1), so that Branch::follow,
// which advances γ upwards, traces the family downwards too. Contacts keep i < j: the
// backbone disks keep their order.
struct BackboneFrame {
  BackboneFrame(const Potential& full, const Backbone& b, int direction) : dir(direction) {
    std::vector<double> diameter;
    std::vector<int> index(b.rattler.size(), -1);
    for (std::size_t i = 0; i < b.rattler.size(); ++i)
      if (!b.rattler[i]) {
        index[i] = static_cast<int>(disk.size());
        disk.push_back(static_cast<int>(i));
        diameter.push_back(full.disks().diameter[i]);
      }
    pot = std::make_unique<Potential>(Disks{diameter}, full.law());
    backbone.rattler.assign(disk.size(), 0);
    backbone.size = static_cast<int>(disk.size());
    for (Contact c : b.contacts) {
      c.i = index[static_cast<std::size_t>(c.i)];
      c.j = index[static_cast<std::size_t>(c.j)];
      c.m *= dir;
      c.vx *= dir;
      backbone.contacts.push_back(c);
    }
  }
  [[nodiscard]] Cell cell_of(const Cell& c) const { return {c.L, dir * c.gamma}; }
  [[nodiscard]] Vec x_of(const Vec& x) const {
    Vec y(2 * static_cast<Eigen::Index>(disk.size()));
    for (std::size_t k = 0; k < disk.size(); ++k) {
      y[2 * static_cast<Eigen::Index>(k)] = dir * x[2 * disk[k]];
      y[2 * static_cast<Eigen::Index>(k) + 1] = x[2 * disk[k] + 1];
    }
    return y;
  }
  [[nodiscard]] NetworkEdge edge_of(const Contact& c) const {
    return {disk[static_cast<std::size_t>(c.i)], disk[static_cast<std::size_t>(c.j)], dir * c.m, c.n};
  }
  int dir;
  std::vector<int> disk;  ///< frame disk k is disk disk[k] of the system
  std::unique_ptr<Potential> pot;
  Backbone backbone;
};

BranchOptions branch_options(const FamilyOptions& opt) {
  BranchOptions bo;
  bo.max_step = opt.step;
  bo.first_step = opt.step;
  bo.event_tolerance = opt.locate_tolerance;
  bo.min_step = std::min(bo.min_step, opt.locate_tolerance);
  bo.ms_threshold = opt.ms_threshold;
  bo.fast_event_location = false;  // BranchOptions: the N = 4 junctions near γ ≈ 0.40
  return bo;
}

// The family state of branch point p: its backbone from the frame, its rattlers at the
// fractional coordinates they had in `prev` (affine), put back into their cage
// (relax_rattlers). False if a rattler has no room anywhere in the cell.
bool family_state_of(const Disks& d, const BackboneFrame& fr, const BranchPoint& p, const NetworkState& prev,
                     NetworkState& out) {
  out.cell = {p.cell.L, fr.dir * p.gamma};
  out.x = prev.x;
  out.backbone = prev.backbone;
  const auto n = static_cast<Eigen::Index>(d.n());
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!prev.backbone.rattler[static_cast<std::size_t>(i)]) continue;
    const double v = prev.x[2 * i + 1] / prev.cell.L, u = prev.x[2 * i] / prev.cell.L - prev.cell.gamma * v;
    out.x[2 * i] = out.cell.L * (u + out.cell.gamma * v);
    out.x[2 * i + 1] = out.cell.L * v;
  }
  for (std::size_t k = 0; k < fr.disk.size(); ++k) {
    out.x[2 * fr.disk[k]] = fr.dir * p.x[2 * static_cast<Eigen::Index>(k)];
    out.x[2 * fr.disk[k] + 1] = p.x[2 * static_cast<Eigen::Index>(k) + 1];
  }
  for (auto& c : out.backbone.contacts) c = make_contact(d, out.cell, out.x, c.i, c.j, c.m, c.n);
  return fr.disk.size() == static_cast<std::size_t>(d.n()) || relax_rattlers(d, out.cell, out.x, out.backbone);
}

FamilyPoint sample_of(const Disks& d, const BackboneFrame& fr, const BranchPoint& p, const NetworkState& s) {
  FamilyPoint q;
  q.gamma = s.cell.gamma;
  q.L = s.cell.L;
  q.phi = d.phi(s.cell.L);
  // φ = A/L²: dφ/dγ = −2 φ (dL/dγ_frame) (dγ_frame/dγ) / L
  q.dphi = -2.0 * q.phi * p.tangent[2 * fr.backbone.size] * fr.dir / s.cell.L;
  q.min_force = p.force.empty() ? 0.0 : *std::min_element(p.force.begin(), p.force.end());
  q.min_gap = p.closest.sigma > 0 ? p.closest.r - p.closest.sigma : p.gap_margin;
  q.x = s.x;
  return q;
}

EndCause cause_of(BranchEnd e) {
  switch (e) {
    case BranchEnd::ForceZero: return EndCause::Force;
    case BranchEnd::GapZero: return EndCause::Contact;
    case BranchEnd::Unstable: return EndCause::Unstable;
    default: return EndCause::NoSolution;
  }
}

// Trace from the valid probe `start` in direction dir, appending samples (not `start`), and
// classify the end.
void march(const Potential& pot, const Probe& start, int dir, const FamilyOptions& opt,
           std::vector<FamilyPoint>& pts, FamilyEnd& e, int& solves) {
  const Disks& d = pot.disks();
  const BackboneFrame fr(pot, start.state.backbone, dir);
  Branch br(*fr.pot, fr.backbone, 0, branch_options(opt));
  const double bound = dir > 0 ? opt.gamma_max : -opt.gamma_min;  // in the frame
  Probe end;  // the state at the end (valid) and the cause
  Probe bad;
  end.valid = true;
  NetworkState cur = start.state;
  BranchPoint p;
  const std::int64_t c0 = br.corrections();
  const bool started = br.start(fr.cell_of(cur.cell), fr.x_of(cur.x), p) && p.margin() > 0;
  auto finish = [&](const NetworkState& s, double bracket, EndCause cause) {
    solves += static_cast<int>(br.corrections() - c0);
    end.state = s;
    end.phi = d.phi(s.cell.L);
    bad.cause = cause;
    e.gamma = s.cell.gamma;
    e.bracket = bracket;
    classify(pot, end, bad, dir, opt, e);
  };
  if (!started) {  // the seed's network takes no step at all (the probe said it is valid)
    finish(start.state, 0, p.x.size() > 0 ? cause_of(p.limiting()) : EndCause::NoSolution);
    return;
  }
  double h = opt.step;
  bool probed_bound = false;
  for (;;) {
    if (p.gamma >= bound && !probed_bound) {
      // A network can end exactly at the range's end (a junction at γ = 0 or 1/2, where the
      // mirror image of the family meets it, docs/methods.md §1): then the family is not
      // clipped there. Followed kBoundProbe past the bound, such an end is located as any.
      constexpr double kBoundProbe = 1e-9;
      probed_bound = true;
      Branch::Result r = br.follow(p, bound + kBoundProbe);
      if (r.end != BranchEnd::Reached && r.end != BranchEnd::Bound) {
        NetworkState s;
        if (family_state_of(d, fr, r.last, cur, s)) {
          if (r.last.gamma > p.gamma) pts.push_back(sample_of(d, fr, r.last, s));
          const bool bracketed = r.end == BranchEnd::ForceZero || r.end == BranchEnd::GapZero || r.end == BranchEnd::Unstable;
          if (r.end == BranchEnd::GapZero) bad.gap_pair = fr.edge_of(r.beyond.closest);
          finish(s, bracketed ? r.beyond.gamma - r.last.gamma : 0, cause_of(r.end));
          return;
        }
      }
    }
    if (p.gamma >= bound) {
      solves += static_cast<int>(br.corrections() - c0);
      e.type = EndType::Range;
      e.cause = EndCause::Range;
      e.gamma = cur.cell.gamma;
      e.phi_end = d.phi(cur.cell.L);
      return;
    }
    const double target = std::min(p.gamma + h, bound);
    Branch::Result r = br.follow(p, target);
    // An event whose far end is still the step's own end point (beyond.gamma == target:
    // no point nearer the root had a negative margin) is a discontinuity, not a root: the
    // corrector of the long step landed on another solution of the same constraints (two
    // N = 4 branches of one hyperstatic network 7e-4 apart in φ_J did this). The step is
    // retried shorter.
    const bool from_far_end = (r.end == BranchEnd::ForceZero || r.end == BranchEnd::GapZero ||
                               r.end == BranchEnd::Unstable) && r.beyond.gamma == target && r.points == 0;
    if (from_far_end && h > 1e3 * opt.locate_tolerance) {
      h *= 0.125;
      continue;
    }
    h = std::min(opt.step, 8 * h);
    NetworkState s;
    if (!family_state_of(d, fr, r.last, cur, s)) {
      // A rattler's cage closes between p and r.last: bisection on its room (a property of
      // the backbone alone, relax_rattlers), from fresh points of the branch.
      BranchPoint lo = p;
      double hi = r.last.gamma;
      NetworkState at = cur;
      while (hi - lo.gamma > opt.locate_tolerance) {
        const double mid = 0.5 * (lo.gamma + hi);
        BranchPoint pm;
        NetworkState sm;
        if (br.point_at(lo, mid, pm) && family_state_of(d, fr, pm, at, sm)) {
          lo = std::move(pm);
          at = std::move(sm);
        } else {
          hi = mid;
        }
      }
      if (lo.gamma > p.gamma) pts.push_back(sample_of(d, fr, lo, at));
      finish(at, hi - lo.gamma, EndCause::Contact);
      return;
    }
    if (r.last.gamma > p.gamma) pts.push_back(sample_of(d, fr, r.last, s));
    cur = std::move(s);
    if (r.end == BranchEnd::Reached || r.end == BranchEnd::Bound) {
      p = std::move(r.last);
      continue;
    }
    const bool bracketed = r.end == BranchEnd::ForceZero || r.end == BranchEnd::GapZero || r.end == BranchEnd::Unstable;
    if (r.end == BranchEnd::GapZero) bad.gap_pair = fr.edge_of(r.beyond.closest);
    finish(cur, bracketed ? r.beyond.gamma - r.last.gamma : 0, cause_of(r.end));
    return;
  }
}

}  // namespace

double Family::mean_phi() const {
  if (points.size() < 2 || length() <= 0) return points.empty() ? 0 : points.front().phi;
  double s = 0;
  for (std::size_t k = 1; k < points.size(); ++k)
    s += 0.5 * (points[k].phi + points[k - 1].phi) * (points[k].gamma - points[k - 1].gamma);
  return s / length();
}

double Family::mean_curvature() const {
  if (points.size() < 2 || length() <= 0) return std::numeric_limits<double>::quiet_NaN();
  return (points.back().dphi - points.front().dphi) / length();
}

double Family::min_curvature() const {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 1; k < points.size(); ++k) {
    const double dg = points[k].gamma - points[k - 1].gamma;
    if (dg < 1e-6) continue;  // too close for a difference of derivatives
    best = std::min(best, (points[k].dphi - points[k - 1].dphi) / dg);
  }
  return best;
}

NetworkState state_from_packing(const Packing& p, const FamilyOptions& opt) {
  NetworkState s;
  s.cell = p.jam_cell;
  s.x = p.x_jam;
  Disks d{p.diameter};
  if (s.x.size() != 2 * d.n() || p.rattler.size() != p.diameter.size() || !s.x.allFinite() ||
      !(s.cell.L > 0))
    throw std::invalid_argument("state_from_packing: packing without a jamming point (x_jam size " +
                                std::to_string(s.x.size()) + ", L " + std::to_string(s.cell.L) + ")");
  std::vector<Contact> cs;
  const int n = d.n();
  for (int i = 0; i < n; ++i) {
    if (p.rattler[static_cast<std::size_t>(i)]) continue;
    for (int j = i + 1; j < n; ++j) {
      if (p.rattler[static_cast<std::size_t>(j)]) continue;
      const double sg = d.sigma(i, j);
      const double dx = s.x[2 * j] - s.x[2 * i], dy = s.x[2 * j + 1] - s.x[2 * i + 1];
      s.cell.for_each_image(dx, dy, sg + opt.contact_tolerance, [&](double vx, double vy, double r2, int, int) {
        if (std::sqrt(r2) < sg - opt.contact_tolerance) return;
        int m, nn;
        s.cell.image_offsets(dx, dy, vx, vy, m, nn);
        cs.push_back(make_contact(d, s.cell, s.x, i, j, m, nn));
      });
    }
  }
  s.backbone = backbone_from(d, s.cell, s.x, cs);
  return s;
}

NetworkKey network_key_of(const std::vector<double>& diameter, const Backbone& b) {
  return canonical_network_key(diameter, network_edges(b.contacts));
}

Family trace_family(const Potential& pot, const NetworkState& seed, const FamilyOptions& opt) {
  const Disks& d = pot.disks();
  Family f;
  f.diameter = d.diameter;
  f.seed_gamma = seed.cell.gamma;
  f.key = network_key_of(d.diameter, seed.backbone);
  Probe p0 = probe(d, seed.x, seed.cell.L, seed.cell.gamma, seed.backbone, opt, 1e-6);
  ++f.solves;
  if (!p0.valid) {
    f.valid_seed = false;
    f.failure = std::string("seed is not a valid state of its network (") + to_string(p0.cause) + ")";
    f.backbone = seed.backbone;
    if (p0.state.x.size() > 0) {
      f.points.push_back(point_of(p0));
    } else {
      FamilyPoint q;
      q.gamma = seed.cell.gamma;
      q.L = seed.cell.L;
      q.phi = d.phi(seed.cell.L);
      q.x = seed.x;
      f.points.push_back(q);
    }
    f.lower.gamma = f.upper.gamma = seed.cell.gamma;
    f.lower.type = f.upper.type = EndType::Failed;
    f.lower.cause = f.upper.cause = p0.cause;
    return f;
  }
  f.backbone = p0.state.backbone;
  std::vector<FamilyPoint> up, down;
  march(pot, p0, +1, opt, up, f.upper, f.solves);
  march(pot, p0, -1, opt, down, f.lower, f.solves);
  f.points.reserve(up.size() + down.size() + 1);
  for (auto it = down.rbegin(); it != down.rend(); ++it) f.points.push_back(std::move(*it));
  f.points.push_back(point_of(p0));
  for (auto& q : up) f.points.push_back(std::move(q));
  return f;
}

bool family_state_at(const Potential& pot, const Family& f, double gamma, NetworkState& out, double* phi) {
  // (within two end-location tolerances of the ends: a family that starts at a junction
  // is located at γ_J ± 1e-9)
  if (f.points.empty() || gamma < f.gamma_begin() - 2e-9 || gamma > f.gamma_end() + 2e-9) return false;
  std::size_t best = 0;
  for (std::size_t k = 1; k < f.points.size(); ++k)
    if (std::abs(f.points[k].gamma - gamma) < std::abs(f.points[best].gamma - gamma)) best = k;
  const FamilyPoint& q = f.points[best];
  Backbone b = f.backbone;
  const Cell c{q.L, q.gamma};
  for (auto& ct : b.contacts) ct = make_contact(pot.disks(), c, q.x, ct.i, ct.j, ct.m, ct.n);
  Vec tx;
  double tL;
  tangent(pot.disks(), c, q.x, b, tx, tL);
  const double h = gamma - q.gamma;
  const Cell cell{q.L + h * tL, gamma};
  const JammingPoint jp = solve_jamming_point(pot.disks(), cell, q.x + h * tx, b, 4e-16, 60);
  if (!jp.converged || jp.max_residual > 1e-11) return false;
  out.cell = jp.cell;
  out.x = jp.x;
  out.backbone = b;
  out.backbone.contacts = jp.contacts;
  if (phi) *phi = jp.phi_j;
  return true;
}

StateGeometry geometry_of(const std::vector<double>& diameter, const NetworkState& s) {
  StateGeometry g;
  g.cell = s.cell;
  for (std::size_t i = 0; i < diameter.size(); ++i) {
    if (s.backbone.rattler[i]) continue;
    g.position.emplace_back(s.x[2 * static_cast<Eigen::Index>(i)], s.x[2 * static_cast<Eigen::Index>(i) + 1]);
    g.diameter.push_back(diameter[i]);
  }
  return g;
}

bool on_family(const Potential& pot, const Family& f, const NetworkKey& key, const NetworkState& s,
               double tolerance) {
  if (!(f.key == key)) return false;
  NetworkState fs;
  if (!family_state_at(pot, f, s.cell.gamma, fs)) return false;
  return same_state(geometry_of(f.diameter, fs), geometry_of(f.diameter, s), tolerance);
}

}  // namespace msfam::sim
