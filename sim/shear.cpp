#include "sim/shear.hpp"

#include "sim/jamming_point.hpp"
#include "sim/network_key.hpp"
#include "sim/packing_objective.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <deque>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace msfam::sim {

const char* to_string(EventType t) {
  switch (t) {
    case EventType::Jump: return "jump";
    case EventType::Kink: return "kink";
    case EventType::Continuous: return "continuous";
  }
  return "?";
}

ShearOptions ShearOptions::for_protocol(const std::string& name) {
  ShearOptions o;
  o.protocol = ProtocolOptions::named(name);
  // The start of a re-jam is within ~δγ of jamming: the fast protocol's first
  // decompression/compression step must be small, or it leaves the packing's basin.
  o.protocol.fast_dphi_initial = 1e-5;
  o.protocol.fast_bracket = 1e-5;
  // The reference protocol's first Δφ (1e-4) is already small.
  return o;
}

std::string ShearOptions::validate() const {
  if (!(dgamma > 0 && dgamma <= 0.1)) return "dgamma must be in (0, 0.1]";
  if (!(event_resolution > 0)) return "event resolution must be > 0";
  if (!(jump_displacement > 0)) return "jump displacement threshold must be > 0";
  if (max_recoveries < 0) return "max_recoveries must be >= 0";
  if (!(nudge > 0)) return "nudge must be > 0";
  if (!(noise >= 0) || !std::isfinite(noise)) return "noise must be >= 0";
  return protocol.validate();
}

double ShearState::phi() const {
  if (packing.mechanically_stable) return packing.phi_j;
  if (packing.phi_protocol > 0) return packing.phi_protocol;
  return std::numeric_limits<double>::quiet_NaN();
}

bool replace_rattlers(const Disks& d, const Cell& cell, Vec& x, const std::vector<std::uint8_t>& rattler,
                      double max_move_factor, double cage_margin) {
  const int n = d.n();
  // Overlap of particle i with everything else: max_j (σ_ij − r_ij) over images (σ_s).
  auto overlap = [&](int i) {
    double w = 0;
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const double s = d.sigma(i, j);
      cell.for_each_image(x[2 * j] - x[2 * i], x[2 * j + 1] - x[2 * i + 1], s,
                          [&](double, double, double r2, int, int) { w = std::max(w, s - std::sqrt(r2)); });
    }
    return w;
  };
  // The cage: every image (j, m, n) within gap cage_margin of i.
  auto cage = [&](int i) {
    std::vector<std::array<int, 3>> c;
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const double s = d.sigma(i, j);
      const double dx = x[2 * j] - x[2 * i], dy = x[2 * j + 1] - x[2 * i + 1];
      cell.for_each_image(dx, dy, s + cage_margin, [&](double vx, double vy, double, int, int) {
        int m = 0, nn = 0;
        cell.image_offsets(dx, dy, vx, vy, m, nn);
        c.push_back({j, m, nn});
      });
    }
    std::sort(c.begin(), c.end());
    return c;
  };
  std::vector<int> moved;
  std::vector<double> ov;
  for (int i = 0; i < n; ++i) {
    if (!rattler[static_cast<std::size_t>(i)]) continue;
    const double w = overlap(i);
    if (w > 0) {
      moved.push_back(i);
      ov.push_back(w);
    }
  }
  if (moved.empty()) return false;
  std::vector<std::vector<std::array<int, 3>>> cages;
  std::vector<double> x0, y0;
  for (int i : moved) {
    cages.push_back(cage(i));
    x0.push_back(x[2 * i]);
    y0.push_back(x[2 * i + 1]);
  }
  // Push them off (sim/stability: push_off_overlaps), everything else fixed.
  const bool done = push_off_overlaps(d, cell, x, moved);
  if (!done) return false;  // the cage has closed on it: a real change
  for (std::size_t k = 0; k < moved.size(); ++k) {
    const int i = moved[k];
    // Pushed off one wall, a rattler moves by its overlap; in a wedge of opening θ by
    // overlap / sin(θ/2). Farther means it is squeezed, i.e. its cage is closing.
    if (std::hypot(x[2 * i] - x0[k], x[2 * i + 1] - y0[k]) > max_move_factor * ov[k] + 1e-12) return false;
    if (cage(i) != cages[k]) return false;
  }
  return true;
}

