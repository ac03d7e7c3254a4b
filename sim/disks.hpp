#pragma once
// The particles: N disks with their diameters (small diameter σ_s = 1) and the
// packing fraction of a cell, φ = Σ_i π σ_i² / (4 L²) (docs/methods.md §1).
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace msfam::sim {

using Vec = Eigen::VectorXd;  ///< 2N coordinates (x0, y0, x1, y1, …)
using Mat = Eigen::MatrixXd;

struct Disks {
  std::vector<double> diameter;

  /// N/2 small (σ = 1) then N/2 large (σ = size_ratio) disks. N must be even and ≥ 2.
  static Disks bidisperse(int n, double size_ratio = 1.4) {
    if (n < 2 || n % 2 != 0)
      throw std::invalid_argument("N must be even and at least 2, got " + std::to_string(n));
    Disks d;
    d.diameter.assign(static_cast<std::size_t>(n), 1.0);
    for (int i = n / 2; i < n; ++i) d.diameter[static_cast<std::size_t>(i)] = size_ratio;
    return d;
  }

  [[nodiscard]] int n() const { return static_cast<int>(diameter.size()); }
  [[nodiscard]] double sigma(int i) const { return diameter[static_cast<std::size_t>(i)]; }
  /// Contact distance σ_ij = (σ_i + σ_j)/2.
  [[nodiscard]] double sigma(int i, int j) const { return 0.5 * (sigma(i) + sigma(j)); }
  [[nodiscard]] double largest() const {
    double m = 0;
    for (double s : diameter) m = std::max(m, s);
    return m;
  }
  /// Σ π σ_i² / 4: the disks' total area.
  [[nodiscard]] double area() const {
    double a = 0;
    for (double s : diameter) a += s * s;
    return a * 0.78539816339744830962;  // π/4
  }
  [[nodiscard]] double phi(double L) const { return area() / (L * L); }
  [[nodiscard]] double side_for_phi(double phi) const { return std::sqrt(area() / phi); }
  /// Two disks are interchangeable (same species) iff their diameters are equal.
  [[nodiscard]] bool same_species(int i, int j) const { return sigma(i) == sigma(j); }
};

}  // namespace msfam::sim
