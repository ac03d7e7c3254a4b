#include "sim/potential.hpp"

#include <cmath>

namespace msfam::sim {

double Potential::energy(const Cell& cell, const Vec& x) const {
  double e = 0;
  for_each_contact(cell, x, [&](int, int, double, double, double r2, double s) {
    e += law_.energy(1.0 - std::sqrt(r2) / s);
  });
  return e;
}

double Potential::energy_gradient(const Cell& cell, const Vec& x, Vec& g) const {
  g.setZero(2 * n());
  double e = 0;
  for_each_contact(cell, x, [&](int i, int j, double vx, double vy, double r2, double s) {
    const double r = std::sqrt(r2);
    const double delta = 1.0 - r / s;
    e += law_.energy(delta);
    const double t_over_r = law_.dvdr(delta, s) / r;  // ∂V/∂v = t v/r
    const double fx = t_over_r * vx, fy = t_over_r * vy;
    g[2 * j] += fx;
    g[2 * j + 1] += fy;
    g[2 * i] -= fx;
    g[2 * i + 1] -= fy;
  });
  return e;
}

namespace {
inline void add_block(Mat& H, int i, int j, double kxx, double kxy, double kyy) {
  H(2 * i, 2 * i) += kxx;
  H(2 * i, 2 * i + 1) += kxy;
  H(2 * i + 1, 2 * i) += kxy;
  H(2 * i + 1, 2 * i + 1) += kyy;
  H(2 * j, 2 * j) += kxx;
  H(2 * j, 2 * j + 1) += kxy;
  H(2 * j + 1, 2 * j) += kxy;
  H(2 * j + 1, 2 * j + 1) += kyy;
  H(2 * i, 2 * j) -= kxx;
  H(2 * i, 2 * j + 1) -= kxy;
  H(2 * i + 1, 2 * j) -= kxy;
  H(2 * i + 1, 2 * j + 1) -= kyy;
  H(2 * j, 2 * i) -= kxx;
  H(2 * j, 2 * i + 1) -= kxy;
  H(2 * j + 1, 2 * i) -= kxy;
  H(2 * j + 1, 2 * i + 1) -= kyy;
}
}  // namespace

double Potential::hessian(const Cell& cell, const Vec& x, Vec& g, Mat& H) const {
  g.setZero(2 * n());
  H.setZero(2 * n(), 2 * n());
  double e = 0;
  for_each_contact(cell, x, [&](int i, int j, double vx, double vy, double r2, double s) {
    const double r = std::sqrt(r2);
    const double delta = 1.0 - r / s;
    e += law_.energy(delta);
    const double t_over_r = law_.dvdr(delta, s) / r;
    const double c = law_.d2vdr2(delta, s);
    const double fx = t_over_r * vx, fy = t_over_r * vy;
    g[2 * j] += fx;
    g[2 * j + 1] += fy;
    g[2 * i] -= fx;
    g[2 * i + 1] -= fy;
    const double nx = vx / r, ny = vy / r;
    // K = c n nᵀ + (t/r)(I − n nᵀ)
    const double kxx = c * nx * nx + t_over_r * (1.0 - nx * nx);
    const double kxy = (c - t_over_r) * nx * ny;
    const double kyy = c * ny * ny + t_over_r * (1.0 - ny * ny);
    add_block(H, i, j, kxx, kxy, kyy);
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