namespace {

/// Lattice shift of the working cell: every computation on a state at strain γ is done in
/// the cell of the same lattice with strain γ − g, g = trunc(γ) (a2(γ) = a2(γ − g) + g·a1),
/// and positions are wrapped into that cell. Wrapped into the cell of strain γ itself, x
/// would reach (1 + |γ|)·L, and so would the x-offset γL of an image across the y
/// boundary: at N = 20 from γ ≈ 5 on, the rounding of those separations (ulp(γL)) was
/// above the force floor of the window placement's LM (1e-15), every continuation failed
/// to converge and every step fell to the protocol (bench/notes/2026-12-lab-notebook.md "## shear"). For
/// |γ| < 1 g = 0: nothing changes there. Offsets and wrap counters stay in the basis
/// (a1, a2(γ)) of the true strain: an image offset (m, n) in the working basis is
/// (m − g·n, n) in it.
int lattice_shift(double gamma) { return static_cast<int>(std::trunc(gamma)); }
Cell working_cell(const Cell& c, int g) { return {c.L, c.gamma - g}; }

/// Wrap positions into the working cell (fractional coordinates in [0, 1) of the basis
/// (a1, a2(γ − g))), adding the lattice vectors removed to the counters, which are in the
/// basis (a1, a2(γ)): X = x + w_m a1 + w_n a2(γ) stays the same.
void wrap_tracked(const Cell& cell, Vec& x, std::vector<std::int64_t>& wrap) {
  const int g = lattice_shift(cell.gamma);
  const double f = cell.gamma - g;
  for (Eigen::Index i = 0; i + 1 < x.size(); i += 2) {
    const double v = x[i + 1] / cell.L;
    const double fv = std::floor(v);
    const double u = x[i] / cell.L - f * v;
    const double fu = std::floor(u);
    if (fu == 0 && fv == 0) continue;
    x[i] -= (fu + fv * f) * cell.L;
    x[i + 1] -= fv * cell.L;
    // removed fu·a1 + fv·a2(f) = (fu − g·fv)·a1 + fv·a2(γ)
    wrap[static_cast<std::size_t>(i)] += static_cast<std::int64_t>(fu) - static_cast<std::int64_t>(g) * static_cast<std::int64_t>(fv);
    wrap[static_cast<std::size_t>(i + 1)] += static_cast<std::int64_t>(fv);
  }
}

/// Network of a backbone found in the working cell of shift g (offsets (m, n) in the basis
/// (a1, a2(γ − g))), in the unwrapped gauge of the basis (a1, a2(γ)).
Network labeled_network(const Backbone& b, const std::vector<std::int64_t>& wrap, int g) {
  Network net;
  net.reserve(b.contacts.size());
  for (const Contact& c : b.contacts) {
    const auto i = static_cast<std::size_t>(c.i), j = static_cast<std::size_t>(c.j);
    net.push_back({c.i, c.j, static_cast<int>(c.m - g * c.n + wrap[2 * i] - wrap[2 * j]),
                   static_cast<int>(c.n + wrap[2 * i + 1] - wrap[2 * j + 1])});
  }
  std::sort(net.begin(), net.end());
  return net;
}


/// Jam and analyze from (cell, x); returns false if the protocol failed.
bool rejam(const Potential& pot, const Cell& true_cell, const Vec& x, const ShearOptions& opt,
           ShearState& out) {
  const Cell cell = working_cell(true_cell, lattice_shift(true_cell.gamma));
  // The fast protocol's small first step suits smooth evolution; at an instability or a
  // marginal network (a force just reaching zero) it can creep (compressing by ever
  // smaller steps when the network it finds has no positive-force jamming point). Cap
  // its minimizations (rejam_budget).
  // Last resort: the reference protocol's bisection in φ (with LM minimizations), which
  // needs no Newton solve and so does not stall on marginal networks.
  JamResult jr;
  out.rejam = Rejam::Protocol;
  ProtocolOptions po = opt.protocol;
  // Attempt 1: the small first step (smooth evolution, a kink). Attempt 2: a first step
  // of 1e-3 (after a jump φ_J can be 0.05 higher: the fast protocol compresses by its
  // first step until it jams, so 1e-5 would take thousands of minimizations).
  const int attempts = po.name == "fast" ? 2 : 1;
  if (po.name == "fast") po.max_minimizations = std::min(po.max_minimizations, opt.rejam_budget);
  // LM converges in tens of iterations or stalls on a marginal network; don't let a
  // stall run to the generic 20000-iteration cap.
  if (po.minimizer == MinimizerKind::LM)
    po.minimize.max_iterations = std::min(po.minimize.max_iterations, opt.lm_max_iterations);
  for (int a = 0; a < attempts; ++a) {
    jr = jam_from(pot, cell, x, po);
    if (jr.success) break;
    po.fast_dphi_initial = std::max(po.fast_dphi_initial, 1e-3);
    po.fast_bracket = std::max(po.fast_bracket, po.fast_dphi_initial);
    po.max_minimizations = 4 * opt.rejam_budget;
  }
  // The same last resort when CG or FIRE fail to re-jam (FIRE stalls at some jumps, docs/methods.md
  // §10.2: before this, 9 of 68 N = 6 paths had one failed step at a jump).
  if (!jr.success && (opt.protocol.name == "fast" || opt.protocol.minimizer != MinimizerKind::LM)) {
    ProtocolOptions ref = ProtocolOptions::named("reference");
    ref.minimizer = MinimizerKind::LM;
    ref.minimize = po.minimize;
    ref.minimize.max_iterations = std::min(ref.minimize.max_iterations, opt.lm_max_iterations);
    ref.max_minimizations = 50 * opt.rejam_budget;
    jr = jam_from(pot, cell, x, ref);
    out.rejam = Rejam::Fallback;
  } else if (!jr.success && opt.protocol.name == "reference") {
    // The reference protocol with LM can stall at an avalanche (N = 10, start 2595 of the
    // 10^6-trial catalog, γ = 0.122 at 8f87418: LM's 300-iteration cap, φ = NaN recorded
    // for two steps): then the same protocol with its published minimizer, CG, without
    // the LM cap.
    ProtocolOptions cg = opt.protocol;
    cg.minimizer = MinimizerKind::CG;
    jr = jam_from(pot, cell, x, cg);
    out.rejam = Rejam::Fallback;
  }
  if (!jr.success) {
    out.cell = true_cell;
    out.x = x;
    out.packing = Packing{};
    out.packing.failure = jr.failure;
    return false;
  }
  out.cell = {jr.cell.L, true_cell.gamma};
  out.x = std::move(jr.x);
  return true;
}

/// Continuation of the contact network of `from` to the strained cell: Newton-solve the
/// network's jamming point at the new strain (jamming_point.hpp) and compress it into the
/// target window (as the fast protocol's last stage does). Succeeds only if the solve
/// converges with all forces positive and the relaxed state in the window has the same
/// backbone network: then it is the packing any protocol reaches (same network, same
/// φ_J), found with one Newton solve instead of a bracket search. Otherwise the caller
/// falls back to the full protocol (an event happened in this step).
/// b: found in the working cell of shift g (lattice_shift of the state it comes from);
/// cell: the target cell (true strain), worked on with the same shift g.
bool continue_backbone(const Potential& pot, const Backbone& b, const Cell& true_cell, const Vec& x, int g,
                       const ShearOptions& opt, ShearState& out, double* phi_j = nullptr) {
  if (b.size < 2) return false;
  const Cell cell = working_cell(true_cell, g);
  const JammingPoint jp = solve_jamming_point(pot.disks(), cell, x, b);
  if (phi_j) *phi_j = jp.phi_j;
  if (!jp.converged || !jp.forces_positive) return false;
  const int n = pot.n();
  PackingObjective f(pot, jp.cell);
  const double target = std::sqrt(opt.protocol.window_lo * opt.protocol.window_hi);
  const double alpha = pot.law().alpha;
  // Compress the solved state xj by κ into the window (κ adjusted from the energy found).
  auto place = [&](const Vec& xj) {
    double kappa = 2.0 * std::pow(target * alpha, 1.0 / alpha);
    for (int attempt = 0; attempt < 4; ++attempt) {
      Vec xw = xj;
      Cell cw = jp.cell;
      rescale(pot.disks(), cw, xw, jp.phi_j * (1.0 + kappa));
      f.set_cell(cw);
      MinimizeOptions mo = opt.protocol.minimize;
      mo.max_iterations = std::min(mo.max_iterations, 50);  // from the exact jamming point: a few
      const MinimizeSummary sm = minimize_lm(f, xw, mo);
      const double e = sm.energy / n;
      if (e > opt.protocol.window_lo && e < opt.protocol.window_hi &&
          sm.reason == StopReason::ForceConverged) {
        out.cell = {cw.L, true_cell.gamma};
        out.x = std::move(xw);
        return true;
      }
      if (!(e > 0)) {
        kappa *= 2.0;
        continue;
      }
      kappa *= std::pow(target / e, 1.0 / alpha);
    }
    return false;
  };
  if (place(jp.x)) return true;
  // The solve moves the backbone only; rattlers keep their affinely shifted positions, and
  // where a cage wall moved into one, the placement's LM (50 iterations) does not finish
  // pushing it out (N = 20: 83% of the failed placements, bench/notes/2026-12-lab-notebook.md "## shear").
  // Re-place only the overlapping rattlers, minimally and inside their cages
  // (replace_rattlers), and place again. Freely relaxing every rattler (commit ccba66f)
  // let rattlers leave their cages and hid real changes (φ-lowering jumps at N = 10).
  if (!opt.rattler_replacement) return false;
  Vec xr = jp.x;
  if (!replace_rattlers(pot.disks(), jp.cell, xr, b.rattler)) return false;
  return place(xr);
}

bool continue_network(const Potential& pot, const ShearState& from, const Cell& cell,
                      const Vec& x, const ShearOptions& opt, ShearState& out) {
  const int g = lattice_shift(from.cell.gamma);
  return continue_backbone(pot, find_backbone(pot.contacts(working_cell(from.cell, g), from.x), pot.n()), cell, x,
                           g, opt, out);
}

/// Softest non-translation mode of the state (stability.hpp), in its working cell.
Vec softest_mode(const Potential& pot, const ShearState& s) {
  return msfam::sim::softest_mode(pot, working_cell(s.cell, lattice_shift(s.cell.gamma)), s.x);
}

}  // namespace

