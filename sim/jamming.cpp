#include "sim/jamming.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sim/jamming_point.hpp"
#include "sim/packing_objective.hpp"
#include "sim/stability.hpp"

namespace msfam::sim {

std::vector<std::string> protocol_names() { return {"reference", "fast", "fast-adaptive", "fast-coarse"}; }

namespace {
std::string unknown_protocol(const std::string& name) {
  std::string known;
  for (const auto& p : protocol_names()) {
    if (!known.empty()) known += ", ";
    known += p;
  }
  return "unknown protocol '" + name + "' (" + known + ")";
}
}  // namespace

ProtocolOptions ProtocolOptions::named(const std::string& name) {
  ProtocolOptions o;
  o.name = name;
  if (name == "reference") {
    o.minimizer = MinimizerKind::CG;
  } else if (name == "fast") {
    o.minimizer = MinimizerKind::LM;
    o.minimize.gauss_newton = true;
  } else if (name == "fast-adaptive") {
    o.minimizer = MinimizerKind::LM;
    o.minimize.gauss_newton = true;
    o.fast_dphi_max = 8e-3;
  } else if (name == "fast-coarse") {
    o.minimizer = MinimizerKind::LM;
    o.minimize.gauss_newton = true;
    o.fast_dphi_initial = 5e-3;
  } else {
    throw std::invalid_argument(unknown_protocol(name));
  }
  return o;
}

void ProtocolOptions::set_minimizer(const std::string& minimizer_name) {
  if (minimizer_name == "gn") {
    minimizer = MinimizerKind::LM;
    minimize.gauss_newton = true;
    return;
  }
  try {
    minimizer = minimizer_from_string(minimizer_name);
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument("unknown minimizer '" + minimizer_name + "' (cg, fire, lm, gn)");
  }
}

ProtocolOptions ProtocolOptions::from_spec(const std::string& spec) {
  const auto colon = spec.find(':');
  ProtocolOptions o = named(spec.substr(0, colon));
  if (colon != std::string::npos) o.set_minimizer(spec.substr(colon + 1));
  return o;
}

std::string ProtocolOptions::validate() const {
  const auto names = protocol_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) return unknown_protocol(name);
  if (!(phi_start > 0 && phi_start < 0.9)) return "phi_start must be in (0, 0.9)";
  if (!(dphi_initial > 0)) return "dphi_initial must be > 0";
  if (!(window_lo > 0 && window_hi > window_lo)) return "need 0 < window_lo < window_hi";
  if (!(fast_dphi_initial > 0) || !(fast_bracket > 0)) return "fast protocol steps must be > 0";
  if (!(fast_dphi_max >= 0) || !(fast_near_tolerance > 0)) return "fast protocol step schedule: need dphi_max >= 0, near_tolerance > 0";
  if (trial_recoveries < 0 || !(trial_nudge > 0)) return "trial recoveries: need recoveries >= 0, nudge > 0";
  return minimize.validate();
}

void rescale(const Disks& disks, Cell& cell, Vec& x, double phi_new) {
  const double L_new = disks.side_for_phi(phi_new);
  x *= L_new / cell.L;
  cell.L = L_new;
}

