// Energy of two overlapping disks through the installed msfam::sim.
// σ = 1 and 1.4 (σ_12 = 1.2) at distance 1 in a cell of side 10:
// δ = (1.2 − 1)/1.2 = 1/6, V = δ²/2 = 1/72 (harmonic law, ε = 1).
#include <cmath>
#include <cstdio>

#include "sim/potential.hpp"

int main() {
  using namespace msfam::sim;
  const Potential pot(Disks::bidisperse(2));
  Cell cell;
  cell.L = 10.0;
  cell.gamma = 0.25;
  Vec x(4);
  x << 1.0, 1.0, 2.0, 1.0;
  const double v = pot.energy(cell, x);
  const double want = 1.0 / 72.0;
  std::printf("V = %.17g (expected %.17g)\n", v, want);
  return std::abs(v - want) < 1e-15 ? 0 : 1;
}