double old_branch_phi(double gamma_lo, double gamma_hi, double phi_before, double phi_old_at_hi,
                      double slope) {
  if (std::isfinite(phi_old_at_hi)) return phi_old_at_hi;
  if (std::isfinite(slope)) return phi_before + slope * (gamma_hi - gamma_lo);
  return phi_before;
}

bool jump_lowers_phi(double phi_after, double old_branch_phi_at_hi, double tolerance) {
  return phi_after < old_branch_phi_at_hi - tolerance;
}

std::uint64_t network_key(const Network& net, const std::vector<double>& diameter, double gamma) {
  // Offsets (m, n) are coefficients in the basis (a1, a2(γ)); a2(γ) = a2(f) + g·a1 with
  // g = round(γ), f = γ − g, so in the basis of the reduced strain f the offsets are
  // (m + g·n, n). (The wrap counters convert the same way, which only changes the
  // offsets by a coboundary, and the canonical form is gauge invariant.) Halves round up,
  // floor(γ + 1/2), so that f ∈ [−1/2, 1/2) at every γ: with ties to even (nearbyint)
  // γ = 36.5 had f = +1/2 and γ = 177.5 f = −1/2, another basis, and the same network
  // got two keys (N = 20 run 4, bench/notes/2026-12-lab-notebook.md "## shear").
  const auto g = static_cast<int>(std::floor(gamma + 0.5));
  std::vector<NetworkEdge> e;
  e.reserve(net.size());
  for (const LabeledContact& c : net) e.push_back({c.i, c.j, c.m + g * c.n, c.n});
  return canonical_network_key(diameter, e).hash;
}

void evaluate(const Potential& pot, ShearState& s, const ShearOptions& opt) {
  wrap_tracked(s.cell, s.x, s.wrap);
  const int g = lattice_shift(s.cell.gamma);
  JamResult jr;
  jr.success = true;
  jr.cell = working_cell(s.cell, g);  // the same lattice: the analysis does not depend on g
  jr.x = s.x;
  jr.phi = pot.disks().phi(s.cell.L);
  jr.energy_per_particle = pot.energy(jr.cell, s.x) / pot.n();
  s.packing = analyze(pot, jr, opt.analysis);
  if (s.packing.rattler.empty()) {  // analysis failed before the backbone
    s.network.clear();
    return;
  }
  s.packing.phi_protocol = jr.phi;
  // Contacts in the wrapped frame of s.x (analyze wraps its own copy identically up to
  // rounding; recompute here so the offsets refer to s.x and its counters).
  const Backbone b = find_backbone(pot.contacts(jr.cell, s.x), pot.n());
  s.network = labeled_network(b, s.wrap, g);
}

ShearState initial_state(const Potential& pot, const Cell& cell, const Vec& x,
                         const ShearOptions& opt) {
  ShearState s;
  s.cell = cell;
  s.x = x;
  s.wrap.assign(static_cast<std::size_t>(2 * pot.n()), 0);
  evaluate(pot, s, opt);
  return s;
}

ShearState strain_step(const Potential& pot, const ShearState& from, double h,
                       const ShearOptions& opt) {
  ShearState s;
  s.step = from.step + 1;
  s.wrap = from.wrap;
  Cell cell = from.cell;
  cell.gamma += h;
  Vec x = from.x;
  for (Eigen::Index i = 0; i + 1 < x.size(); i += 2) x[i] += h * x[i + 1];
  if (opt.continuation && from.ms() && continue_network(pot, from, cell, x, opt, s)) {
    s.rejam = Rejam::Continuation;
    evaluate(pot, s, opt);
    if (s.ms() && s.network == from.network) return s;
    s = ShearState{};  // the network changed after all: re-jam with the protocol
    s.step = from.step + 1;
    s.wrap = from.wrap;
  }
  if (!rejam(pot, cell, x, opt, s)) {
    s.wrap = from.wrap;
    return s;
  }
  evaluate(pot, s, opt);
  if (s.ms()) return s;
  // docs/methods.md §10.9: nudge along the softest mode and re-jam; ±nudge, ±2 nudge, ±4 nudge …
  const ShearState unstable = s;
  const Vec mode = softest_mode(pot, unstable);
  if (mode.size() == 0) return s;
  for (int attempt = 0; attempt < opt.max_recoveries; ++attempt) {
    const double amp = opt.nudge * std::ldexp(1.0, attempt / 2) * (attempt % 2 == 0 ? 1.0 : -1.0);
    ShearState t;
    t.step = s.step;
    t.wrap = unstable.wrap;
    if (!rejam(pot, unstable.cell, unstable.x + amp * mode, opt, t)) continue;
    evaluate(pot, t, opt);
    t.recoveries = attempt + 1;
    if (t.ms()) return t;
  }
  s.recoveries = opt.max_recoveries;
  return s;  // a real non-MS state (e.g. a chain): kept, the next step starts from it
}

double nonaffine_displacement(const ShearState& a, const ShearState& b) {
  const std::size_t n = a.wrap.size() / 2;
  if (a.packing.rattler.size() != n || b.packing.rattler.size() != n) return 0;
  // Fractional coordinates of the unwrapped positions: s = A⁻¹ X, A = [a1 a2].
  auto frac = [](const ShearState& s, std::size_t i, double& u, double& v) {
    const double X = s.x[static_cast<Eigen::Index>(2 * i)], Y = s.x[static_cast<Eigen::Index>(2 * i + 1)];
    v = Y / s.cell.L + static_cast<double>(s.wrap[2 * i + 1]);
    u = X / s.cell.L - s.cell.gamma * (Y / s.cell.L) + static_cast<double>(s.wrap[2 * i]);
  };
  std::vector<std::size_t> use;
  for (std::size_t i = 0; i < n; ++i)
    if (!a.packing.rattler[i] && !b.packing.rattler[i]) use.push_back(i);
  if (use.empty()) return 0;
  std::vector<double> du(use.size()), dv(use.size());
  double mu = 0, mv = 0;
  for (std::size_t k = 0; k < use.size(); ++k) {
    double ua, va, ub, vb;
    frac(a, use[k], ua, va);
    frac(b, use[k], ub, vb);
    du[k] = ub - ua;
    dv[k] = vb - va;
    mu += du[k];
    mv += dv[k];
  }
  mu /= static_cast<double>(use.size());
  mv /= static_cast<double>(use.size());
  double largest = 0;
  for (std::size_t k = 0; k < use.size(); ++k) {
    const double fu = du[k] - mu, fv = dv[k] - mv;
    const double dx = a.cell.L * (fu + a.cell.gamma * fv), dy = a.cell.L * fv;
    largest = std::max(largest, std::hypot(dx, dy));
  }
  return largest;
}

ShearRecord make_record(const ShearState& s) {
  ShearRecord r;
  r.step = s.step;
  r.gamma = s.cell.gamma;
  r.phi_j = s.phi();
  r.phi_protocol = s.packing.phi_protocol;
  r.ms = s.ms();
  r.recoveries = s.recoveries;
  r.rejam = s.rejam;
  r.backbone_size = s.packing.backbone_size;
  r.n_contacts = static_cast<int>(s.network.size());
  r.network_key = s.packing.diameter.empty() ? 0 : network_key(s.network, s.packing.diameter, s.cell.gamma);
  return r;
}

