#include "sim/contact_breaking.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include <Eigen/LU>

#include "sim/audit.hpp"

namespace msfam::sim {

std::string ContactBreakOptions::validate() const {
  if (!(step > 0 && step <= 1)) return "contact-break step must be in (0, 1]";
  if (!(max_travel > 0 && max_travel <= 100)) return "contact-break travel must be in (0, 100]";
  if (!(gap_tolerance > 0 && gap_tolerance < 1e-3)) return "contact-break gap tolerance must be in (0, 1e-3)";
  if (!(decompress >= 0 && decompress < 0.5)) return "contact-break decompress must be in [0, 0.5)";
  if (depth != 1 && depth != 2) return "contact-break depth must be 1 or 2";
  return {};
}

const char* to_string(BreakEnd e) {
  switch (e) {
    case BreakEnd::GapClosed: return "gap-closed";
    case BreakEnd::Travel: return "travel";
    case BreakEnd::Fold: return "fold";
  }
  return "?";
}

BreakableNetwork breakable_network(const Potential& pot, const Packing& packing) {
  BreakableNetwork net;
  net.backbone = find_backbone(pot.contacts(packing.cell, packing.x), pot.n());
  if (net.backbone.size == 0) return net;
  net.point = solve_jamming_point(pot.disks(), packing.cell, packing.x, net.backbone);
  net.isostatic = net.point.converged &&
                  static_cast<int>(net.backbone.contacts.size()) == 2 * net.backbone.size - 1;
  return net;
}

BreakMoves break_moves(const Potential& pot, const Packing& packing, int max_excess) {
  BreakMoves out;
  BreakableNetwork net = breakable_network(pot, packing);
  if (!net.point.converged || net.backbone.size == 0) return out;
  const auto contacts = static_cast<int>(net.backbone.contacts.size());
  const int excess = contacts - (2 * net.backbone.size - 1);
  if (excess == 0) {
    for (int c = 0; c < net.moves(); ++c) out.moves.emplace_back(0, c);
    out.networks.push_back(std::move(net));
    return out;
  }
  if (excess < 0 || excess > max_excess) return out;
  // Jacobian of the whole network at its jamming point; a ray t must satisfy J t ≥ 0.
  const std::vector<int> idx = net.backbone.index();
  Vec r;
  Mat J;
  network_residuals(pot.disks(), net.point.cell, net.point.x, net.backbone, idx, r, &J);
  const int rank_needed = 2 * net.backbone.size - 1;
  std::vector<Vec> rays;  // unit tangents already kept
  // Dropped sets D in lexicographic order (e nested indices).
  std::vector<int> drop(static_cast<std::size_t>(excess));
  for (int k = 0; k < excess; ++k) drop[static_cast<std::size_t>(k)] = k;
  while (true) {
    std::vector<int> keep;
    for (int c = 0; c < contacts; ++c)
      if (std::find(drop.begin(), drop.end(), c) == drop.end()) keep.push_back(c);
    Mat Jk(static_cast<Eigen::Index>(keep.size()), J.cols());
    for (std::size_t k = 0; k < keep.size(); ++k) Jk.row(static_cast<Eigen::Index>(k)) = J.row(keep[k]);
    if (Eigen::FullPivLU<Mat>(Jk).rank() == rank_needed) {
      int network = -1;
      for (int c = 0; c < static_cast<int>(keep.size()); ++c) {
        const Vec t = min_norm_solve(Jk, Vec::Unit(Jk.rows(), c));
        const double scale = t.norm();
        if (!(scale > 0) || !t.allFinite()) continue;
        // Every dropped contact must open along the ray (to first order, relative 1e-9).
        bool opens = true;
        for (const int d : drop) opens = opens && J.row(d).dot(t) > 1e-9 * scale * J.row(d).norm();
        if (!opens) continue;
        const Vec u = t / scale;
        if (std::any_of(rays.begin(), rays.end(), [&](const Vec& v) { return (v - u).cwiseAbs().maxCoeff() < 1e-8; }))
          continue;
        rays.push_back(u);
        if (network < 0) {
          BreakableNetwork sub = net;
          sub.backbone.contacts.clear();
          sub.point.contacts.clear();
          sub.point.forces.clear();
          for (const int k : keep) {
            sub.backbone.contacts.push_back(net.backbone.contacts[static_cast<std::size_t>(k)]);
            sub.point.contacts.push_back(net.point.contacts[static_cast<std::size_t>(k)]);
            if (static_cast<std::size_t>(k) < net.point.forces.size()) sub.point.forces.push_back(net.point.forces[static_cast<std::size_t>(k)]);
          }
          sub.isostatic = true;
          network = static_cast<int>(out.networks.size());
          out.networks.push_back(std::move(sub));
        }
        out.moves.emplace_back(network, c);
      }
    }
    // Next dropped set.
    int k = excess - 1;
    while (k >= 0 && drop[static_cast<std::size_t>(k)] == contacts - excess + k) --k;
    if (k < 0) break;
    ++drop[static_cast<std::size_t>(k)];
    for (int m = k + 1; m < excess; ++m) drop[static_cast<std::size_t>(m)] = drop[static_cast<std::size_t>(m - 1)] + 1;
  }
  return out;
}

namespace {

using Key = std::tuple<int, int, int, int>;

/// Minimum-norm solutions of J z = b for the path's wide Jacobian (2N' − 1 rows, 2N' + 1
/// columns, full row rank): one GramSolver per corrector iteration serves the step and the
/// tangent, its Gram matrix formed coefficient by coefficient (lazyProduct: at these sizes
/// Eigen's blocked product costs more than the arithmetic; it was most of a path's time).
GramSolver path_solver(const Mat& J) { return GramSolver(J, Mat(J.lazyProduct(J.transpose()))); }

/// A point of the path: all disks, the cell, the path parameter s and the tangent dz/ds.
struct PathPoint {
  Cell cell;
  Vec x;
  double s = 0;
  Vec tangent;  ///< backbone coordinates (index order), then dL/ds
};

class FloppyPath {
 public:
  FloppyPath(const Potential& pot, const BreakableNetwork& net, int contact)
      : pot_(pot), b_(net.backbone), idx_(net.backbone.index()), contact_(contact) {
    for (const Contact& c : b_.contacts) keys_.emplace_back(c.i, c.j, c.m, c.n);
    std::sort(keys_.begin(), keys_.end());
  }

