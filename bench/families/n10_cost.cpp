// What an N = 10 family map costs: enumerate at one interior strain γ0, trace
// every state found into its family over [0, 1/2] (sim/family.hpp, no neighbour flood)
// and time each trace in thread CPU seconds. Families covering γ0 are a length-biased
// sample (a family of length ℓ covers a uniformly placed strain with probability
// ℓ/(1/2)), so N_f ≈ N_s^p(γ0) · mean over the sample of (1/2)/ℓ (Horvitz–Thompson), and
// the map's tracing cost ≈ N_f · (mean CPU per trace, which grows with ℓ: weighted by 1/ℓ).
//
// Build against a Release build tree B, from the source tree B was built from (the headers
// must match the library's; not part of the CMake build, a measurement):
//   g++ -O3 -fopenmp -std=c++20 -DFMT_SHARED -I. -Itools -isystem /usr/include/hdf5/serial \
//     -isystem /usr/include/eigen3 bench/families/n10_cost.cpp -o n10_cost B/sim/libmsfam_sim.a \
//     /usr/lib/x86_64-linux-gnu/libnauty.so \
//     /usr/lib/x86_64-linux-gnu/libfmt.so -lgomp -llapack -lblas -lumfpack -lcholmod
// Run: n10_cost N GAMMA0 TRIALS SEED  (one thread; prints one line per family, then a summary).
// States are traced in a shuffled order and lines are flushed, so a run stopped early
// leaves a uniform subsample of the enumerated states.
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <random>
#include <vector>

#include "sim/enumerate.hpp"
#include "sim/family.hpp"

using namespace msfam::sim;

static double thread_cpu() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: n10_cost N GAMMA0 TRIALS SEED\n");
    return 2;
  }
  const int n = std::atoi(argv[1]);
  const double g0 = std::atof(argv[2]);
  EnumerationOptions eo;
  eo.n = n;
  eo.gamma = g0;
  eo.seed = std::strtoull(argv[4], nullptr, 10);
  eo.trial_end = std::atoll(argv[3]);
  eo.threads = 1;
  eo.protocol = ProtocolOptions::named("fast");
  const double c0 = thread_cpu();
  const EnumerationResult r = enumerate(eo);
  const double c_enum = thread_cpu() - c0;
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::printf("enumerated n %d gamma0 %g trials %lld states %d classes %d enum_cpu %.2f\n", n, g0,
              static_cast<long long>(eo.trial_end), r.catalog.distinct_polarized(), r.catalog.distinct(), c_enum);
  std::vector<std::size_t> order(r.catalog.states().size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::shuffle(order.begin(), order.end(), std::mt19937_64(eo.seed));
  const Potential pot(Disks::bidisperse(n));
  const FamilyOptions fo;  // [0, 1/2], step 1e-3, ends to 1e-9, reference protocol at jumps
  double sum_inv = 0, sum_cpu = 0, sum_cpu_w = 0, sum_len = 0;
  int traced = 0, invalid = 0, clipped = 0;
  for (std::size_t oi : order) {
    const auto& st = r.catalog.states()[oi];
    const NetworkState s = state_from_packing(st.packing, fo);
    const double t0 = thread_cpu();
    const Family f = trace_family(pot, s, fo);
    const double dt = thread_cpu() - t0;
    sum_cpu += dt;
    if (!f.valid_seed) {
      ++invalid;
      continue;
    }
    ++traced;
    const double l = std::max(f.length(), 1e-9);
    clipped += f.lower.type == EndType::Range || f.upper.type == EndType::Range;
    sum_inv += 0.5 / l;
    sum_cpu_w += dt * 0.5 / l;
    sum_len += l;
    std::printf("family %d phi %.9f len %.6f [%s %s] cpu %.4f\n", traced, st.packing.phi_j, f.length(),
                to_string(f.lower.type), to_string(f.upper.type), dt);
  }
  std::printf(
      "summary n %d gamma0 %g trials %lld states %d (classes %d) enum_cpu %.2f trace_cpu %.2f traced %d invalid %d "
      "clipped %d mean_len_covering %.5f ht_families_per_state %.3f mean_cpu_per_trace %.4f "
      "cpu_per_family_ht %.4f\n",
      n, g0, static_cast<long long>(eo.trial_end), r.catalog.distinct_polarized(), r.catalog.distinct(), c_enum,
      sum_cpu, traced, invalid, clipped, traced ? sum_len / traced : 0, traced ? sum_inv / traced : 0,
      traced ? sum_cpu / traced : 0, sum_inv > 0 ? sum_cpu_w / sum_inv : 0);
}