double ShearPath::gamma_at(std::int64_t k, double dgamma) const {
  if (k >= total_steps) return gamma_end;
  return gamma0 + static_cast<double>(k) * dgamma;
}

ShearPath start_path(ShearState s0, double gamma_max, int frame_stride, const ShearOptions& opt) {
  ShearPath p;
  p.gamma0 = s0.cell.gamma;
  p.gamma_end = gamma_max;
  const double span = gamma_max - p.gamma0;
  p.total_steps = span > 0 ? static_cast<std::int64_t>(std::ceil(span / opt.dgamma - 1e-9)) : 0;
  p.frame_stride = frame_stride;
  s0.step = 0;
  p.records.push_back(make_record(s0));
  if (frame_stride > 0) p.frames.push_back({0, s0.cell, s0.x});
  p.current = std::move(s0);
  return p;
}

namespace {

/// Gaussian displacements of width sigma for every disk: 2N uniforms per call
/// (Box–Muller, one pair per disk), so a resumed stream skips 2N·steps draws.
void add_noise(Vec& x, double sigma, Stream& rng) {
  for (Eigen::Index i = 0; i + 1 < x.size(); i += 2) {
    const double u1 = 1.0 - rng.uniform();  // (0, 1]
    const double u2 = rng.uniform();
    const double r = sigma * std::sqrt(-2.0 * std::log(u1));
    x[i] += r * std::cos(2.0 * M_PI * u2);
    x[i + 1] += r * std::sin(2.0 * M_PI * u2);
  }
}

/// Try to carry `from`'s network to strain offset dh: returns true with `out` set iff the
/// continuation succeeds with the same network and an MS packing.
bool carry(const Potential& pot, const ShearState& from, double dh, const ShearOptions& opt,
           ShearState& out) {
  if (!from.ms()) return false;
  Cell cell = from.cell;
  cell.gamma += dh;
  Vec x = from.x;
  for (Eigen::Index i = 0; i + 1 < x.size(); i += 2) x[i] += dh * x[i + 1];
  out = ShearState{};
  out.step = from.step;
  out.wrap = from.wrap;
  if (!continue_network(pot, from, cell, x, opt, out)) return false;
  out.rejam = Rejam::Continuation;
  evaluate(pot, out, opt);
  return out.ms() && out.network == from.network;
}

/// φ_J of from's backbone network continued to strain offset dh by the constraint solve
/// alone (solve_jamming_point: no window placement, the forces may be negative there, a
/// gap may have closed). NaN if from is not MS or the solve does not converge.
double network_phi_at(const Potential& pot, const ShearState& from, double dh) {
  if (!from.ms()) return std::numeric_limits<double>::quiet_NaN();
  const int g = lattice_shift(from.cell.gamma);
  const Backbone b = find_backbone(pot.contacts(working_cell(from.cell, g), from.x), pot.n());
  if (b.size < 2) return std::numeric_limits<double>::quiet_NaN();
  Cell cell = from.cell;
  cell.gamma += dh;
  Vec x = from.x;
  for (Eigen::Index i = 0; i + 1 < x.size(); i += 2) x[i] += dh * x[i + 1];
  const JammingPoint jp = solve_jamming_point(pot.disks(), working_cell(cell, g), x, b);
  return jp.converged ? jp.phi_j : std::numeric_limits<double>::quiet_NaN();
}

/// The φ check of a refined jump from lo_state (old network at ev.gamma_lo) to the state
/// recorded in ev (ev.gamma_hi, ev.phi_after): sets ev.phi_old_branch and ev.phi_violation.
/// The old network's φ_J at gamma_hi by the constraint solve; if that fails (the network
/// has no solution there), its slope at gamma_lo from a solve one bracket width back.
void check_jump(const Potential& pot, const ShearState& lo_state, ShearEvent& ev, const ShearOptions& opt) {
  ev.phi_violation = false;
  ev.phi_old_branch = std::numeric_limits<double>::quiet_NaN();
  // Only a strain-driven jump must raise φ_J: with noise the bracket is a whole step and
  // the perturbation itself can lower φ_J, so no check there.
  // Only refined brackets are checked: across a wider one φ_J also moves smoothly along
  // steep branches (≈ slope × width), which can mask a small upward jump.
  const double width = ev.gamma_hi - ev.gamma_lo;
  const bool narrow = width <= 2.0 * opt.event_resolution;
  if (!(opt.noise == 0 && narrow && ev.type == EventType::Jump && ev.ms_before && ev.ms_after)) return;
  const double at_hi = network_phi_at(pot, lo_state, width);
  double slope = std::numeric_limits<double>::quiet_NaN();
  if (!std::isfinite(at_hi)) {
    const double w = std::max(width, opt.event_resolution);
    slope = (ev.phi_before - network_phi_at(pot, lo_state, -w)) / w;
  }
  ev.phi_old_branch = old_branch_phi(ev.gamma_lo, ev.gamma_hi, ev.phi_before, at_hi, slope);
  ev.phi_violation = jump_lowers_phi(ev.phi_after, ev.phi_old_branch, opt.phi_jump_tolerance);
}

/// Classify and record the change from lo_state (old network) to hi_state.
ShearEvent make_event(const Potential& pot, const ShearState& lo_state, const ShearState& hi_state,
                      std::int64_t step, const ShearOptions& opt) {
  ShearEvent ev;
  ev.step = step;
  ev.gamma_lo = lo_state.cell.gamma;
  ev.gamma_hi = hi_state.cell.gamma;
  ev.phi_before = lo_state.phi();
  ev.phi_after = hi_state.phi();
  ev.ms_before = lo_state.ms();
  ev.ms_after = hi_state.ms();
  ev.displacement = nonaffine_displacement(lo_state, hi_state);
  std::set_difference(lo_state.network.begin(), lo_state.network.end(), hi_state.network.begin(),
                      hi_state.network.end(), std::back_inserter(ev.lost));
  std::set_difference(hi_state.network.begin(), hi_state.network.end(), lo_state.network.begin(),
                      lo_state.network.end(), std::back_inserter(ev.gained));
  // Smooth evolution moves particles ~ the bracket width (O(1) per unit strain), so a
  // bracket wider than the bisection resolution (protocol sub-steps) needs a threshold
  // that grows with it: 20× the width, i.e. 0.02 σ_s for a whole step of 1e-3 — the
  // smallest jump displacement seen (docs/methods.md §10.10).
  const double threshold = std::max(opt.jump_displacement, 20.0 * (ev.gamma_hi - ev.gamma_lo));
  if (ev.displacement > threshold)
    ev.type = EventType::Jump;
  else if (ev.lost.size() == 1 && ev.gained.size() == 1)
    ev.type = EventType::Kink;
  else
    ev.type = EventType::Continuous;
  check_jump(pot, lo_state, ev, opt);
  return ev;
}

/// A hyperstatic backbone (more than 2N' − 1 contacts: a gap has just closed at a kink, or a
/// junction that is hyperstatic by symmetry at γ = 0, docs/methods.md §10.13) has no continuation of
/// its own: its constraints are consistent at the junction strain only, and beyond it one
/// contact opens. Which one is decided by the constraint solve: each network with one
/// contact removed (still ≥ 2N' − 1 contacts on the same particles) is continued from
/// `from` by a strain offset s; the candidates that converge with all forces positive and
/// whose window state is MS with exactly that network survive. s grows 4e-6, 1.6e-5,
/// 6.4e-5, 2.56e-4 (capped by s_max): near the junction the opening contact still
/// overlaps at the window's overlaps (~1e-8), so the smallest s is not always enough.
/// The first s with a surviving candidate wins (the first such candidate in contact order,
/// deterministic). Returns false if none survives (the caller falls back to the protocol).
/// `phi_at_from`: the surviving network's exact φ_J at from's strain (its value at the
/// junction), for the event record.
/// A stable state with more backbone contacts than 2N' − 1: a candidate junction.
bool junction(const ShearState& s) {
  const int nb = s.packing.backbone_size;
  return s.packing.stability.mechanically_stable && nb >= 2 &&
         static_cast<int>(s.packing.contacts.size()) > 2 * nb - 1;
}

bool drop_one(const Potential& pot, const ShearState& from, double s_max, const ShearOptions& opt,
              ShearState& out, double& phi_at_from) {
  // `from` is MS, or stable but without a jamming point (the Gauss–Newton solve of an
  // inconsistent hyperstatic network does not converge, so analyze() says not MS).
  if (!from.packing.stability.mechanically_stable || s_max <= 0) return false;
  const int g = lattice_shift(from.cell.gamma);
  const Backbone b = find_backbone(pot.contacts(working_cell(from.cell, g), from.x), pot.n());
  const auto nc = static_cast<int>(b.contacts.size());
  if (b.size < 2 || nc <= 2 * b.size - 1) return false;
  for (double s = 4e-6;; s *= 4.0) {
    const double h = std::min(s, s_max);
    Cell cell = from.cell;
    cell.gamma += h;
    Vec x = from.x;
    for (Eigen::Index i = 0; i + 1 < x.size(); i += 2) x[i] += h * x[i + 1];
    for (int k = 0; k < nc; ++k) {
      Backbone bk = b;
      bk.contacts.erase(bk.contacts.begin() + k);
      ShearState t;
      t.step = from.step;
      t.wrap = from.wrap;
      if (!continue_backbone(pot, bk, cell, x, g, opt, t)) continue;
      t.rejam = Rejam::Continuation;
      evaluate(pot, t, opt);
      if (!t.ms() || t.network != labeled_network(bk, from.wrap, g)) continue;
      // A continuation moves the backbone by ~ the strain offset; a candidate whose state is
      // farther from the junction (N = 20 run 4, γ ≈ 11.9324: 0.033 σ_s within ≤ 2.56e-4 of
      // strain) is a distant root of the reduced network's constraints, not its branch.
      if (nonaffine_displacement(from, t) > std::max(opt.jump_displacement, 20.0 * h)) continue;
      // φ_J of the surviving network at the junction strain itself
      ShearState unused;
      double phi = t.phi();
      continue_backbone(pot, bk, from.cell, from.x, g, opt, unused, &phi);
      phi_at_from = phi;
      out = std::move(t);
      return true;
    }
    if (h >= s_max || s >= 2.56e-4) return false;
  }
}

/// One strain step of size h_end from `start` with its events refined: the current
/// network is carried by continuation as far as it goes; where it ends, the end strain is
/// bisected (predicate: the continuation to that strain succeeds) down to
/// event_resolution, the protocol re-jams from the last state on the old network across
/// the bracket, and the new network is carried on from there. The bisection therefore
/// costs Newton solves only, and one protocol re-jam per event.
ShearState step_with_events(const Potential& pot, const ShearState& start, double h_end,
                            const ShearOptions& opt, std::vector<ShearEvent>& events) {
  const std::int64_t step = start.step + 1;
  ShearState cur = start;
  double done = 0;  // strain offset of cur from start
  for (int e = 0; e <= opt.max_events_per_step; ++e) {
    ShearState probe;
    if (carry(pot, cur, h_end - done, opt, probe)) {
      probe.step = step;
      return probe;
    }
    // A hyperstatic state that cannot move at all (a junction: the network holds at this
    // strain only): the contact that opens is decided by the constraint solve, at once.
    {
      double phi_junction = 0;
      ShearState dropped;
      if (junction(cur) &&
          (!cur.ms() || !carry(pot, cur, std::min(opt.event_resolution, h_end - done), opt, probe)) &&
          drop_one(pot, cur, std::min(2.56e-4, h_end - done), opt, dropped, phi_junction)) {
        const double reached = dropped.cell.gamma;
        dropped.step = step;
        ShearEvent ev = make_event(pot, cur, dropped, step, opt);
        ev.gamma_hi = ev.gamma_lo;     // the junction is at cur's strain exactly
        ev.phi_after = phi_junction;
        ev.refined = true;
        ev.phi_violation = false;      // a junction: no jump by construction (continuation)
        ev.phi_old_branch = std::numeric_limits<double>::quiet_NaN();
        events.push_back(std::move(ev));
        cur = std::move(dropped);
        done = reached - start.cell.gamma;
        if (done >= h_end - 1e-15) return cur;
        continue;
      }
    }
    if (!cur.ms() || e == opt.max_events_per_step) {  // nothing to continue: plain step
      ShearState next = strain_step(pot, cur, h_end - done, opt);
      next.step = step;
      if (next.network != cur.network) events.push_back(make_event(pot, cur, next, step, opt));
      return next;
    }
    // The network ends in (done, h_end]: bisect.
    double lo = done, hi = h_end;
    ShearState lo_state = cur;
    int probes = 1;
    while (hi - lo > opt.event_resolution) {
      const double mid = 0.5 * (lo + hi);
      ++probes;
      if (carry(pot, lo_state, mid - lo, opt, probe)) {
        lo = mid;
        lo_state = std::move(probe);
      } else {
        hi = mid;
      }
    }
    ShearState hi_state = strain_step(pot, lo_state, hi - lo, opt);
    hi_state.step = step;
    lo_state.step = step;
    // A kink seen at window overlaps: the protocol across the bracket returns the old
    // network plus the contact that just closed (hyperstatic; or the old network itself if
    // it already was). That network cannot be carried on; the constraint solve decides
    // which contact opens (drop_one), and the event is one change across [lo, hi].
    double phi_junction = 0;
    ShearState dropped;
    if (junction(hi_state) &&
        (!hi_state.ms() || !carry(pot, hi_state, std::min(opt.event_resolution, h_end - hi), opt, probe)) &&
        drop_one(pot, hi_state, std::min(2.56e-4, h_end - hi), opt, dropped, phi_junction) &&
        dropped.network != lo_state.network) {
      const double reached = dropped.cell.gamma;
      dropped.step = step;
      ShearEvent ev = make_event(pot, lo_state, dropped, step, opt);
      ev.gamma_hi = hi_state.cell.gamma;  // the new network holds from the junction on
      ev.phi_after = phi_junction;        // its exact φ_J at gamma_hi
      ev.probes = probes;
      ev.refined = true;
      check_jump(pot, lo_state, ev, opt);  // again: gamma_hi and phi_after were replaced
      events.push_back(std::move(ev));
      cur = std::move(dropped);
      done = reached - start.cell.gamma;
      if (done >= h_end - 1e-15) return cur;
      continue;
    }
    ShearEvent ev = make_event(pot, lo_state, hi_state, step, opt);
    ev.probes = probes;
    ev.refined = true;
    if (hi_state.network == lo_state.network) {
      // The protocol found the old network again (the continuation failed for a
      // numerical reason): finish the step with the protocol, events unrefined.
      if (hi >= h_end) return hi_state;
      ShearState next = strain_step(pot, hi_state, h_end - hi, opt);
      next.step = step;
      if (next.network != hi_state.network) events.push_back(make_event(pot, hi_state, next, step, opt));
      return next;
    }
    events.push_back(std::move(ev));
    cur = std::move(hi_state);
    done = hi;
    if (done >= h_end) return cur;
  }
  return cur;
}

/// Without continuation: the protocol re-jams every step, and a network change inside a
/// step is bisected with protocol re-jams from the step's start (each probe one affine
/// step of size h' from `start`; the predicate is "the network is still the old one").
ShearState protocol_step_with_events(const Potential& pot, const ShearState& start,
                                     double h_end, const ShearOptions& opt,
                                     std::vector<ShearEvent>& events) {
  ShearState end = strain_step(pot, start, h_end, opt);
  if (end.network == start.network || !opt.refine_events) {
    if (end.network != start.network) events.push_back(make_event(pot, start, end, end.step, opt));
    return end;
  }
  double lo = 0, hi = h_end;
  ShearState lo_state = start, hi_state = end;
  int probes = 0;
  while (hi - lo > opt.event_resolution) {
    const double mid = 0.5 * (lo + hi);
    ShearState probe = strain_step(pot, start, mid, opt);
    ++probes;
    if (probe.network == start.network) {
      lo = mid;
      lo_state = std::move(probe);
    } else {
      hi = mid;
      hi_state = std::move(probe);
    }
  }
  lo_state.cell.gamma = start.cell.gamma + lo;
  hi_state.cell.gamma = start.cell.gamma + hi;
  ShearEvent ev = make_event(pot, lo_state, hi_state, end.step, opt);
  ev.probes = probes;
  ev.refined = true;
  events.push_back(std::move(ev));
  if (hi_state.network != end.network)  // more changes later in the step: unrefined
    events.push_back(make_event(pot, hi_state, end, end.step, opt));
  return end;
}

}  // namespace