  /// Gauss–Newton onto r_k = σ_k (k ≠ c), r_c = σ_c + s, from the guess in p (minimum-norm
  /// steps: the translation null space is left alone). False if it does not converge.
  bool correct(PathPoint& p, double* residual = nullptr) const {
    Vec r;
    Mat J;
    double best = std::numeric_limits<double>::infinity();
    for (int it = 0; it < 30; ++it) {
      network_residuals(pot_.disks(), p.cell, p.x, b_, idx_, r, &J);
      r[contact_] -= p.s;
      const double res = r.cwiseAbs().maxCoeff();
      if (residual) *residual = res;
      // Converged, or at the rounding floor (no more progress).
      const GramSolver solve = path_solver(J);
      if (res <= 1e-14 || (res < 1e-12 && res >= 0.5 * best)) {
        p.tangent = solve.wide(Vec::Unit(J.rows(), contact_));
        return true;
      }
      if (!std::isfinite(res) || (it > 8 && res > best)) return false;
      best = std::min(best, res);
      advance(p, solve.wide(-r), 1.0);
    }
    return false;
  }

  /// p += t·dz (backbone, L; rattlers affine with L).
  void advance(PathPoint& p, const Vec& dz, double t) const {
    for (std::size_t i = 0; i < idx_.size(); ++i) {
      if (idx_[i] < 0) continue;
      p.x.segment<2>(2 * static_cast<Eigen::Index>(i)) += t * dz.segment<2>(2 * idx_[i]);
    }
    const double L_new = p.cell.L + t * dz[2 * b_.size];
    const double scale = L_new / p.cell.L;
    for (std::size_t i = 0; i < idx_.size(); ++i)
      if (idx_[i] < 0) p.x.segment<2>(2 * static_cast<Eigen::Index>(i)) *= scale;
    p.cell.L = L_new;
  }

