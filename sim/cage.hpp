#pragma once
// Where a rattler sits while its cage is followed in strain (docs/methods.md §5.1,
// "rattlers on a branch").
//
// A rattler carries no force at zero pressure, so any point of its cage is a state of
// the same packing; which one the continuation keeps matters only where the cage closes
// and where a jump is re-jammed from the configuration. To make both a function of the
// backbone and the strain alone — not of the step sizes or probes that led there — a
// rattler is kept at its cage centre: the local maximum of its clearance
//
//   c_i(p) = min over every image w of every other disk of ( |p − x_w| − σ_iw )   (σ_s units)
//
// reached by ascent from where it was. Generically three walls touch the largest circle
// of the cage there (an Apollonius point). The clearance at the centre is continuous in γ
// and reaches zero where the cage closes on the rattler: the branch's cage margin.
//
// Ascent: sequential linear programming with a trust region. At p the clearance is
// linearised wall by wall, c(p + d) ≈ min_w (g_w + û_w·d), and the linear max–min over
// the box |d|∞ ≤ Δ is solved exactly by enumerating its vertices (three walls level, two
// walls on an edge of the box, or a corner). At a centre with three active walls this is
// Newton's method on the active set, so it converges quadratically to rounding.
// Rattlers next to each other are centred in turn (Gauss–Seidel sweeps, each holding the
// others where they are) until none moves by more than 1e-13.
#include <vector>

#include "sim/cell.hpp"
#include "sim/disks.hpp"

namespace msfam::sim {

/// Move disk i of x to the centre of its cage (every other disk fixed, all images) and
/// return its clearance there (σ_s; negative if the cage is smaller than the disk).
double centre_in_cage(const Disks& d, const Cell& cell, Vec& x, int i);

/// Centre every disk of `rattlers` in its cage (Gauss–Seidel sweeps, at most 50); return
/// the smallest clearance (+∞ without rattlers).
double centre_rattlers(const Disks& d, const Cell& cell, Vec& x, const std::vector<int>& rattlers);

}  // namespace msfam::sim