namespace {

/// One branch of an event-driven path: a network, where it stands, and the wrap counters of
/// its positions (fixed along the branch: branch positions are never re-wrapped).
struct Segment {
  std::unique_ptr<Branch> branch;
  BranchPoint at;
  std::vector<std::int64_t> wrap;
};

BranchOptions branch_options(const ShearOptions& opt) {
  BranchOptions bo = opt.branch;
  bo.ms_threshold = opt.analysis.ms_threshold;
  return bo;
}

/// Positions and cell of point p strained affinely by h (working coordinates).
void strained(const BranchPoint& p, double h, Cell& true_cell, Vec& x) {
  true_cell = {p.cell.L, p.gamma + h};
  x = p.x;
  for (Eigen::Index i = 0; i + 1 < x.size(); i += 2) x[i] += h * x[i + 1];
}

/// Relative gap below which a pair counts as closing together with the pair of a gap event
/// (located to 1e-12 in γ, its own gap there is ≲ 1e-11).
constexpr double kSimultaneousGap = 1e-10;

/// Strain past a hyperstatic network's start at which its constraints must still have an
/// exact solution for it to be followed.
constexpr double kConsistencyProbe = 1e-6;

/// Start network b (shift g) at p's configuration strained by h: its margins must all be
/// positive there. Isostatic networks, and hyperstatic ones whose constraints are
/// consistent along γ.
bool start_network(const Potential& pot, Backbone b, int g, const BranchPoint& p, double h,
                   const ShearOptions& opt, Segment& out) {
  const int nc = static_cast<int>(b.contacts.size());
  if (b.size < 2 || nc < 2 * b.size - 1) return false;
  const bool hyperstatic = nc > 2 * b.size - 1;
  auto br = std::make_unique<Branch>(pot, std::move(b), g, branch_options(opt));
  Cell cell;
  Vec x;
  strained(p, h, cell, x);
  BranchPoint q;
  if (!br->start(cell, x, q) || !(q.margin() > 0)) return false;
  // A hyperstatic network is followed only where its constraints stay consistent along γ
  // (a symmetric packing keeps a contact that the rest implies, docs/methods.md §5.1); at a
  // generic junction they hold at one strain only, and kConsistencyProbe past it the
  // Gauss–Newton solve finds no exact solution (residual ~ probe, far above 1e-13).
  if (hyperstatic) {
    BranchPoint probe;
    if (!br->point_at(q, q.gamma + kConsistencyProbe, probe)) return false;
  }
  out.branch = std::move(br);
  out.at = std::move(q);
  return true;
}

/// Of an enlarged network at point p (every constraint holds there), the network that
/// continues past p: the enlarged network itself if its constraints stay consistent (then
/// returns enlarged.contacts.size(): nothing removed), else the reduction by one contact —
/// of the admissible reductions (positive_reductions) whose margins are positive `settle`
/// past p, the one with the largest margin there. Returns the index of the removed
/// contact (−1: none continues); `admissible` counts the reductions that continue.
int pivot(const Potential& pot, const Backbone& enlarged, int g, const BranchPoint& p,
          const ShearOptions& opt, Segment& out, int& admissible) {
  admissible = 0;
  int chosen = -1;
  double best_margin = 0;
  // A closing contact that the network implies (a symmetric packing): the enlarged network
  // itself continues, and no contact opens.
  if (start_network(pot, enlarged, g, p, opt.settle, opt, out)) {
    admissible = 1;
    return static_cast<int>(enlarged.contacts.size());
  }
  // Dropping any one contact of a disk with three makes it a rattler, and so gives the same
  // reduced network three times (at a 3-contact disk force balance makes the three forces
  // proportional: they reach zero together). Networks are counted once.
  std::vector<std::vector<std::array<int, 4>>> seen;
  for (int k : positive_reductions(pot.disks(), p.cell, p.x, enlarged)) {
    std::vector<Contact> rest = enlarged.contacts;
    rest.erase(rest.begin() + k);
    Backbone reduced = find_backbone(rest, pot.n());
    std::vector<std::array<int, 4>> key;
    for (const Contact& c : reduced.contacts) key.push_back({c.i, c.j, c.m, c.n});
    std::sort(key.begin(), key.end());
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) continue;
    seen.push_back(std::move(key));
    Segment s;
    if (!start_network(pot, std::move(reduced), g, p, opt.settle, opt, s)) continue;
    ++admissible;
    // Of several that continue (a degenerate junction), the one with the largest margin
    // `settle` past p: a property of the networks, not of the order of their contacts.
    if (chosen < 0 || s.at.margin() > best_margin) {
      chosen = k;
      best_margin = s.at.margin();
      out.branch = std::move(s.branch);
      out.at = std::move(s.at);
    }
  }
  return chosen;
}

