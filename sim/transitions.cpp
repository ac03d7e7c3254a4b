#include "sim/transitions.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>

#include <omp.h>

namespace msfam::sim {

Packing at_zero_strain(const Potential& pot, const ShearState& s, const AnalysisOptions& opt) {
  const double g = std::nearbyint(s.cell.gamma);
  JamResult jr;
  jr.success = true;
  jr.cell = {s.cell.L, s.cell.gamma - g};
  // The lattice at γ = g (integer) is the γ = 0 lattice itself (a2 = (gL, L) = g·a1 +
  // (0, L)), so the periodic configuration is unchanged: keep the positions and only
  // re-wrap them into the γ = 0 cell. (In fractional coordinates u = x/L − γ y/L this is
  // u → u + g·v, the "x → x − y" of the sheared frame; applying x → x − y to Cartesian
  // positions would shear the packing back and destroy its contacts.)
  jr.x = s.x;
  wrap_positions(jr.cell, jr.x);
  jr.phi = pot.disks().phi(s.cell.L);
  jr.energy_per_particle = pot.energy(jr.cell, jr.x) / pot.n();
  return analyze(pot, jr, opt);
}

PathOutcome shear_to_one(const Potential& pot, const Packing& start, const ShearOptions& opt,
                         ShearState* final_state) {
  const auto t0 = std::chrono::steady_clock::now();
  PathOutcome out;
  ShearState s0 = initial_state(pot, start.cell, start.x, opt);
  out.phi_start = s0.phi();
  if (opt.event_driven && opt.noise == 0) {
    ShearState fin = shear_by_events(pot, s0, start.cell.gamma + 1.0, opt, out.events, &out.work);
    out.phi_end = fin.phi();
    out.ms_end = fin.ms();
    out.steps = out.work.branch_points + out.work.stepping;
    out.not_ms_steps = fin.ms() ? 0 : 1;
    out.recoveries = fin.recoveries > 0;
    out.end_cell = fin.cell;
    out.end_x = fin.x;
    if (final_state) *final_state = std::move(fin);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  }
  ShearPath path = start_path(std::move(s0), start.cell.gamma + 1.0, 0, opt);
  advance_path(pot, path, -1, opt);
  out.phi_end = path.current.phi();
  out.ms_end = path.current.ms();
  out.steps = path.current.step;
  for (std::size_t k = 1; k < path.records.size(); ++k) {
    if (!path.records[k].ms) ++out.not_ms_steps;
    if (path.records[k].recoveries > 0) ++out.recoveries;
  }
  out.events = std::move(path.events);
  out.end_cell = path.current.cell;
  out.end_x = path.current.x;
  if (final_state) *final_state = std::move(path.current);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

namespace {

struct Task {
  int state;
  int repeat;
};

/// Index of the state in `states` that p is, or −1.
int identify(const std::vector<MapState>& states, const Packing& p, const StateGeometry& g,
             const TransitionOptions& opt) {
  for (std::size_t k = 0; k < states.size(); ++k) {
    const Packing& q = states[k].packing;
    if (std::abs(q.phi_j - p.phi_j) > opt.phi_tolerance) continue;
    if (q.backbone_size != p.backbone_size) continue;
    if (same_state(states[k].geometry, g, opt.position_tolerance)) return static_cast<int>(k);
  }
  return -1;
}

}  // namespace

TransitionResult transition_map(const Potential& pot, const Catalog& catalog,
                                const TransitionOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  TransitionResult res;
  res.catalog_states = catalog.distinct_polarized();
  for (const CatalogState& cs : catalog.states()) res.states.push_back({cs.packing, cs.geometry, -1});
  const int repeats = std::max(1, opt.repeats);
  const bool noisy = opt.shear.noise > 0;
  std::map<std::pair<int, int>, std::int64_t> counts;
  const int C = res.catalog_states;
  int round_begin = std::clamp(opt.start_begin, 0, C);
  int round_end = opt.start_end < 0 ? C : std::clamp(opt.start_end, round_begin, C);
  int next_new = C;  // first state not yet scheduled: new states are appended from C on
  while (round_begin < round_end) {
    std::vector<Task> tasks;
    for (int s = round_begin; s < round_end; ++s)
      for (int r = 0; r < repeats; ++r) tasks.push_back({s, r});
    std::vector<PathOutcome> outcomes(tasks.size());
    std::vector<Packing> reached(tasks.size());
    const auto ntasks = static_cast<std::int64_t>(tasks.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(std::max(1, opt.threads))
    for (std::int64_t t = 0; t < ntasks; ++t) {
      const Task task = tasks[static_cast<std::size_t>(t)];
      const Packing& start = res.states[static_cast<std::size_t>(task.state)].packing;
      ShearOptions so = opt.shear;
      so.stream = (static_cast<std::uint64_t>(task.state) << 32) | static_cast<std::uint64_t>(task.repeat);
      const PathOutcome* stored = opt.finished ? opt.finished(start, task.state, task.repeat) : nullptr;
      PathOutcome o = stored ? *stored : shear_to_one(pot, start, so);
      o.start = task.state;
      o.repeat = task.repeat;
      o.dest = -1;  // assigned below, in this run's numbering
      if (!stored && opt.path_done) opt.path_done(start, o);
      if (o.ms_end) {
        ShearState fin;
        fin.cell = o.end_cell;
        fin.x = o.end_x;
        reached[static_cast<std::size_t>(t)] = at_zero_strain(pot, fin, so.analysis);
      }
      outcomes[static_cast<std::size_t>(t)] = std::move(o);
      if (opt.progress) opt.progress(1);
    }
    // Sequential assembly in task order: identification and new states are independent
    // of scheduling.
    for (std::size_t t = 0; t < tasks.size(); ++t) {
      PathOutcome& o = outcomes[t];
      const Packing& p = reached[t];
      if (o.ms_end && p.mechanically_stable) {
        const StateGeometry g = state_geometry(p);
        int d = identify(res.states, p, g, opt);
        if (d < 0 && res.new_states() < opt.max_new) {
          d = static_cast<int>(res.states.size());
          res.states.push_back({p, g, o.start});
        }
        o.dest = d;
      }
      if (o.dest >= 0) ++counts[{o.start, o.dest}];
      res.paths.push_back(std::move(o));
    }
    if (!opt.follow_new) break;
    round_begin = next_new;
    round_end = next_new = static_cast<int>(res.states.size());
  }
  res.dest.assign(res.states.size(), -1);
  if (!noisy)
    for (const auto& o : res.paths) res.dest[static_cast<std::size_t>(o.start)] = o.dest;
  for (const auto& [key, c] : counts) res.transitions.push_back({key.first, key.second, c});
  std::sort(res.paths.begin(), res.paths.end(), [](const PathOutcome& a, const PathOutcome& b) {
    return a.start != b.start ? a.start < b.start : a.repeat < b.repeat;
  });
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace msfam::sim