  /// Largest displacement of a backbone disk per unit s along the tangent.
  [[nodiscard]] double speed(const PathPoint& p) const {
    double v = 0;
    for (int k = 0; k < b_.size; ++k) v = std::max(v, p.tangent.segment<2>(2 * k).norm());
    return v;
  }

  /// Smallest relative gap (r − σ)/σ of a backbone pair image that is not a network
  /// contact, over images closer than 1.05σ (0.05 if none), and that image.
  double smallest_gap(const PathPoint& p, Contact* which = nullptr) const {
    double smallest = 0.05;
    const Disks& d = pot_.disks();
    for (int i = 0; i < d.n(); ++i) {
      if (idx_[static_cast<std::size_t>(i)] < 0) continue;
      for (int j = i + 1; j < d.n(); ++j) {
        if (idx_[static_cast<std::size_t>(j)] < 0) continue;
        const double s = d.sigma(i, j);
        const double dx = p.x[2 * j] - p.x[2 * i], dy = p.x[2 * j + 1] - p.x[2 * i + 1];
        p.cell.for_each_image(dx, dy, 1.05 * s, [&](double vx, double vy, double r2, int, int) {
          Contact c;
          c.i = i;
          c.j = j;
          p.cell.image_offsets(dx, dy, vx, vy, c.m, c.n);
          if (std::binary_search(keys_.begin(), keys_.end(), Key(c.i, c.j, c.m, c.n))) return;
          const double gap = (std::sqrt(r2) - s) / s;
          if (gap >= smallest) return;
          smallest = gap;
          if (!which) return;
          c.vx = vx;
          c.vy = vy;
          c.r = std::sqrt(r2);
          c.sigma = s;
          *which = c;
        });
      }
    }
    return smallest;
  }

