#include "sim/cage.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace msfam::sim {

namespace {

/// One wall of a cage seen from the rattler at p: g = |p − x_w| − σ (its clearance) and
/// û, the unit vector from the wall to p (the gradient of g in p).
struct Wall {
  double g, ux, uy;
};

/// Walls within 1.5 σ_s of contact: a cage is a few disks across, so the walls that can
/// become active within the largest step of the ascent (0.2 σ_s) are among them.
constexpr double kWallReach = 1.5;

/// Walls within kWallReach of contact of disk i at p = (px, py): every image of every
/// other disk.
void walls_of(const Disks& d, const Cell& cell, const Vec& x, int i, double px, double py, std::vector<Wall>& out) {
  out.clear();
  for (int j = 0; j < d.n(); ++j) {
    if (j == i) continue;
    const double s = d.sigma(i, j);
    cell.for_each_image(x[2 * j] - px, x[2 * j + 1] - py, s + kWallReach, [&](double vx, double vy, double r2, int, int) {
      const double r = std::sqrt(r2);
      out.push_back({r - s, -vx / r, -vy / r});
    });
  }
}

double lowest(const std::vector<Wall>& w) {
  double t = std::numeric_limits<double>::infinity();
  for (const Wall& a : w) t = std::min(t, a.g);
  return t;
}

/// The linearised clearance min_w (g_w + û_w·d) at d.
double linear_clearance(const std::vector<Wall>& w, double dx, double dy) {
  double t = std::numeric_limits<double>::infinity();
  for (const Wall& a : w) t = std::min(t, a.g + a.ux * dx + a.uy * dy);
  return t;
}

/// The maximum of the linearised clearance over the box |d|∞ ≤ delta: the best vertex of
/// the arrangement (three walls level, two walls level on an edge of the box, a corner).
/// Ties go to the shorter step, so the result does not depend on the walls' order.
std::array<double, 2> best_step(const std::vector<Wall>& w, double delta) {
  std::array<double, 2> best{0, 0};
  double best_t = linear_clearance(w, 0, 0);
  auto consider = [&](double dx, double dy) {
    if (!(std::abs(dx) <= delta * (1 + 1e-12) && std::abs(dy) <= delta * (1 + 1e-12))) return;
    const double t = linear_clearance(w, dx, dy);
    if (t > best_t || (t == best_t && std::hypot(dx, dy) < std::hypot(best[0], best[1]))) {
      best_t = t;
      best = {dx, dy};
    }
  };
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0}) consider(sx * delta, sy * delta);
  const std::size_t m = w.size();
  for (std::size_t a = 0; a < m; ++a)
    for (std::size_t b = a + 1; b < m; ++b) {
      // level line of walls a and b: e·d = r
      const double ex = w[a].ux - w[b].ux, ey = w[a].uy - w[b].uy, r = w[b].g - w[a].g;
      for (double s : {-delta, delta}) {
        if (std::abs(ey) > 1e-300) consider(s, (r - ex * s) / ey);
        if (std::abs(ex) > 1e-300) consider((r - ey * s) / ex, s);
      }
      for (std::size_t c = b + 1; c < m; ++c) {
        const double fx = w[a].ux - w[c].ux, fy = w[a].uy - w[c].uy, q = w[c].g - w[a].g;
        const double det = ex * fy - ey * fx;
        if (std::abs(det) < 1e-14) continue;
        consider((r * fy - ey * q) / det, (ex * q - fx * r) / det);
      }
    }
  return best;
}

/// Clearance of disk i at its place in x against every other disk.
double clearance_of(const Disks& d, const Cell& cell, const Vec& x, int i, std::vector<Wall>& w) {
  walls_of(d, cell, x, i, x[2 * i], x[2 * i + 1], w);
  return lowest(w);
}

}  // namespace

double centre_in_cage(const Disks& d, const Cell& cell, Vec& x, int i) {
  constexpr double max_delta = 0.2;  // largest step of the ascent (σ_s), see kWallReach
  std::vector<Wall> all, near;
  double px = x[2 * i], py = x[2 * i + 1];
  double delta = 0.05;
  walls_of(d, cell, x, i, px, py, all);
  double t = lowest(all);
  for (int it = 0; it < 200 && delta > 1e-15; ++it) {
    // only walls that can be the lowest somewhere in the box take part in the LP
    near.clear();
    for (const Wall& a : all)
      if (a.g <= t + 3 * delta) near.push_back(a);
    const auto [dx, dy] = best_step(near, delta);
    const double predicted = linear_clearance(near, dx, dy) - t;
    if (!(predicted > 1e-16) || std::max(std::abs(dx), std::abs(dy)) < 1e-15) break;
    std::vector<Wall> trial;
    walls_of(d, cell, x, i, px + dx, py + dy, trial);
    const double t_new = lowest(trial);
    const double ratio = (t_new - t) / predicted;
    if (ratio > 0.1) {
      px += dx;
      py += dy;
      t = t_new;
      all.swap(trial);
      if (ratio > 0.75) delta = std::min(max_delta, 2 * delta);
    } else {
      delta = 0.25 * std::max(std::abs(dx), std::abs(dy));
    }
  }
  x[2 * i] = px;
  x[2 * i + 1] = py;
  return t;
}

double centre_rattlers(const Disks& d, const Cell& cell, Vec& x, const std::vector<int>& rattlers) {
  for (int sweep = 0; sweep < 50; ++sweep) {
    double moved = 0;
    for (int i : rattlers) {
      const double ox = x[2 * i], oy = x[2 * i + 1];
      centre_in_cage(d, cell, x, i);
      moved = std::max(moved, std::hypot(x[2 * i] - ox, x[2 * i + 1] - oy));
    }
    if (moved <= 1e-13 || rattlers.size() == 1) break;
  }
  double t = std::numeric_limits<double>::infinity();
  std::vector<Wall> w;
  for (int i : rattlers) t = std::min(t, clearance_of(d, cell, x, i, w));
  return t;
}

}  // namespace msfam::sim