namespace {

struct Tally {
  JamResult& r;
  void add(const MinimizeSummary& s) {
    ++r.minimizations;
    r.evaluations += s.evaluations;
    r.hessian_evaluations += s.hessian_evaluations;
  }
};

/// docs/methods.md §10.8: compression steps that create no overlap change nothing — the minimizer
/// starts at V = 0 and returns the positions untouched — so they can be skipped. From a
/// state with no overlap at φ, the first pair touches at φ·ρ² (Potential::
/// closest_approach). Take every grid step φ + Δφ, φ + 2Δφ, … that stays below it
/// (with a relative margin of 1e-9 for the rounding of the scaled separations) exactly
/// as the protocol would — the same additions to φ and the same rescale() of the
/// positions, so the trajectory is bit for bit the one of stepping — but without the
/// minimizations; the caller then takes the first step that may overlap.
///
/// Most calls skip nothing: the minimizer has just left some pairs touching (ρ ≈ 1). So
/// the first question is whether any pair image is closer than ρ_next(1 − 1e-12), with
/// ρ_next = sqrt((φ + Δφ)/φ): then φ·ρ²(1 − 1e-9) < φ + Δφ with a margin of ~1e-9 that
/// no rounding reaches, not even one step is free, and the loop below would not run. That
/// test is a near-contact loop (one image per pair, SSE2) that stops at the first such
/// pair; the wide scan up to sqrt(1/φ)·σ only runs when no pair is that close.
void skip_free_steps(const Potential& pot, Cell& cell, Vec& x, double& phi, double dphi) {
  const double rho_wide = std::sqrt(1.0 / phi);
  const double rho_next = std::min(rho_wide, std::sqrt((phi + dphi) / phi));
  if (pot.any_closer_than(cell, x, rho_next * (1.0 - 1e-12))) return;
  const double rho = pot.closest_approach(cell, x, rho_wide);
  const double phi_touch = phi * rho * rho * (1.0 - 1e-9);
  while (phi + dphi < phi_touch) {
    phi += dphi;
    rescale(pot.disks(), cell, x, phi);
  }
}

JamResult jam_reference(const Potential& pot, Cell cell, Vec x, const ProtocolOptions& opt) {
  JamResult r;
  Tally tally{r};
  const Disks& disks = pot.disks();
  const int n = pot.n();
  double phi = disks.phi(cell.L), dphi = opt.dphi_initial;
  int direction = +1;  // +1 compress, −1 decompress
  PackingObjective f(pot, cell);
  while (r.minimizations < opt.max_minimizations) {
    f.set_cell(cell);
    const MinimizeSummary s = minimize(opt.minimizer, f, x, opt.minimize);
    tally.add(s);
    if (s.reason == StopReason::NonFinite) return r;  // no physical state to bisect on
    const double e = s.energy / n;
    const bool at_minimum = s.reason != StopReason::MaxIterations;
    if (e > opt.window_lo && e < opt.window_hi && at_minimum) {
      r.success = true;
      r.cell = cell;
      r.x = std::move(x);
      r.phi = phi;
      r.energy_per_particle = e;
      return r;
    }
    const int want = e <= opt.window_lo ? +1 : -1;
    if (want != direction) {
      dphi *= 0.5;
      direction = want;
    }
    if (dphi < 1e-15 * phi) break;
    if (direction > 0 && s.energy == 0) skip_free_steps(pot, cell, x, phi, dphi);
    phi += direction * dphi;
    rescale(disks, cell, x, phi);
  }
  r.failure = "reference protocol did not reach the target window";
  r.cell = cell;
  r.x = std::move(x);
  r.phi = phi;
  return r;
}

/// schedule: a trial from random positions (jam) uses the step schedule; re-jams
/// (jam_from) do not.
JamResult jam_fast(const Potential& pot, Cell cell, Vec x, const ProtocolOptions& opt, bool schedule) {
  JamResult r;
  Tally tally{r};
  const Disks& disks = pot.disks();
  const int n = pot.n();
  PackingObjective f(pot, cell);
  auto relax = [&](Vec& pos, const Cell& c, const MinimizeOptions& mo) {
    f.set_cell(c);
    const MinimizeSummary s = minimize(opt.minimizer, f, pos, mo);
    tally.add(s);
    return s;
  };
  // 1. Relax the start. If it is jammed, decompress (doubling the step) until a relaxed
  //    copy is unjammed; the jammed start then bounds the bracket from above.
  double phi_lo = disks.phi(cell.L), dphi = opt.fast_dphi_initial;
  {
    Vec x0 = x;
    if (relax(x, cell, opt.minimize).jammed()) {
      const double phi_jammed = phi_lo;
      double down = opt.fast_dphi_initial;
      bool found = false;
      while (!found && down < 0.5 * phi_jammed && r.minimizations < opt.max_minimizations) {
        Vec xt = x0;
        Cell ct = cell;
        rescale(disks, ct, xt, phi_jammed - down);
        if (!relax(xt, ct, opt.minimize).jammed()) {
          x = std::move(xt);
          cell = ct;
          phi_lo = phi_jammed - down;
          dphi = 0.5 * down;
          found = true;
        }
        down *= 2.0;
      }
      if (!found) {
        r.failure = "start is jammed and decompression did not unjam it";
        return r;
      }
    }
  }
  // 2. Compress from the last unjammed state, halving the step whenever it jams.
  // 3. Once the jammed bracket is narrow, Newton-solve the contact network of the
  //    jammed state for the exact jamming point. A network that is not the one at φ_J
  //    (an extra contact closed by the overshoot) has no zero-residual solution with
  //    positive forces: then refine the bracket further and try again.
  Vec x_lo = x;
  JammingPoint jp;
  double phi_hi = std::numeric_limits<double>::infinity(), energy_hi = 0;
  // While stepping up to the first jam, "unjammed" only needs V/N < coarse_zero_energy:
  // a jammed state at φ_J + δφ has V/N ≈ 0.3 δφ² (N = 6), so this can mistake only
  // states within δφ ≲ 2·sqrt(coarse_zero_energy) above φ_J, which the Newton check
  // below tolerates; it saves the last LM iterations of every coarse step.
  MinimizeOptions coarse = opt.minimize;
  coarse.zero_energy_per_particle = std::max(opt.minimize.zero_energy_per_particle, opt.fast_coarse_zero_energy);
  const double lo_margin = 2.0 * std::sqrt(coarse.zero_energy_per_particle);
  // The step schedule (header): 2^(10 (1 − m/m_iso)) times dphi, capped.
  const double m_iso = std::max(1, 2 * n - 2);
  const double step_cap = std::max(dphi, opt.fast_dphi_max);
  auto scheduled_step = [&](const Vec& x_relaxed, const Cell& c) {
    if (!schedule || opt.fast_dphi_max <= 0) return dphi;
    const int m = pot.near_contacts(c, x_relaxed, opt.fast_near_tolerance);
    const double doublings = std::max(0.0, 10.0 * (1.0 - m / m_iso));
    return std::min(step_cap, dphi * std::exp2(doublings));
  };
  Vec xt;  // the attempt; one buffer for the whole loop (swapped with x_lo when unjammed)
  while (r.minimizations < opt.max_minimizations) {
    // Step up until the first jam, then bisect [φ_lo, φ_hi].
    const double phi_try = std::isinf(phi_hi) ? phi_lo + scheduled_step(x_lo, cell) : 0.5 * (phi_lo + phi_hi);
    xt = x_lo;
    Cell ct = cell;
    rescale(disks, ct, xt, phi_try);
    const MinimizeSummary s = relax(xt, ct, std::isinf(phi_hi) ? coarse : opt.minimize);
    if (!s.jammed()) {
      x_lo.swap(xt);
      cell = ct;
      phi_lo = phi_try;
      // Jamming is path dependent: the state that jammed at φ_hi came from an older
      // x_lo. If the current one stays unjammed right up to φ_hi, forget that bound and
      // step on from here.
      if (phi_hi - phi_lo < 1e-10) {
        phi_hi = std::numeric_limits<double>::infinity();
        dphi = 0.5 * opt.fast_bracket;
      }
      continue;
    }
    phi_hi = phi_try;
    // Newton-solve only a narrow bracket. Solving every jam at once and keeping the
    // solution when the jam overshot it by ≤ fast_bracket saves evaluations, but a jam
    // Newton-solved after a wide step can be a different state from the one the
    // bisection finds: at N = 8 it sent every trial of one class to a neighbour, so that
    // class was never reached (bench/notes/2026-12-lab-notebook.md, "Newton solve of wide-bracket jams").
    if (s.reason == StopReason::ForceConverged && phi_hi - phi_lo <= opt.fast_bracket) {
      const Backbone b = find_backbone(pot.contacts(ct, xt), n);
      jp = solve_jamming_point(disks, ct, xt, b);
      energy_hi = s.energy;
      if (jp.converged && jp.forces_positive && jp.phi_j > phi_lo - lo_margin && jp.phi_j < phi_hi) break;
      jp.converged = false;
    }
  }
  if (!jp.converged) {
    r.failure = "fast protocol found no jamming point";
    return r;
  }
  // A force-converged state inside the window is the result (r filled, true).
  auto in_window = [&](const MinimizeSummary& s, Vec& pos, const Cell& c) {
    const double e = s.energy / n;
    if (!(e > opt.window_lo && e < opt.window_hi && s.reason == StopReason::ForceConverged)) return false;
    r.success = true;
    r.cell = c;
    r.x = std::move(pos);
    r.phi = disks.phi(c.L);
    r.energy_per_particle = e;
    return true;
  };
  // 4. Compress the exact jamming point into the target window. Near the onset V/N
  //    grows as (φ − φ_J)^α, so scale from the jammed state at φ_hi to the geometric
  //    middle of the window; measure, and correct κ = φ/φ_J − 1 once or twice.
  const double target = std::sqrt(opt.window_lo * opt.window_hi);
  const double alpha = pot.law().alpha;
  //    If V/N stays put while κ shrinks (seen at N = 32), the solved network was
  //    not the whole jammed structure — a disk counted as a rattler at φ_hi overlaps at
  //    the solved φ_J and carries load — so the state at φ_J(1+κ) is jammed above the
  //    window for any κ. Then re-solve the jamming point on the backbone of that relaxed
  //    state (which has the missing contacts) and place again, at most twice. Trials
  //    that reached the window before are not affected.
  double kappa = (phi_hi - jp.phi_j) / jp.phi_j * std::pow(target * n / energy_hi, 1.0 / alpha);
  double e_last = -1;
  int resolves = 0;
  for (int attempt = 0; attempt < 6; ++attempt) {
    Vec xw = jp.x;
    Cell cw = jp.cell;
    rescale(disks, cw, xw, jp.phi_j * (1.0 + kappa));
    const MinimizeSummary s = relax(xw, cw, opt.minimize);
    const double e = s.energy / n;
    if (in_window(s, xw, cw)) return r;
    if (!(e > 0)) {
      kappa *= 2.0;
      e_last = -1;
      continue;
    }
    if (e > opt.window_hi && e_last > 0 && std::abs(e - e_last) < 0.1 * e_last && resolves < 2) {
      const Backbone b = find_backbone(pot.contacts(cw, xw), n);
      JammingPoint again = solve_jamming_point(disks, cw, xw, b);
      if (again.converged && again.forces_positive) {
        ++resolves;
        jp = std::move(again);
        kappa = (disks.phi(cw.L) - jp.phi_j) / jp.phi_j * std::pow(target / e, 1.0 / alpha);
        if (!(kappa > 0)) kappa = 1e-8;
        e_last = -1;
        attempt = -1;  // a fresh set of placements from the new jamming point
        continue;
      }
    }
    e_last = e;
    kappa *= std::pow(target / e, 1.0 / alpha);
  }
  // 5. Fallback when the placement fails (the solved network stays incomplete after the
  //    re-solves, seen at N = 32): bisect φ on [φ_lo, φ_hi]
  //    from the unjammed state, as the main loop does, until a relaxed state lands in the
  //    window — the reference protocol's end game without the Newton placement. The
  //    analysis then Newton-solves φ_J on the window state's own contact network. Trials
  //    that were placed above do not reach this.
  for (int k = 0; opt.fast_window_fallback && k < 80 && phi_hi - phi_lo > 1e-15 * phi_lo; ++k) {
    const double phi_try = 0.5 * (phi_lo + phi_hi);
    xt = x_lo;
    Cell ct = cell;
    rescale(disks, ct, xt, phi_try);
    const MinimizeSummary s = relax(xt, ct, opt.minimize);
    if (in_window(s, xt, ct)) return r;
    if (s.energy / n <= opt.window_lo) {
      x_lo.swap(xt);
      cell = ct;
      phi_lo = phi_try;
    } else {
      phi_hi = phi_try;
    }
  }
  r.failure = "could not place the packing in the target window";
  return r;
}

}  // namespace

namespace {
JamResult run_protocol(const Potential& pot, Cell cell, Vec x, const ProtocolOptions& opt, bool from_random_start) {
  if (opt.name == "reference") return jam_reference(pot, cell, std::move(x), opt);
  if (opt.name == "fast" || opt.name == "fast-adaptive" || opt.name == "fast-coarse") return jam_fast(pot, cell, std::move(x), opt, from_random_start);
  throw std::invalid_argument(unknown_protocol(opt.name));
}
}  // namespace

JamResult jam_from(const Potential& pot, Cell cell, Vec x, const ProtocolOptions& opt) {
  return run_protocol(pot, cell, std::move(x), opt, false);
}

JamResult jam_from_start(const Potential& pot, Cell cell, Vec x, const ProtocolOptions& opt) {
  return run_protocol(pot, cell, std::move(x), opt, true);
}

JamResult jam(const Potential& pot, double gamma, Vec x, const ProtocolOptions& opt) {
  return run_protocol(pot, Cell{pot.disks().side_for_phi(opt.phi_start), gamma}, std::move(x), opt, true);
}

}  // namespace msfam::sim
