#pragma once
// The Objective of a packing: the potential's energy in one cell, as a function of the
// 2N coordinates (the cell is held fixed while minimizing).
#include "sim/minimize.hpp"
#include "sim/potential.hpp"

namespace msfam::sim {

class PackingObjective final : public Objective {
 public:
  PackingObjective(const Potential& pot, const Cell& cell) : pot_(pot), cell_(cell) {}
  [[nodiscard]] int dimension() const override { return 2 * pot_.n(); }
  [[nodiscard]] int particles() const override { return pot_.n(); }
  double value_gradient(const Vec& x, Vec& g) override {
    terms_valid_ = true;
    return pot_.energy_gradient(cell_, x, g, terms_);
  }
  double value_gradient_hessian(const Vec& x, Vec& g, Mat& H, bool gauss_newton) override {
    terms_valid_ = false;
    return pot_.hessian(cell_, x, g, H, gauss_newton);
  }
  [[nodiscard]] bool has_gauss_newton_rows() const override { return true; }
  double value_gradient_rows(const Vec& x, Vec& g, std::vector<GaussNewtonRow>& rows) override {
    terms_valid_ = false;
    return pot_.energy_gradient_rows(cell_, x, g, rows);
  }
  /// From the pair terms recorded by the last value_gradient(): a loop over contacts.
  double curvature_at_last(const Vec& d) override {
    return terms_valid_ ? curvature(terms_, d) : std::numeric_limits<double>::quiet_NaN();
  }
  double line_minimum_at_last(const Vec& d) override {
    return terms_valid_ ? line_minimum(terms_, d) : std::numeric_limits<double>::quiet_NaN();
  }
  double force_scale(const Vec& x) override { return pot_.typical_force(cell_, x); }
  void set_cell(const Cell& c) {
    cell_ = c;
    terms_valid_ = false;
  }
  [[nodiscard]] const Cell& cell() const { return cell_; }

 private:
  const Potential& pot_;
  Cell cell_;
  std::vector<PairTerm> terms_;  ///< overlapping pair images at the last value_gradient()
  bool terms_valid_ = false;
};

}  // namespace msfam::sim