/// The branch of an analysed state: its backbone network started at the state's strain;
/// a hyperstatic one is followed as it is where its constraints stay consistent (a
/// symmetric packing), else (a junction) reduced by the pivot at once.
bool segment_of_state(const Potential& pot, const ShearState& s, const ShearOptions& opt,
                      Segment& out, EventPathStats& stats) {
  if (!s.ms()) return false;
  const int g = lattice_shift(s.cell.gamma);
  Backbone b = find_backbone(pot.contacts(working_cell(s.cell, g), s.x), pot.n());
  out.wrap = s.wrap;
  if (static_cast<int>(b.contacts.size()) <= 2 * b.size - 1) {
    auto br = std::make_unique<Branch>(pot, b, g, branch_options(opt));
    BranchPoint q;
    if (!br->start(s.cell, s.x, q)) return false;
    // A pair that touches at the network's jamming point without being one of its
    // contacts (the state a re-jam lands in can be such a junction): whether the window
    // state counted it as a contact is decided by an overlap of ~1e-9 σ_s, i.e. by the
    // minimizer's rounding. The network that continues is decided by the pivot of the
    // enlarged network instead, whichever of the touching pairs the state had.
    const std::vector<Contact> touching = br->closed_gaps(q, kSimultaneousGap);
    if (touching.empty()) {
      if (!(q.margin() > 0)) return false;
      out.branch = std::move(br);
      out.at = std::move(q);
      return true;
    }
    std::vector<Contact> contacts = b.contacts;
    for (const Contact& c : touching) contacts.push_back(c);
    const Backbone enlarged = find_backbone(contacts, pot.n());
    int admissible = 0;
    if (pivot(pot, enlarged, g, q, opt, out, admissible) < 0) return false;
    ++stats.landing_junctions;
    stats.ambiguous += admissible > 1;
    return true;
  }
  Branch whole(pot, b, g, branch_options(opt));
  BranchPoint q;
  if (!whole.start(s.cell, s.x, q)) return false;
  int admissible = 0;
  if (pivot(pot, b, g, q, opt, out, admissible) < 0) return false;
  stats.ambiguous += admissible > 1;
  return true;
}

