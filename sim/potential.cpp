#include "sim/potential.hpp"

#include <algorithm>
#include <cmath>

namespace msfam::sim {

// Every pair term below computes the overlap as δ = (σ − r)·(1/σ_ij), with 1/σ_ij
// tabulated: σ − r is exact for r ≥ σ/2 (Sterbenz), so δ carries a *relative* error of
// ~2 ulp, where 1 − r/σ has an absolute one of ~1e-16 — 1e-8 relative at the overlaps
// of the target window (δ ~ 1e-8), the size of the force tolerance. It also needs one
// division per contact where the old form had five (a few per cent of an N = 6 trial:
// they were not the critical path). Energies from any of these functions agree to the
// last bit.
double Potential::energy(const Cell& cell, const Vec& x) const {
  double e = 0;
  for_each_contact(cell, x, [&](int i, int j, double, double, double r2, double s) {
    e += law_.energy((s - std::sqrt(r2)) * inv_sigma(i, j));
  });
  return e;
}

template <class Record>
double Potential::energy_gradient_with(const Cell& cell, const Vec& x, Vec& g, Record&& record) const {
  g.setZero(2 * n());
  double* gd = g.data();
  double e = 0;
  for_each_contact(cell, x, [&](int i, int j, double vx, double vy, double r2, double s) {
    const double r = std::sqrt(r2);
    const double inv_r = 1.0 / r;
    const double inv_s = inv_sigma(i, j);
    const double delta = (s - r) * inv_s;
    e += law_.energy(delta);
    const double t = law_.dvdr_inv(delta, inv_s);
    const double t_over_r = t * inv_r;  // ∂V/∂v = t v/r
    const double fx = t_over_r * vx, fy = t_over_r * vy;
    gd[2 * j] += fx;
    gd[2 * j + 1] += fy;
    gd[2 * i] -= fx;
    gd[2 * i + 1] -= fy;
    record(i, j, vx, vy, inv_r, delta, inv_s, t);
  });
  return e;
}

double Potential::energy_gradient(const Cell& cell, const Vec& x, Vec& g) const {
  return energy_gradient_with(cell, x, g, [](int, int, double, double, double, double, double, double) {});
}

double Potential::energy_gradient(const Cell& cell, const Vec& x, Vec& g,
                                  std::vector<PairTerm>& terms) const {
  terms.clear();
  return energy_gradient_with(cell, x, g,
                              [&](int i, int j, double vx, double vy, double inv_r, double delta, double inv_s, double t) {
                                terms.push_back({i, j, vx * inv_r, vy * inv_r, law_.d2vdr2_inv(delta, inv_s), t * inv_r, 1.0 / inv_r, 1.0 / inv_s});
                              });
}

double Potential::energy_gradient_rows(const Cell& cell, const Vec& x, Vec& g,
                                       std::vector<GaussNewtonRow>& rows) const {
  rows.clear();
  return energy_gradient_with(cell, x, g,
                              [&](int i, int j, double vx, double vy, double inv_r, double delta, double inv_s, double t) {
                                // a = sqrt(c) n̂, b = t / sqrt(c) (GaussNewtonRow); harmonic: sqrt(c) = 1/σ
                                const double root_c = law_.is_harmonic() ? inv_s : std::sqrt(law_.d2vdr2_inv(delta, inv_s));
                                const double a_over_v = root_c * inv_r;
                                const double b = law_.is_harmonic() ? -delta : t / root_c;  // t/sqrt(c) = −δ
                                rows.push_back({i, j, vx * a_over_v, vy * a_over_v, b, t});
                              });
}

double curvature(const std::vector<PairTerm>& terms, const Vec& d) {
  const double* pd = d.data();
  double sum = 0;
  for (const PairTerm& t : terms) {
    const double ax = pd[2 * t.j] - pd[2 * t.i], ay = pd[2 * t.j + 1] - pd[2 * t.i + 1];
    const double an = ax * t.nx + ay * t.ny;
    // Δᵀ K Δ = c (n̂·Δ)² + (t/r)(|Δ|² − (n̂·Δ)²)
    sum += t.c * an * an + t.t_over_r * (ax * ax + ay * ay - an * an);
  }
  return sum;
}

double line_minimum(const std::vector<PairTerm>& terms, const Vec& d) {
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  struct Piece {
    double slope, curvature;  // s_k, q_k
    double b, c, dd;          // the opening quadratic: a²·dd + 2a·b + c (c = r² − σ² < 0)
    double opens;             // its positive root, once computed
  };
  if (terms.empty()) return kNone;
  thread_local std::vector<Piece> buffer;  // [0, live): in the model; then this round's openings
  if (buffer.size() < 2 * terms.size()) buffer.resize(2 * terms.size());  // grows only: no refill per call
  Piece* const pieces = buffer.data();
  Piece* const opening = pieces + terms.size();
  const double* pd = d.data();
  double S = 0, Q = 0;  // the model's directional derivative at a = 0 and its slope
  std::size_t live = 0;
  for (const PairTerm& t : terms) {
    const double ax = pd[2 * t.j] - pd[2 * t.i], ay = pd[2 * t.j + 1] - pd[2 * t.i + 1];
    const double an = ax * t.nx + ay * t.ny, dd = ax * ax + ay * ay;
    const double slope = t.t_over_r * t.r * an;
    const double curv = t.c * an * an + t.t_over_r * (dd - an * an);
    S += slope;
    Q += curv;
    pieces[live] = {slope, curv, t.r * an, t.r * t.r - t.sigma * t.sigma, dd, 0};
    live += dd > 0 ? 1 : 0;  // a pair that does not move never opens
  }
  // Rounds: take the candidate a (the zero of the current model's derivative, or +∞ if
  // it has none); the pairs whose quadratic is positive at a open before it — usually
  // none, and a is the Newton step −S/Q. Otherwise walk those in order of their opening
  // points (one square root each), dropping each from the model, until the model's zero
  // comes before the next opening; then check the remaining pairs against the new a.
  double at = 0;  // the last opening point passed
  for (;;) {
    const double a = Q > 0 ? std::max(-S / Q, at) : kInf;
    // still overlapping at a: a·(a·dd + 2b) + c ≤ 0 (false for every pair when a = ∞)
    auto overlapping_at_a = [a](const Piece& p) { return a * (a * p.dd + 2.0 * p.b) + p.c <= 0; };
    if (std::all_of(pieces, pieces + live, overlapping_at_a)) {
      if (a < kInf) return a > 0 ? a : kNone;  // a ≤ 0: S ≥ 0, d is no descent direction of the model
      return live == 0 && at > 0 ? at : kNone;
    }
    std::size_t kept = 0, opened = 0;
    for (std::size_t k = 0; k < live; ++k) {
      const Piece& p = pieces[k];
      if (overlapping_at_a(p)) {
        pieces[kept++] = p;
      } else {
        opening[opened] = p;
        opening[opened++].opens = (-p.b + std::sqrt(p.b * p.b - p.dd * p.c)) / p.dd;
      }
    }
    live = kept;
    std::sort(opening, opening + opened, [](const Piece& x, const Piece& y) { return x.opens < y.opens; });
    std::size_t k = 0;
    for (; k < opened; ++k) {
      const double zero = Q > 0 ? std::max(-S / Q, at) : kInf;
      if (zero <= opening[k].opens) break;  // the model's minimum comes first
      S -= opening[k].slope;
      Q -= opening[k].curvature;
      at = std::max(at, opening[k].opens);
    }
    // Rounding can put a pair's opening point at or past a although its quadratic is
    // positive there: then a is the minimum to the last bit.
    if (k == 0) return a;
    // Pairs of this round that did not open before the model's new zero stay in it.
    for (; k < opened; ++k) pieces[live++] = opening[k];
    if (live == 0) return at;  // every moving pair opens first: V is flat beyond
  }
}

double Potential::closest_approach(const Cell& cell, const Vec& x, double rho_max) const {
  double best2 = rho_max * rho_max;  // min of (r/σ)²
  for_each_contact(cell, x, [&](int, int, double, double, double r2, double s) {
    best2 = std::min(best2, r2 * (1.0 / (s * s)));
  }, rho_max);
  return std::sqrt(best2);
}

bool Potential::any_closer_than(const Cell& cell, const Vec& x, double rho) const {
  const double rho2 = rho * rho;
  bool found = false;
  for_each_contact(cell, x, [&](int, int, double, double, double r2, double s) {
    found = r2 * (1.0 / (s * s)) < rho2;
    return found;
  }, rho);
  return found;
}

int Potential::near_contacts(const Cell& cell, const Vec& x, double tolerance) const {
  int count = 0;
  for_each_contact(cell, x, [&](int, int, double, double, double, double) { ++count; }, 1.0 + tolerance);
  return count;
}


double Potential::hessian(const Cell& cell, const Vec& x, Vec& g, Mat& H, bool gauss_newton) const {
  g.setZero(2 * n());
  H.setZero(2 * n(), 2 * n());
  double* h = H.data();
  double* gd = g.data();
  const Eigen::Index ld = H.rows();
  double e = 0;
  for_each_contact(cell, x, [&](int i, int j, double vx, double vy, double r2, double s) {
    const double r = std::sqrt(r2);
    const double inv_r = 1.0 / r;
    const double inv_s = inv_sigma(i, j);
    const double delta = (s - r) * inv_s;
    e += law_.energy(delta);
    const double t_over_r = law_.dvdr_inv(delta, inv_s) * inv_r;
    const double c = law_.d2vdr2_inv(delta, inv_s);
    const double tangential = gauss_newton ? 0.0 : t_over_r;
    const double fx = t_over_r * vx, fy = t_over_r * vy;
    gd[2 * j] += fx;
    gd[2 * j + 1] += fy;
    gd[2 * i] -= fx;
    gd[2 * i + 1] -= fy;
    const double nx = vx * inv_r, ny = vy * inv_r;
    // K = c n nᵀ + (t/r)(I − n nᵀ)
    const double kxx = c * nx * nx + tangential * (1.0 - nx * nx);
    const double kxy = (c - tangential) * nx * ny;
    const double kyy = c * ny * ny + tangential * (1.0 - ny * ny);
    add_pair_block(h, ld, i, j, kxx, kxy, kyy);
  });
  return e;
}

std::vector<Contact> Potential::contacts(const Cell& cell, const Vec& x) const {
  std::vector<Contact> out;
  for_each_contact(cell, x, [&](int i, int j, double vx, double vy, double r2, double s) {
    Contact c;
    c.i = i;
    c.j = j;
    c.vx = vx;
    c.vy = vy;
    c.r = std::sqrt(r2);
    c.sigma = s;
    cell.image_offsets(x[2 * j] - x[2 * i], x[2 * j + 1] - x[2 * i + 1], vx, vy, c.m, c.n);
    out.push_back(c);
  });
  return out;
}

double Potential::typical_force(const Cell& cell, const Vec& x) const {
  double sum = 0;
  int count = 0;
  for_each_contact(cell, x, [&](int i, int j, double, double, double r2, double s) {
    const double inv_s = inv_sigma(i, j);
    sum += std::abs(law_.dvdr_inv((s - std::sqrt(r2)) * inv_s, inv_s));
    ++count;
  });
  return count ? sum / count : 0.0;
}

}  // namespace msfam::sim
