#include "sim/stability.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace msfam::sim {

std::vector<int> Backbone::index() const {
  std::vector<int> idx(rattler.size(), -1);
  int k = 0;
  for (std::size_t i = 0; i < rattler.size(); ++i)
    if (!rattler[i]) idx[i] = k++;
  return idx;
}

Backbone find_backbone(const std::vector<Contact>& contacts, int n) {
  Backbone b;
  b.rattler.assign(static_cast<std::size_t>(n), 0);
  std::vector<int> z(static_cast<std::size_t>(n), 0);
  for (const auto& c : contacts) {
    ++z[static_cast<std::size_t>(c.i)];
    ++z[static_cast<std::size_t>(c.j)];
  }
  bool changed = true;
  while (changed) {  // remove particles with < 3 contacts until none is left
    changed = false;
    for (int i = 0; i < n; ++i) {
      auto ui = static_cast<std::size_t>(i);
      if (b.rattler[ui] || z[ui] >= 3) continue;
      b.rattler[ui] = 1;
      changed = true;
      for (const auto& c : contacts) {
        if (c.i == i && !b.rattler[static_cast<std::size_t>(c.j)]) --z[static_cast<std::size_t>(c.j)];
        if (c.j == i && !b.rattler[static_cast<std::size_t>(c.i)]) --z[static_cast<std::size_t>(c.i)];
      }
    }
  }
  for (const auto& c : contacts)
    if (!b.rattler[static_cast<std::size_t>(c.i)] && !b.rattler[static_cast<std::size_t>(c.j)])
      b.contacts.push_back(c);
  for (auto r : b.rattler) b.size += r ? 0 : 1;
  return b;
}

bool push_off_overlaps(const Disks& d, const Cell& cell, Vec& x, const std::vector<int>& which) {
  const int n = d.n();
  for (int it = 0; it < 2000; ++it) {
    double worst = 0;
    for (int i : which) {
      double gx = 0, gy = 0;
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        const double s = d.sigma(i, j);
        cell.for_each_image(x[2 * j] - x[2 * i], x[2 * j + 1] - x[2 * i + 1], s,
                            [&](double vx, double vy, double r2, int, int) {
                              const double r = std::max(std::sqrt(r2), 1e-12), ov = s - r;
                              worst = std::max(worst, ov);
                              gx += ov * vx / r;
                              gy += ov * vy / r;
                            });
      }
      x[2 * i] -= 0.5 * gx;
      x[2 * i + 1] -= 0.5 * gy;
    }
    if (worst < 1e-12) return true;
  }
  return false;
}

Mat dynamical_matrix(const Potential& pot, const Backbone& b) {
  const auto idx = b.index();
  Mat M = Mat::Zero(2 * b.size, 2 * b.size);
  for (const auto& c : b.contacts) {
    const double delta = c.delta();
    const double t_over_r = pot.law().dvdr(delta, c.sigma) / c.r;
    const double cc = pot.law().d2vdr2(delta, c.sigma);
    const double nx = c.vx / c.r, ny = c.vy / c.r;
    add_pair_block(M.data(), M.rows(), idx[static_cast<std::size_t>(c.i)], idx[static_cast<std::size_t>(c.j)],
                   cc * nx * nx + t_over_r * (1 - nx * nx), (cc - t_over_r) * nx * ny,
                   cc * ny * ny + t_over_r * (1 - ny * ny));
  }
  return M;
}

Mat stiffness_matrix(const Backbone& b) {
  const auto idx = b.index();
  Mat M = Mat::Zero(2 * b.size, 2 * b.size);
  for (const auto& c : b.contacts) {
    const double k = 1.0 / (c.sigma * c.sigma);
    const double nx = c.vx / c.r, ny = c.vy / c.r;
    add_pair_block(M.data(), M.rows(), idx[static_cast<std::size_t>(c.i)], idx[static_cast<std::size_t>(c.j)],
                   k * nx * nx, k * nx * ny, k * ny * ny);
  }
  return M;
}

StabilityReport check_stability(const Mat& dynamical, int backbone_size, double relative_threshold) {
  StabilityReport r;
  r.backbone_size = backbone_size;
  r.expected_modes = backbone_size > 0 ? 2 * (backbone_size - 1) : 0;
  if (backbone_size == 0) return r;
  Eigen::SelfAdjointEigenSolver<Mat> es(dynamical, Eigen::EigenvaluesOnly);
  r.eigenvalues = es.eigenvalues();
  r.lambda_max = r.eigenvalues.maxCoeff();
  const double cut = relative_threshold * r.lambda_max;
  double smallest = r.lambda_max;
  for (Eigen::Index k = 0; k < r.eigenvalues.size(); ++k)
    if (r.eigenvalues[k] > cut) {
      ++r.positive_modes;
      smallest = std::min(smallest, r.eigenvalues[k]);
    }
  r.smallest_positive_ratio = r.lambda_max > 0 ? smallest / r.lambda_max : 0;
  // MS: every non-translation mode positive, and no negative mode beyond rounding.
  const double most_negative = r.eigenvalues.minCoeff();
  r.mechanically_stable = r.lambda_max > 0 && r.positive_modes == r.expected_modes &&
                          most_negative > -cut;
  return r;
}

Vec softest_mode(const Potential& pot, const Cell& cell, const Vec& x) {
  Backbone b = find_backbone(pot.contacts(cell, x), pot.n());
  Mat M;
  if (b.size >= 2) {
    M = dynamical_matrix(pot, b);
  } else {
    // No backbone: a chain state (every disk has two contacts, docs/methods.md §10.9). Use the
    // Hessian of all disks, so the nudge bends the chain.
    Vec g;
    pot.hessian(cell, x, g, M);
    b.rattler.assign(static_cast<std::size_t>(pot.n()), 0);
    b.size = pot.n();
  }
  Eigen::SelfAdjointEigenSolver<Mat> es(M);
  const auto idx = b.index();
  const int nb = b.size;
  for (Eigen::Index k = 0; k < es.eigenvalues().size(); ++k) {
    Vec v = es.eigenvectors().col(k);
    double mx = 0, my = 0;
    for (int p = 0; p < nb; ++p) {
      mx += v[2 * p];
      my += v[2 * p + 1];
    }
    mx /= nb;
    my /= nb;
    for (int p = 0; p < nb; ++p) {
      v[2 * p] -= mx;
      v[2 * p + 1] -= my;
    }
    if (v.norm() < 0.5) continue;  // (mostly) a translation
    Vec full = Vec::Zero(2 * pot.n());
    double largest = 0;
    for (int i = 0; i < pot.n(); ++i) {
      const int p = idx[static_cast<std::size_t>(i)];
      if (p < 0) continue;
      full[2 * i] = v[2 * p];
      full[2 * i + 1] = v[2 * p + 1];
      largest = std::max(largest, std::hypot(v[2 * p], v[2 * p + 1]));
    }
    if (largest > 0) return full / largest;
  }
  return {};
}

}  // namespace msfam::sim