/// The window state (the protocol's target V/N) of a branch point: the jamming point
/// compressed into the window (continue_backbone's placement), else the protocol re-jam
/// from the jamming point itself.
ShearState window_state(const Potential& pot, const Segment& seg, const BranchPoint& p,
                        const ShearOptions& opt) {
  const Cell true_cell{p.cell.L, p.gamma};
  ShearState s;
  s.wrap = seg.wrap;
  if (continue_backbone(pot, seg.branch->backbone(), true_cell, p.x, seg.branch->shift(), opt, s)) {
    s.rejam = Rejam::Continuation;
    evaluate(pot, s, opt);
    if (s.ms()) return s;
  }
  ShearState from;
  from.cell = true_cell;
  from.x = p.x;
  from.wrap = seg.wrap;
  ShearOptions po = opt;
  po.continuation = false;
  ShearState r = strain_step(pot, from, 0.0, po);
  r.cell.gamma = p.gamma;
  return r;
}

Network labeled(const std::vector<Contact>& contacts, const std::vector<std::int64_t>& wrap, int g) {
  Backbone b;
  b.contacts = contacts;
  return labeled_network(b, wrap, g);
}

/// Largest displacement of a backbone disk of `a` between two points at one strain (σ_s).
double moved(const Branch& a, const BranchPoint& p, const BranchPoint& q) {
  double m = 0;
  const auto& r = a.backbone().rattler;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (!r[i])
      m = std::max(m, std::hypot(p.x[2 * static_cast<Eigen::Index>(i)] - q.x[2 * static_cast<Eigen::Index>(i)],
                                 p.x[2 * static_cast<Eigen::Index>(i) + 1] - q.x[2 * static_cast<Eigen::Index>(i) + 1]));
  return m;
}

}  // namespace

