#include "sim/audit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/core.h>

namespace msfam::sim {

std::string StateAudit::reason() const {
  if (hypostatic)
    return fmt::format("hypostatic: {} contacts on {} backbone disks, fewer than 2N' - 1 = {}", contacts, backbone_size,
                       isostatic);
  if (unbalanced)
    return fmt::format("the backbone does not carry the load at its jamming point (force-balance residual {:.3g}, smallest force {:.3g})",
                       balance_residual, min_force);
  return {};
}

StateAudit audit_state(const Potential& pot, const Packing& p, const AuditOptions& opt) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  StateAudit a;
  a.backbone_size = p.backbone_size;
  a.contacts = static_cast<int>(p.contacts.size());
  a.isostatic = p.backbone_size > 0 ? 2 * p.backbone_size - 1 : 0;
  a.excess = a.contacts - a.isostatic;
  a.hypostatic = a.excess < 0;
  const int n = pot.n();
  // Forces and their balance at the jamming point, recomputed from the network.
  Backbone b;
  b.rattler = p.rattler;
  b.contacts = p.contacts;
  b.size = p.backbone_size;
  const std::vector<double> f = network_forces(pot.disks(), p.jam_cell, p.x_jam, b, &a.balance_residual);
  double mean = 0, smallest = inf;
  for (double fc : f) {
    mean += std::abs(fc);
    smallest = std::min(smallest, fc);
  }
  mean = f.empty() ? 0 : mean / static_cast<double>(f.size());
  a.min_force = f.empty() || mean == 0 ? 0 : smallest / mean;
  // Isostatic forces are unique and must all be positive; a hyperstatic network's
  // minimum-norm forces are one of a family (docs/methods.md §10.4) and may have negative
  // components although a positive member exists, so only their balance is checked.
  a.unbalanced = f.empty() || !(a.balance_residual <= opt.balance_tolerance) || (a.excess == 0 && !(smallest > 0));
  a.near_force = !a.unbalanced && a.excess == 0 && a.min_force < opt.force_near;
  // Smallest gap of the pair images that are not contacts, at the jamming point. x_jam is
  // wrapped on its own, so a contact is recognised by its pair and its image vector (the
  // one at the stop, within 1e-3 σ_s), not by the offsets.
  a.min_gap = inf;
  const Cell& jc = p.jam_cell;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double s = pot.disks().sigma(i, j);
      jc.for_each_image(p.x_jam[2 * j] - p.x_jam[2 * i], p.x_jam[2 * j + 1] - p.x_jam[2 * i + 1], 1.5 * s,
                        [&](double vx, double vy, double r2, int, int) {
                          for (const Contact& c : p.contacts)
                            if (c.i == i && c.j == j && std::hypot(vx - c.vx, vy - c.vy) < 1e-3) return;
                          a.min_gap = std::min(a.min_gap, (std::sqrt(r2) - s) / s);
                        });
    }
  a.near_gap = a.min_gap < opt.gap_near;
  // Load on rattlers at the protocol's stop.
  double backbone_overlap = 0, rattler_overlap = 0;
  for (const Contact& c : pot.contacts(p.cell, p.x)) {
    const bool rattling = p.rattler[static_cast<std::size_t>(c.i)] || p.rattler[static_cast<std::size_t>(c.j)];
    (rattling ? rattler_overlap : backbone_overlap) = std::max(rattling ? rattler_overlap : backbone_overlap, c.delta());
  }
  a.rattler_load = backbone_overlap > 0 ? rattler_overlap / backbone_overlap : (rattler_overlap > 0 ? inf : 0);
  a.loaded_rattler = a.rattler_load > opt.rattler_load_near;
  // MS margin of the jamming-point stiffness (the fingerprint, ascending, translations first).
  const auto& fp = p.fingerprint;
  a.ms_margin = fp.size() > 2 && fp.maxCoeff() > 0 ? fp[2] / fp.maxCoeff() : 0;
  a.near_ms = a.ms_margin < opt.margin_factor * opt.ms_threshold;
  return a;
}

void AuditSummary::add(const StateAudit& a) {
  if (states == 0) {
    min_gap = min_force = min_ms_margin = std::numeric_limits<double>::infinity();
    max_rattler_load = max_balance_residual = 0;
  }
  ++states;
  isostatic += a.excess == 0 ? 1 : 0;
  hyperstatic += a.excess > 0 ? 1 : 0;
  hypostatic += a.hypostatic ? 1 : 0;
  unbalanced += a.unbalanced ? 1 : 0;
  near_gap += a.near_gap ? 1 : 0;
  near_force += a.near_force ? 1 : 0;
  near_ms += a.near_ms ? 1 : 0;
  loaded_rattler += a.loaded_rattler ? 1 : 0;
  near += a.near() ? 1 : 0;
  min_gap = std::min(min_gap, a.min_gap);
  min_force = std::min(min_force, a.min_force);
  min_ms_margin = std::min(min_ms_margin, a.ms_margin);
  max_rattler_load = std::max(max_rattler_load, a.rattler_load);
  max_balance_residual = std::max(max_balance_residual, a.balance_residual);
}

}  // namespace msfam::sim
