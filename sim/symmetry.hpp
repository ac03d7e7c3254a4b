#pragma once
// Which packings are the same state, and their polarizations (docs/methods.md §4).
//
// Two packings are the same *state* iff one maps onto the other by the symmetries of
// simple shear: a translation, a relabeling of same-size disks, and the rotation by π
// (−I), which behaves identically under shear (docs/methods.md §4, §10.11). We compare backbone
// positions at the exact (Newton-solved) jamming point, so the comparison is free of
// protocol noise; rattlers are left out (their place in the cage is not a property of
// the mechanically stable state, and the eigenvalue fingerprint ignores them too).
//
// Polarizations: the 8 roto-inversions of the square (entries 0, ±1) that map the
// cell's lattice onto itself turn a packing into packings with the same eigenvalues.
// At integer strain all 8 do (up to 4 states modulo −I); at half-integer strain I, −I,
// and the two mirrors (up to 2); at other strains only ±I (1).
#include <vector>

#include <Eigen/Core>

#include "sim/packing.hpp"

namespace msfam::sim {

using Mat2 = Eigen::Matrix2d;
using Vec2 = Eigen::Vector2d;

/// The 8 roto-inversions of the square; the first is the identity, the second −I.
std::vector<Mat2> square_symmetries();
/// Those of them that map the cell's lattice onto itself.
std::vector<Mat2> lattice_symmetries(const Cell& cell);

/// The backbone of a packing at its jamming point, in a form made for comparisons.
struct StateGeometry {
  Cell cell;
  std::vector<Vec2> position;
  std::vector<double> diameter;
};

StateGeometry state_geometry(const Packing& p);
StateGeometry transformed(const StateGeometry& g, const Mat2& R);

/// True iff b = ±a up to translation and relabeling of same-size disks, each disk
/// matched within `tolerance` (σ_s units, minimum image in b's cell).
bool same_state(const StateGeometry& a, const StateGeometry& b, double tolerance = 1e-7);

/// How many distinct states the lattice symmetries make of this one (1 … 4).
int count_polarizations(const StateGeometry& g, double tolerance = 1e-7);

}  // namespace msfam::sim