ShearState shear_by_events(const Potential& pot, const ShearState& start, double gamma_end,
                           const ShearOptions& opt, std::vector<ShearEvent>& events,
                           EventPathStats* stats_out) {
  EventPathStats stats;
  ShearState cur = start;
  Segment seg;
  bool on_branch = false;
  std::int64_t step = 0;  // events' `step`: the branch points taken before them
  constexpr int max_burst = 8;
  std::deque<double> burst;  // strains of the recent events
  bool from_state = false;  // the current branch was started from `cur` (not by a pivot)
  double last_cage_rejam = -std::numeric_limits<double>::infinity();
  auto fixed_step = [&] {  // a non-MS state, or one whose branch cannot start
    const double h = std::min(opt.dgamma, gamma_end - cur.cell.gamma);
    ShearOptions so = opt;
    so.event_driven = false;
    ShearState next = step_with_events(pot, cur, h, so, events);
    next.cell.gamma = std::min(gamma_end, cur.cell.gamma + h);
    cur = std::move(next);
    ++stats.stepping;
  };
  while (true) {
    if (!on_branch) {
      if (cur.cell.gamma >= gamma_end) break;
      if (!segment_of_state(pot, cur, opt, seg, stats)) {
        ++stats.fallback_no_branch;
        fixed_step();
        continue;
      }
      on_branch = true;
      from_state = true;
    }
    Branch& br = *seg.branch;
    const std::int64_t c0 = br.corrections();
    Branch::Result fr = br.follow(seg.at, gamma_end);
    stats.branch_points += fr.points;
    stats.corrections += br.corrections() - c0;
    step += fr.points;
    const int g = br.shift();
    if (fr.end == BranchEnd::Reached || fr.end == BranchEnd::Bound) {
      cur = window_state(pot, seg, fr.last, opt);
      on_branch = false;
      if (fr.end == BranchEnd::Reached) break;
      continue;
    }
    const BranchPoint& lo = fr.last;
    // Ends the continuation leaves to fixed protocol steps of dgamma (the stepping shear's
    // bisected events): a state whose own network cannot take a step; a caged rattler (the
    // network must take it in, and where and how is what the protocol's steps decide); and
    // a burst of events (more than max_burst within one dgamma: a degenerate junction whose
    // pivots would chatter).
    burst.push_back(lo.gamma);
    while (!burst.empty() && burst.front() < lo.gamma - opt.dgamma) burst.pop_front();
    const bool stuck = fr.points == 0 && from_state && fr.end == BranchEnd::Fold;
    // A caged rattler is re-jammed as a jump is (below), from the last point where it
    // fits; a second cage closing within dgamma of the last one so re-jammed (the re-jam
    // put the rattler back where the cage closes again) falls back to protocol steps.
    const bool cage_rejam = fr.end == BranchEnd::Rattler && lo.gamma > last_cage_rejam + opt.dgamma;
    if (stuck || (fr.end == BranchEnd::Rattler && !cage_rejam) || static_cast<int>(burst.size()) > max_burst) {
      if (stuck)
        ++stats.fallback_stuck;
      else if (fr.end == BranchEnd::Rattler)
        ++stats.fallback_rattler;
      else
        ++stats.fallback_burst;
      cur = window_state(pot, seg, lo, opt);
      on_branch = false;
      burst.clear();
      fixed_step();
      continue;
    }
    from_state = false;
    const double phi_before = pot.disks().phi(lo.cell.L);
    ShearEvent ev;
    ev.step = step;
    ev.gamma_lo = lo.gamma;
    ev.gamma_hi = fr.end == BranchEnd::Fold || fr.end == BranchEnd::Rattler ? lo.gamma : fr.beyond.gamma;
    ev.phi_before = phi_before;
    ev.cause = fr.end;
    ev.refined = true;
    ev.probes = fr.corrections;
    // Resolved by the continuation: a contact closes (pivot of the enlarged network), or a
    // contact opens and what remains is still jammed.
    Segment next;
    bool resolved = false;
    if (fr.end == BranchEnd::GapZero) {
      // The closing pair, with any pair that closes at the same strain (a symmetry of the
      // packing makes pairs of gaps equal to rounding).
      Backbone enlarged = br.backbone();
      const std::size_t old_contacts = enlarged.contacts.size();
      for (const Contact& c : br.closed_gaps(lo, kSimultaneousGap)) enlarged.contacts.push_back(c);
      auto same_pair = [&](const Contact& c) {
        const Contact& f = fr.beyond.closest;
        return c.i == f.i && c.j == f.j && c.m == f.m && c.n == f.n;
      };
      if (std::none_of(enlarged.contacts.begin() + static_cast<std::ptrdiff_t>(old_contacts), enlarged.contacts.end(), same_pair))
        enlarged.contacts.push_back(fr.beyond.closest);
      int admissible = 0;
      const int k = pivot(pot, enlarged, g, lo, opt, next, admissible);
      if (k >= 0) {
        resolved = true;
        stats.ambiguous += admissible > 1;
      }
    } else if (fr.end == BranchEnd::ForceZero && fr.beyond.weakest >= 0) {
      std::vector<Contact> rest = br.backbone().contacts;
      rest.erase(rest.begin() + fr.beyond.weakest);
      resolved = start_network(pot, find_backbone(rest, pot.n()), g, lo, opt.settle, opt, next);
    }
    if (resolved) {
      // φ_J of the new network at the event strain itself
      BranchPoint at_event;
      double phi_after = pot.disks().phi(next.at.cell.L);
      if (next.branch->point_at(next.at, lo.gamma, at_event)) {
        phi_after = pot.disks().phi(at_event.cell.L);
        ev.displacement = moved(*next.branch, lo, at_event);
      }
      ev.phi_after = phi_after;
      // lost: the opened contact and those of disks that became rattlers; gained: the closed one
      const Network before = labeled(br.backbone().contacts, seg.wrap, g);
      const Network after = labeled(next.branch->backbone().contacts, seg.wrap, g);
      std::set_difference(before.begin(), before.end(), after.begin(), after.end(), std::back_inserter(ev.lost));
      std::set_difference(after.begin(), after.end(), before.begin(), before.end(), std::back_inserter(ev.gained));
      ev.type = ev.lost.size() == 1 && ev.gained.size() == 1 ? EventType::Kink : EventType::Continuous;
      ev.rejammed = false;
      ev.phi_violation = false;
      next.wrap = seg.wrap;
      seg = std::move(next);
      ++stats.pivots;
      events.push_back(std::move(ev));
      continue;
    }
    // A jump (or an end the continuation cannot resolve): the protocol re-jams from the old
    // network's exact jamming configuration at the event (no overlap: the protocol starts
    // compressing from zero energy), strained by jump_offset. The window state of a
    // marginal network is no start: compressed into the window, a network whose force is
    // ~0 slides along its floppy mode, so the placement itself would decide the jump.
    ShearState from;
    from.cell = {lo.cell.L, lo.gamma};
    from.x = lo.x;
    from.wrap = seg.wrap;
    from.packing.rattler = br.backbone().rattler;
    from.network = labeled(br.backbone().contacts, seg.wrap, g);
    ShearOptions po = opt;
    po.continuation = false;
    const double offset = std::min(opt.jump_offset, gamma_end - lo.gamma);
    ShearState after = strain_step(pot, from, offset, po);
    after.cell.gamma = lo.gamma + offset;
    ShearEvent& jump = ev;
    jump.gamma_hi = after.cell.gamma;
    jump.phi_after = after.phi();
    jump.ms_after = after.ms();
    jump.rejammed = true;
    jump.displacement = nonaffine_displacement(from, after);
    std::set_difference(from.network.begin(), from.network.end(), after.network.begin(), after.network.end(),
                        std::back_inserter(jump.lost));
    std::set_difference(after.network.begin(), after.network.end(), from.network.begin(), from.network.end(),
                        std::back_inserter(jump.gained));
    if (jump.displacement > std::max(opt.jump_displacement, 20.0 * offset))
      jump.type = EventType::Jump;
    else
      jump.type = jump.lost.size() == 1 && jump.gained.size() == 1 ? EventType::Kink : EventType::Continuous;
    // The φ check (a jump raises φ_J): against the old network's φ_J at the same strain.
    BranchPoint old_at_hi;
    if (br.point_at(lo, after.cell.gamma, old_at_hi)) jump.phi_old_branch = pot.disks().phi(old_at_hi.cell.L);
    jump.phi_violation = jump.type == EventType::Jump && jump.ms_after && std::isfinite(jump.phi_old_branch) &&
                         jump_lowers_phi(jump.phi_after, jump.phi_old_branch, opt.phi_jump_tolerance);
    ++stats.rejams;
    if (fr.end == BranchEnd::Rattler) {
      ++stats.cage_rejams;
      last_cage_rejam = lo.gamma;
    }
    if (after.network != from.network) events.push_back(std::move(jump));
    cur = std::move(after);
    on_branch = false;
  }
  cur.cell.gamma = gamma_end;
  if (stats_out) *stats_out = stats;
  return cur;
}

void advance_path(const Potential& pot, ShearPath& path, std::int64_t max_steps,
                  const ShearOptions& opt) {
  Stream rng(opt.seed, opt.stream);
  const bool noisy = opt.noise > 0;
  if (noisy)  // re-position the stream: 2N uniforms per step already taken
    for (std::int64_t k = 0; k < 2 * pot.n() * path.current.step; ++k) (void)rng.next();
  std::int64_t taken = 0;
  while (!path.done() && (max_steps < 0 || taken < max_steps)) {
    const std::int64_t k = path.current.step;
    const double h = path.gamma_at(k + 1, opt.dgamma) - path.current.cell.gamma;
    ShearState start = path.current;
    if (noisy) {
      add_noise(start.x, opt.noise, rng);
      wrap_tracked(start.cell, start.x, start.wrap);
    }
    ShearState next;
    if (noisy) {
      // A noisy start is re-jammed by the protocol (a continuation would solve the old
      // network's constraints and ignore the perturbation); a network change is then
      // an event bracketed by the whole step (noise has no event strain to refine).
      ShearOptions po = opt;
      po.continuation = false;
      next = strain_step(pot, start, h, po);
      if (next.network != path.current.network)
        path.events.push_back(make_event(pot, path.current, next, k + 1, opt));
    } else if (!opt.continuation) {
      next = protocol_step_with_events(pot, start, h, opt, path.events);
    } else if (opt.refine_events) {
      next = step_with_events(pot, start, h, opt, path.events);
    } else {
      next = strain_step(pot, start, h, opt);
      if (next.network != path.current.network)
        path.events.push_back(make_event(pot, path.current, next, k + 1, opt));
    }
    next.step = k + 1;
    next.cell.gamma = path.gamma_at(k + 1, opt.dgamma);  // exact strain, no accumulation
    ShearRecord rec = make_record(next);
    rec.max_nonaffine = nonaffine_displacement(path.current, next);
    path.records.push_back(rec);
    if (path.frame_stride > 0 && (next.step % path.frame_stride == 0 || next.step == path.total_steps))
      path.frames.push_back({next.step, next.cell, next.x});
    path.current = std::move(next);
    ++taken;
  }
}

}  // namespace msfam::sim
