#include "sim/symmetry.hpp"

#include <cmath>
#include <limits>

#include <Eigen/LU>

namespace msfam::sim {

std::vector<Mat2> square_symmetries() {
  std::vector<Mat2> out;
  const Mat2 I = Mat2::Identity();
  Mat2 R90;
  R90 << 0, -1, 1, 0;
  Mat2 Mx;  // x → −x
  Mx << -1, 0, 0, 1;
  out.push_back(I);
  out.push_back(-I);
  out.push_back(R90);
  out.push_back(-R90);
  out.push_back(Mx);
  out.push_back(-Mx);
  out.push_back(Mx * R90);
  out.push_back(-Mx * R90);
  return out;
}

std::vector<Mat2> lattice_symmetries(const Cell& cell) {
  // R keeps the lattice iff R·a_k = integer combinations of a1, a2 for k = 1, 2.
  Mat2 A;
  A << cell.L, cell.gamma * cell.L, 0, cell.L;  // columns a1, a2
  const Mat2 A_inv = A.inverse();
  std::vector<Mat2> out;
  for (const Mat2& R : square_symmetries()) {
    const Mat2 C = A_inv * R * A;
    const bool integer = ((C.array() - C.array().round()).abs() < 1e-9).all();
    if (integer) out.push_back(R);
  }
  return out;
}

StateGeometry state_geometry(const Packing& p) {
  StateGeometry g;
  g.cell = p.jam_cell;
  const int n = static_cast<int>(p.rattler.size());
  for (int i = 0; i < n; ++i) {
    if (p.rattler[static_cast<std::size_t>(i)]) continue;
    g.position.emplace_back(p.x_jam[2 * i], p.x_jam[2 * i + 1]);
    g.diameter.push_back(p.diameter[static_cast<std::size_t>(i)]);
  }
  return g;
}

StateGeometry transformed(const StateGeometry& g, const Mat2& R) {
  StateGeometry t = g;
  for (auto& p : t.position) p = R * p;
  return t;
}

bool same_state(const StateGeometry& a, const StateGeometry& b, double tolerance) {
  const std::size_t n = a.position.size();
  if (n != b.position.size() || n == 0) return false;
  const Cell::ImageLoop images = b.cell.image_loop(b.cell.L);
  const double tol2 = tolerance * tolerance;
  auto distance2 = [&](const Vec2& p, const Vec2& q) {
    double dx = p.x() - q.x(), dy = p.y() - q.y();
    double best = std::numeric_limits<double>::infinity();
    images.visit(dx, dy, 0.5 * b.cell.L, [&](double vx, double vy, double r2, int, int) {
      (void)vx;
      (void)vy;
      best = std::min(best, r2);
    });
    return best;
  };
  std::vector<char> used(n);
  for (const double sign : {1.0, -1.0}) {
    for (std::size_t k = 0; k < n; ++k) {
      if (a.diameter[k] != b.diameter[0]) continue;
      const Vec2 shift = b.position[0] - sign * a.position[k];
      std::fill(used.begin(), used.end(), 0);
      bool all = true;
      for (std::size_t i = 0; i < n && all; ++i) {
        const Vec2 y = sign * a.position[i] + shift;
        bool found = false;
        for (std::size_t j = 0; j < n; ++j) {
          if (used[j] || b.diameter[j] != a.diameter[i]) continue;
          if (distance2(y, b.position[j]) < tol2) {
            used[j] = 1;
            found = true;
            break;
          }
        }
        all = found;
      }
      if (all) return true;
    }
  }
  return false;
}

int count_polarizations(const StateGeometry& g, double tolerance) {
  std::vector<StateGeometry> distinct;
  for (const Mat2& R : lattice_symmetries(g.cell)) {
    StateGeometry t = transformed(g, R);
    bool seen = false;
    for (const auto& d : distinct) seen = seen || same_state(d, t, tolerance);
    if (!seen) distinct.push_back(std::move(t));
  }
  return static_cast<int>(distinct.size());
}

}  // namespace msfam::sim