 private:
  const Potential& pot_;
  const Backbone& b_;
  std::vector<int> idx_;
  int contact_;
  std::vector<Key> keys_;
};

}  // namespace

BreakPath follow_floppy_mode(const Potential& pot, const BreakableNetwork& net, int contact,
                             const ContactBreakOptions& opt) {
  BreakPath out;
  if (!net.isostatic || contact < 0 || contact >= net.moves()) return out;
  const FloppyPath path(pot, net, contact);
  PathPoint p{net.point.cell, net.point.x, 0.0, {}};
  if (!path.correct(p)) return out;
  // A pair that overlaps by less than this (relative) counts as touching, not closed.
  const double overlap = 1e-10;
  double travel = 0;
  double ds = 0;
  out.end = BreakEnd::Travel;
  while (travel < opt.max_travel) {
    const double v = path.speed(p);
    if (!(v > 0) || !std::isfinite(v)) {
      out.end = BreakEnd::Fold;
      break;
    }
    if (ds == 0) ds = opt.step / v;
    ds = std::min(ds, opt.step / v);
    PathPoint q = p;
    q.s = p.s + ds;
    path.advance(q, p.tangent, ds);
    // A path whose cell collapses (the backbone compressing past any packing, φ > 0.95, or
    // non-finite coordinates) has left the physical region: it folds. Without this guard
    // the image loops of the gap watch grow as (σ/L)² without bound (seen at N = 10).
    const bool corrected = path.correct(q);
    if (corrected && !(std::isfinite(q.cell.L) && q.x.allFinite() && pot.disks().phi(q.cell.L) < 0.95)) {
      out.end = BreakEnd::Fold;
      break;
    }
    if (!corrected) {
      ds *= 0.5;  // too far for the corrector: a bend or a fold of the path
      if (ds * v < 1e-9) {
        out.end = BreakEnd::Fold;
        break;
      }
      continue;
    }
    if (path.smallest_gap(q) < -overlap) {
      // A contact closed in (p.s, q.s): bisect in s, each trial point predicted from p.
      PathPoint lo = p, hi = q;
      while (hi.s - lo.s > opt.gap_tolerance) {
        PathPoint mid = lo;
        mid.s = 0.5 * (lo.s + hi.s);
        path.advance(mid, lo.tangent, mid.s - lo.s);
        if (!path.correct(mid) || !mid.x.allFinite()) break;
        (path.smallest_gap(mid) < -overlap ? hi : lo) = std::move(mid);
      }
      path.smallest_gap(hi, &out.closed);
      p = std::move(lo);
      ++out.steps;
      out.end = BreakEnd::GapClosed;
      break;
    }
    travel += ds * v;
    p = std::move(q);
    ++out.steps;
    ds *= 1.5;  // grow back after a halving
  }
  double residual = 0;
  path.correct(p, &residual);
  out.max_residual = residual;
  out.smallest_gap = path.smallest_gap(p);
  out.cell = p.cell;
  out.x = p.x;
  out.phi = pot.disks().phi(p.cell.L);
  out.opened_gap = p.s;
  if (out.end == BreakEnd::Fold && out.steps == 0) out.opened_gap = 0;
  return out;
}

Packing resolve_path_end(const Potential& pot, const BreakableNetwork& net, const BreakPath& path,
                    const ProtocolOptions& protocol, const AnalysisOptions& analysis, const ContactBreakOptions& opt) {
  if (opt.vertex_test && path.end == BreakEnd::GapClosed && path.steps > 0) {
    Packing vertex = vertex_packing(pot, net, path, analysis);
    if (vertex.mechanically_stable) return vertex;
  }
  return rejam_path_end(pot, net, path, protocol, analysis, opt);
}

Packing break_contact_and_rejam(const Potential& pot, const BreakableNetwork& net, int contact,
                                const ProtocolOptions& protocol, const AnalysisOptions& analysis,
                                const ContactBreakOptions& opt) {
  return resolve_path_end(pot, net, follow_floppy_mode(pot, net, contact, opt), protocol, analysis, opt);
}

BreakableNetwork end_vertex_network(const BreakableNetwork& net, int contact, const BreakPath& path) {
  BreakableNetwork vertex = net;
  vertex.backbone.contacts.erase(vertex.backbone.contacts.begin() + contact);
  vertex.backbone.contacts.push_back(path.closed);
  vertex.point.contacts = vertex.backbone.contacts;
  vertex.point.forces.clear();  // not needed to follow a path
  vertex.point.cell = path.cell;
  vertex.point.x = path.x;
  return vertex;
}

std::vector<Packing> break_contact_deep(const Potential& pot, const BreakableNetwork& net, int contact,
                                        const ProtocolOptions& protocol, const AnalysisOptions& analysis,
                                        const ContactBreakOptions& opt) {
  const BreakPath path = follow_floppy_mode(pot, net, contact, opt);
  std::vector<Packing> out;
  out.push_back(resolve_path_end(pot, net, path, protocol, analysis, opt));
  const Packing& first = out.front();
  if (opt.depth < 2 || path.end != BreakEnd::GapClosed || path.steps == 0) return out;
  // V is that packing: the vertex itself (vertex test), or a re-jam that came back to V's φ.
  if (first.mechanically_stable && std::abs(first.phi_j - path.phi) <= 1e-9) return out;
  const BreakableNetwork vertex = end_vertex_network(net, contact, path);
  const int back = static_cast<int>(vertex.backbone.contacts.size()) - 1;
  for (int c = 0; c < back; ++c) out.push_back(break_contact_and_rejam(pot, vertex, c, protocol, analysis, opt));
  return out;
}

namespace {

/// The end point with the rattlers the backbone ran into pushed off it, wrapped.
void end_point(const Potential& pot, const BreakableNetwork& net, const BreakPath& path, Cell& cell, Vec& x) {
  cell = path.cell;
  x = path.x;
  // Rattlers rode affinely: push those the backbone ran into off it (a cage too tight
  // for its rattler is left to the re-jam).
  std::vector<int> rattlers;
  for (int i = 0; i < pot.n(); ++i)
    if (net.backbone.rattler[static_cast<std::size_t>(i)]) rattlers.push_back(i);
  if (!rattlers.empty()) push_off_overlaps(pot.disks(), cell, x, rattlers);
  wrap_positions(cell, x);
}

}  // namespace

Packing vertex_packing(const Potential& pot, const BreakableNetwork& net, const BreakPath& path,
                       const AnalysisOptions& analysis) {
  Packing none;
  if (path.end != BreakEnd::GapClosed || path.steps == 0) {
    none.failure = std::string("contact-breaking path: ended by ") + to_string(path.end) + ", no vertex";
    return none;
  }
  // 1. Screen at the vertex itself, compressed by 2e-8 relative (overlaps δ/σ ~ 1e-8).
  JamResult at;
  at.success = true;
  end_point(pot, net, path, at.cell, at.x);
  rescale(pot.disks(), at.cell, at.x, path.phi * (1 + 2e-8));
  at.phi = pot.disks().phi(at.cell.L);
  at.energy_per_particle = pot.energy(at.cell, at.x) / pot.n();
  const Packing screen = analyze(pot, at, analysis);
  if (!screen.mechanically_stable) return screen;
  // A compressed vertex is not relaxed, and the MS test at fixed L passes any rigid
  // network: only an isostatic network whose forces are all positive (analyze checks
  // them for isostatic networks only), with no loaded rattler and no pair about to close,
  // is a stable vertex (a local maximum of φ: LP duality, Torquato & Jiao 2010).
  // Degenerate (hyperstatic) vertices go to the re-jam.
  const StateAudit audit = audit_state(pot, screen);
  if (audit.excess != 0 || audit.rejected() || audit.loaded_rattler || audit.near_gap || audit.near_force) {
    none.failure = "end vertex: not an isostatic vertex with positive forces (" +
                   std::string(audit.excess != 0 ? "degenerate" : audit.rejected() ? audit.reason() : "near a threshold") + ")";
    return none;
  }
  // 2. Relax it into the protocol's target window with a local re-jam (jam_from: the
  //    reference protocol's compression/decompression from there, first Δφ 1e-7), so
  //    that the stored state is a genuine protocol stop; it must come back to the
  //    vertex's jamming point. (The fast protocol's bracket logic finds no jamming point
  //    from steps this small: N = 8, φ_J = 0.8063724647.)
  ProtocolOptions local = ProtocolOptions::named("reference");
  local.dphi_initial = 1e-7;
  local.max_minimizations = 60;  // a stable vertex needs ~10; one that slides is left to the re-jam
  Packing relaxed = analyze(pot, jam_from(pot, at.cell, std::move(at.x), local), analysis);
  if (!relaxed.mechanically_stable || !(std::abs(relaxed.phi_j - path.phi) <= 1e-9) ||
      relaxed.contacts.size() != screen.contacts.size()) {
    none.failure = "end vertex: the local re-jam left it";
    return none;
  }
  return relaxed;
}

Packing rejam_path_end(const Potential& pot, const BreakableNetwork& net, const BreakPath& path,
                       const ProtocolOptions& protocol, const AnalysisOptions& analysis, const ContactBreakOptions& opt) {
  if (path.steps == 0) {
    Packing failed;
    failed.failure = std::string("contact-breaking path: ") + to_string(path.end) + " at its start";
    return failed;
  }
  Cell cell;
  Vec x;
  end_point(pot, net, path, cell, x);
  rescale(pot.disks(), cell, x, path.phi - opt.decompress);
  return analyze(pot, jam_from_start(pot, cell, std::move(x), protocol), analysis);
}

bool VertexKey::same(const VertexKey& o) const {
  if (!(std::abs(phi - o.phi) <= 1e-10) || distances.size() != o.distances.size()) return false;
  for (std::size_t k = 0; k < distances.size(); ++k)
    if (!(std::abs(distances[k] - o.distances[k]) <= 1e-8)) return false;
  return true;
}

VertexKey vertex_key(const Potential& pot, const Cell& cell, const Vec& x) {
  VertexKey key;
  key.phi = pot.disks().phi(cell.L);
  const int n = pot.n();
  key.distances.reserve(static_cast<std::size_t>(n * (n - 1) / 2));
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      // Minimum image (docs/methods.md §1): row offset first, then the column.
      double dx = x[2 * j] - x[2 * i], dy = x[2 * j + 1] - x[2 * i + 1];
      const double k = std::round(dy / cell.L);
      dy -= k * cell.L;
      dx -= k * cell.gamma * cell.L;
      dx -= cell.L * std::round(dx / cell.L);
      key.distances.push_back(std::hypot(dx, dy));
    }
  std::sort(key.distances.begin(), key.distances.end());
  return key;
}

}  // namespace msfam::sim
