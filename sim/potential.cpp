#include "sim/potential.hpp"

#include <algorithm>
#include <cmath>

namespace msfam::sim {

double Potential::energy(const Cell& cell, const Vec& x) const {
  double e = 0;
  for_each_contact(cell, x, [&](int, int, double, double, double r2, double s) {
    e += law_.energy(1.0 - std::sqrt(r2) / s);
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
    const double delta = 1.0 - r / s;
    e += law_.energy(delta);
    const double t = law_.dvdr(delta, s);
    const double t_over_r = t / r;  // ∂V/∂v = t v/r
    const double fx = t_over_r * vx, fy = t_over_r * vy;
    gd[2 * j] += fx;
    gd[2 * j + 1] += fy;
    gd[2 * i] -= fx;
    gd[2 * i + 1] -= fy;
    record(i, j, vx, vy, r, delta, s, t);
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
                              [&](int i, int j, double vx, double vy, double r, double delta, double s, double t) {
                                const double inv_r = 1.0 / r;
                                terms.push_back({i, j, vx * inv_r, vy * inv_r, law_.d2vdr2(delta, s), t / r});
                              });
}

double Potential::energy_gradient_rows(const Cell& cell, const Vec& x, Vec& g,
                                       std::vector<GaussNewtonRow>& rows) const {
  rows.clear();
  return energy_gradient_with(cell, x, g,
                              [&](int i, int j, double vx, double vy, double r, double delta, double s, double t) {
                                // a = sqrt(c) n̂, b = t / sqrt(c) (GaussNewtonRow)
                                const double root_c = std::sqrt(law_.d2vdr2(delta, s));
                                const double a_over_v = root_c / r;
                                rows.push_back({i, j, vx * a_over_v, vy * a_over_v, t / root_c, t});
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

double Potential::closest_approach(const Cell& cell, const Vec& x, double rho_max) const {
  const int N = n();
  const Cell::ImageLoop images = cell.image_loop(largest_ * rho_max);
  const double* px = x.data();
  const double* diam = disks_.diameter.data();
  double best2 = rho_max * rho_max;  // min of (r/σ)²
  for (int i = 0; i < N; ++i) {
    const double xi = px[2 * i], yi = px[2 * i + 1], si = diam[i];
    for (int j = i + 1; j < N; ++j) {
      const double s = 0.5 * (si + diam[j]);
      const double inv_s2 = 1.0 / (s * s);
      images.visit(px[2 * j] - xi, px[2 * j + 1] - yi, s * rho_max,
                   [&](double, double, double r2, int, int) { best2 = std::min(best2, r2 * inv_s2); });
    }
  }
  return std::sqrt(best2);
}

int Potential::near_contacts(const Cell& cell, const Vec& x, double tolerance) const {
  const double grow = 1.0 + tolerance;
  const Cell::ImageLoop images = cell.image_loop(largest_ * grow);
  const double* px = x.data();
  const double* diam = disks_.diameter.data();
  int count = 0;
  for (int i = 0; i < n(); ++i) {
    const double xi = px[2 * i], yi = px[2 * i + 1], si = diam[i];
    for (int j = i + 1; j < n(); ++j) {
      images.visit(px[2 * j] - xi, px[2 * j + 1] - yi, 0.5 * (si + diam[j]) * grow,
                   [&](double, double, double, int, int) { ++count; });
    }
  }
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
    const double delta = 1.0 - r / s;
    e += law_.energy(delta);
    const double t_over_r = law_.dvdr(delta, s) / r;
    const double c = law_.d2vdr2(delta, s);
    const double tangential = gauss_newton ? 0.0 : t_over_r;
    const double fx = t_over_r * vx, fy = t_over_r * vy;
    gd[2 * j] += fx;
    gd[2 * j + 1] += fy;
    gd[2 * i] -= fx;
    gd[2 * i + 1] -= fy;
    const double nx = vx / r, ny = vy / r;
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
  for_each_contact(cell, x, [&](int, int, double, double, double r2, double s) {
    sum += std::abs(law_.dvdr(1.0 - std::sqrt(r2) / s, s));
    ++count;
  });
  return count ? sum / count : 0.0;
}

}  // namespace msfam::sim
