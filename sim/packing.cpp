#include "sim/packing.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "sim/rng.hpp"

namespace msfam::sim {

void wrap_positions(const Cell& cell, Vec& x) {
  // The cell of strain f = γ − trunc(γ) is the same lattice (a2(γ) = a2(f) + trunc(γ)·a1);
  // wrapped into the cell of γ itself, x would reach (1 + |γ|)·L and its rounding ulp(γL)
  // would exceed the overlaps' precision at large strain.
  const double f = cell.gamma - std::trunc(cell.gamma);
  for (Eigen::Index i = 0; i + 1 < x.size(); i += 2) {
    double v = x[i + 1] / cell.L;
    const double fv = std::floor(v);
    v -= fv;
    double u = x[i] / cell.L - f * (x[i + 1] / cell.L);
    u -= std::floor(u);
    // y wrapped by −fv·L shifts x by −fv·fL (Lees–Edwards); u is invariant under it.
    x[i + 1] = v * cell.L;
    x[i] = (u + f * v) * cell.L;
  }
}

Packing analyze(const Potential& pot, const JamResult& jr, const AnalysisOptions& opt) {
  Packing p;
  p.diameter = pot.disks().diameter;
  p.minimizations = jr.minimizations;
  p.evaluations = jr.evaluations;
  p.hessian_evaluations = jr.hessian_evaluations;
  if (!jr.success) {
    p.failure = jr.failure;
    return p;
  }
  p.cell = jr.cell;
  p.x = jr.x;
  wrap_positions(p.cell, p.x);
  p.phi_protocol = jr.phi;
  // V/N of the stored (wrapped) positions, not the protocol's value before wrapping: at
  // overlaps δ ~ 1e-8 the ~1e-16 rounding of a wrap moves V by ~1e-8 relative, and the
  // catalog's energy_per_particle is documented as V/N of its `positions`.
  p.energy_per_particle = pot.energy(p.cell, p.x) / pot.n();
  const Backbone b = find_backbone(pot.contacts(p.cell, p.x), pot.n());
  p.rattler = b.rattler;
  p.contacts = b.contacts;
  p.backbone_size = b.size;
  p.stability = check_stability(dynamical_matrix(pot, b), b.size, opt.ms_threshold);
  if (!p.stability.mechanically_stable) {
    p.failure = "not mechanically stable";
    return p;
  }
  const JammingPoint jp = solve_jamming_point(pot.disks(), p.cell, p.x, b);
  if (!jp.converged) {
    p.failure = "jamming point: " + jp.failure;
    return p;
  }
  if (opt.reject_unjammed) {
    const int isostatic = 2 * b.size - 1;
    const auto contacts = static_cast<int>(b.contacts.size());
    if (contacts < isostatic) {
      p.failure = "hypostatic: " + std::to_string(contacts) + " contacts on " + std::to_string(b.size) +
                  " backbone disks, fewer than 2N' - 1 = " + std::to_string(isostatic);
      return p;
    }
    if (!(jp.balance_residual <= opt.balance_tolerance) || (contacts == isostatic && !jp.forces_positive)) {
      p.failure = "the backbone does not carry the load at its jamming point";
      return p;
    }
  }
  p.phi_j = jp.phi_j;
  p.jam_cell = jp.cell;
  p.x_jam = jp.x;
  wrap_positions(p.jam_cell, p.x_jam);
  p.forces = jp.forces;
  p.jam_residual = jp.max_residual;
  Backbone at_jamming = b;
  at_jamming.contacts = jp.contacts;
  Eigen::SelfAdjointEigenSolver<Mat> es(stiffness_matrix(at_jamming),
                                        Eigen::EigenvaluesOnly);
  p.fingerprint = es.eigenvalues();
  p.mechanically_stable = true;
  return p;
}

Packing run_trial(const Potential& pot, double gamma, const ProtocolOptions& protocol,
                  std::uint64_t seed, std::int64_t trial, const AnalysisOptions& opt) {
  Stream rng(seed, static_cast<std::uint64_t>(trial));
  const Cell start{pot.disks().side_for_phi(protocol.phi_start), gamma};
  Vec x = random_positions(pot.n(), start, rng);
  Packing p = analyze(pot, jam(pot, gamma, std::move(x), protocol), opt);
  if (p.mechanically_stable || p.x.size() == 0 || protocol.trial_recoveries == 0) return p;
  // docs/methods.md §10.9: the protocol stopped in the window at a state that is not MS. Nudge it
  // along its softest mode, ±nudge, ±2 nudge, ±4 nudge …, and re-jam from there.
  const Vec mode = softest_mode(pot, p.cell, p.x);
  if (mode.size() == 0) return p;
  int minimizations = p.minimizations;
  std::int64_t evaluations = p.evaluations, hessians = p.hessian_evaluations;
  // The result carries the cost of the first stop and of every attempt.
  auto charged = [&](Packing r, int recoveries) {
    r.recoveries = recoveries;
    r.minimizations = minimizations;
    r.evaluations = evaluations;
    r.hessian_evaluations = hessians;
    return r;
  };
  for (int attempt = 0; attempt < protocol.trial_recoveries; ++attempt) {
    const double amp = protocol.trial_nudge * std::ldexp(1.0, attempt / 2) * (attempt % 2 == 0 ? 1.0 : -1.0);
    Packing q = analyze(pot, jam_from(pot, p.cell, p.x + amp * mode, protocol), opt);
    minimizations += q.minimizations;
    evaluations += q.evaluations;
    hessians += q.hessian_evaluations;
    if (q.mechanically_stable) return charged(std::move(q), attempt + 1);
  }
  return charged(std::move(p), protocol.trial_recoveries);  // none reached MS: the first stop stays
}

}  // namespace msfam::sim
