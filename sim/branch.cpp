#include "sim/branch.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Eigenvalues>

#include "sim/cage.hpp"
#include "sim/jamming_point.hpp"

namespace msfam::sim {

const char* to_string(BranchEnd e) {
  switch (e) {
    case BranchEnd::Reached: return "reached";
    case BranchEnd::ForceZero: return "force";
    case BranchEnd::GapZero: return "gap";
    case BranchEnd::Unstable: return "unstable";
    case BranchEnd::Fold: return "fold";
    case BranchEnd::Rattler: return "rattler";
    case BranchEnd::Bound: return "bound";
  }
  return "?";
}

std::string BranchOptions::validate() const {
  if (!(max_step > 0 && max_step <= 1)) return "max step must be in (0, 1]";
  if (!(first_step > 0 && first_step <= max_step)) return "first step must be in (0, max step]";
  if (!(overshoot >= 1 && std::isfinite(overshoot))) return "overshoot must be >= 1";
  if (!(event_tolerance > 0 && event_tolerance < 1e-3)) return "event tolerance must be in (0, 1e-3)";
  if (!(min_step > 0 && min_step <= event_tolerance)) return "min step must be in (0, event tolerance]";
  if (!(gap_horizon > 0 && std::isfinite(gap_horizon))) return "gap horizon must be > 0";
  if (!(ms_threshold > 0 && ms_threshold < 1)) return "MS threshold must be in (0, 1)";
  if (max_points < 1) return "max points must be >= 1";
  return {};
}

double BranchPoint::margin() const {
  return std::min({force_margin + kTouch, gap_margin + kTouch, stability_margin, cage_margin + kTouch});
}

BranchEnd BranchPoint::limiting() const {
  const double f = force_margin + kTouch, g = gap_margin + kTouch, c = cage_margin + kTouch;
  if (f <= g && f <= stability_margin && f <= c) return BranchEnd::ForceZero;
  if (g <= stability_margin && g <= c) return BranchEnd::GapZero;
  if (c <= stability_margin) return BranchEnd::Rattler;
  return BranchEnd::Unstable;
}

Branch::Branch(const Potential& pot, Backbone b, int g, BranchOptions opt)
    : pot_(&pot), b_(std::move(b)), g_(g), opt_(opt), idx_(b_.index()) {
  for (int i = 0; i < static_cast<int>(idx_.size()); ++i)
    if (idx_[static_cast<std::size_t>(i)] < 0) rattlers_.push_back(i);
}

namespace {

using Key = std::array<int, 4>;
Key key_of(const Contact& c) { return {c.i, c.j, c.m, c.n}; }

}  // namespace

bool Branch::start(const Cell& true_cell, const Vec& x, BranchPoint& out) {
  return correct(true_cell.gamma, {true_cell.L, true_cell.gamma - g_}, x, out);
}

bool Branch::point_at(const BranchPoint& near, double gamma, BranchPoint& out) {
  const double h = gamma - near.gamma;
  Cell cell = near.cell;
  cell.gamma += h;
  Vec x = near.x;
  if (near.tangent.size() == 2 * b_.size + 1) {
    for (std::size_t i = 0; i < idx_.size(); ++i) {
      if (idx_[i] < 0) continue;
      x[2 * static_cast<Eigen::Index>(i)] += h * near.tangent[2 * idx_[i]];
      x[2 * static_cast<Eigen::Index>(i) + 1] += h * near.tangent[2 * idx_[i] + 1];
    }
    cell.L += h * near.tangent[2 * b_.size];
  }
  if (!correct(gamma, cell, std::move(x), out)) {
    return false;
  }
  // A corrector that lands far from the prediction has found another solution of the
  // same constraints, not this branch: the predictor error of a smooth branch is
  // O(h²·curvature), far below a quarter of the step.
  double moved = 0;
  for (std::size_t i = 0; i < idx_.size(); ++i) {
    if (idx_[i] < 0) continue;
    const auto k = static_cast<Eigen::Index>(i);
    const double px = near.x[2 * k] + h * near.tangent[2 * idx_[i]];
    const double py = near.x[2 * k + 1] + h * near.tangent[2 * idx_[i] + 1];
    moved = std::max(moved, std::hypot(out.x[2 * k] - px, out.x[2 * k + 1] - py));
  }
  return moved <= std::max(1e-9, 0.25 * std::abs(h));
}

bool Branch::correct(double gamma, const Cell& cell_guess, Vec x_guess, BranchPoint& out) {
  ++corrections_;
  JammingPoint jp = solve_jamming_point(pot_->disks(), cell_guess, x_guess, b_, kJammingPointTolerance,
                                        kJammingPointIterations, /*with_tangent=*/true);
  if (!jp.converged) {
    return false;
  }
  out.gamma = gamma;
  out.cell = jp.cell;
  out.x = jp.x;
  out.contacts = jp.contacts;
  out.force = jp.forces;
  out.tangent = std::move(jp.tangent);
  out.cage_margin = centre_rattlers(pot_->disks(), out.cell, out.x, rattlers_);
  measure(out);
  return true;
}

template <class F>
void Branch::for_each_open_image(const BranchPoint& p, double horizon, F&& visit) const {
  std::vector<Key> net;
  net.reserve(p.contacts.size());
  for (const Contact& c : p.contacts) net.push_back(key_of(c));
  std::sort(net.begin(), net.end());
  const Disks& d = pot_->disks();
  const int n = d.n();
  for (int i = 0; i < n; ++i) {
    if (idx_[static_cast<std::size_t>(i)] < 0) continue;
    for (int j = i + 1; j < n; ++j) {
      if (idx_[static_cast<std::size_t>(j)] < 0) continue;
      const double s = d.sigma(i, j);
      const double dx = p.x[2 * j] - p.x[2 * i], dy = p.x[2 * j + 1] - p.x[2 * i + 1];
      p.cell.for_each_image(dx, dy, s * (1.0 + horizon), [&](double vx, double vy, double r2, int, int) {
        Contact c;
        c.i = i;
        c.j = j;
        p.cell.image_offsets(dx, dy, vx, vy, c.m, c.n);
        if (std::binary_search(net.begin(), net.end(), key_of(c))) return;
        c.r = std::sqrt(r2);
        c.vx = vx;
        c.vy = vy;
        c.sigma = s;
        visit(c, (c.r - s) / s);
      });
    }
  }
}

std::vector<Contact> Branch::closed_gaps(const BranchPoint& p, double tolerance) const {
  std::vector<Contact> out;
  for_each_open_image(p, tolerance, [&](const Contact& c, double gap) {
    if (gap < tolerance) out.push_back(c);
  });
  return out;
}

void Branch::measure(BranchPoint& p) const {
  // force margin
  double sum = 0, fmin = std::numeric_limits<double>::infinity();
  p.weakest = -1;
  for (std::size_t k = 0; k < p.force.size(); ++k) {
    sum += p.force[k];
    if (p.force[k] < fmin) {
      fmin = p.force[k];
      p.weakest = static_cast<int>(k);
    }
  }
  const double mean = p.force.empty() ? 1.0 : sum / static_cast<double>(p.force.size());
  p.force_margin = mean > 0 ? fmin / mean : -1.0;
  // gap margin over backbone pair images that are not contacts
  const double dL = p.tangent.size() > 0 ? p.tangent[2 * b_.size] : 0.0;
  p.gap_margin = opt_.gap_horizon;
  p.gap_rate = 0;
  for_each_open_image(p, opt_.gap_horizon, [&](const Contact& c, double gap) {
    if (gap >= p.gap_margin) return;
    p.gap_margin = gap;
    p.closest = c;
    if (p.tangent.size() > 0) {
      const int a = idx_[static_cast<std::size_t>(c.i)], bb = idx_[static_cast<std::size_t>(c.j)];
      const double dvx = p.tangent[2 * bb] - p.tangent[2 * a] + dL * (c.m + c.n * p.cell.gamma) + p.cell.L * c.n;
      const double dvy = p.tangent[2 * bb + 1] - p.tangent[2 * a + 1] + dL * c.n;
      p.gap_rate = (c.vx * dvx + c.vy * dvy) / (c.r * c.sigma);
    }
  });
  // stability margin: stiffness matrix of the network at jamming. Inside an event bracket
  // whose ends both have a stability margin above kStableInBracket (another margin is
  // being located) it is interpolated between them instead: over a bracket narrower
  // than the step that found it, λ₃/λ_max moves by far less than that, so it cannot
  // decide the event, and its eigen-solve was the largest single cost of the probes.
  if (opt_.fast_event_location && bracket_ && bracket_->first->stability_margin > kStableInBracket &&
      bracket_->second->stability_margin > kStableInBracket) {
    const BranchPoint &a = *bracket_->first, &b = *bracket_->second;
    const double t = (p.gamma - a.gamma) / (b.gamma - a.gamma);
    p.stability_margin = a.stability_margin + t * (b.stability_margin - a.stability_margin);
    return;
  }
  Backbone at = b_;
  at.contacts = p.contacts;
  const Mat K = stiffness_matrix(at);
  const Eigen::SelfAdjointEigenSolver<Mat> es(K, Eigen::EigenvaluesOnly);
  const auto& ev = es.eigenvalues();
  const double lmax = ev.size() > 0 ? ev[ev.size() - 1] : 0.0;
  p.stability_margin = ev.size() >= 3 && lmax > 0 ? ev[2] / lmax - opt_.ms_threshold : -1.0;
}

Branch::Result Branch::follow(BranchPoint p, double gamma_end) {
  Result res;
  const std::int64_t c0 = corrections_;
  BranchPoint prev;
  bool have_prev = false;
  double h_prev = opt_.first_step;
  int crawl = 0;
  while (true) {
    if (p.gamma >= gamma_end) {
      res.end = BranchEnd::Reached;
      break;
    }
    if (res.points >= opt_.max_points) {
      res.end = BranchEnd::Bound;
      break;
    }
    // Strain to the nearest predicted zero of a margin, each as margin() defines it: a
    // force, gap or clearance is crossed at −kTouch, not at 0. A pair that the network
    // holds at r = σ without it being a contact (gap ≡ 0 along the branch, its rate
    // rounding noise) is then no approaching event; predicted at gap 0 it capped every
    // step at min_step until the crawl rule declared a fold, at a strain set by the sign
    // of that noise.
    double reach = std::numeric_limits<double>::infinity();
    if (p.gap_rate < 0) reach = std::min(reach, (p.gap_margin + BranchPoint::kTouch) / -p.gap_rate);
    if (have_prev) {
      const double dg = p.gamma - prev.gamma;
      double mean = 0;
      for (double f : p.force) mean += f;
      mean = p.force.empty() ? 1.0 : mean / static_cast<double>(p.force.size());
      for (std::size_t k = 0; k < p.force.size(); ++k) {
        const double rate = (p.force[k] - prev.force[k]) / dg;
        if (rate < 0) reach = std::min(reach, (p.force[k] + BranchPoint::kTouch * mean) / -rate);
      }
      const double srate = (p.stability_margin - prev.stability_margin) / dg;
      if (srate < 0) reach = std::min(reach, p.stability_margin / -srate);
      const double crate = (p.cage_margin - prev.cage_margin) / dg;
      if (crate < 0) reach = std::min(reach, (p.cage_margin + BranchPoint::kTouch) / -crate);
    }
    double h = have_prev ? std::min(opt_.max_step, 8.0 * h_prev) : opt_.first_step;
    h = std::min(h, opt_.overshoot * reach);
    h = std::max(h, opt_.min_step);
    BranchPoint next;
    bool ok = false;
    while (true) {
      const double target = std::min(p.gamma + h, gamma_end);
      ok = point_at(p, target, next);
      if (ok || h < opt_.min_step) break;
      h *= 0.25;
    }
    if (!ok) {
      res.end = BranchEnd::Fold;
      res.last = p;
      break;
    }
    if (next.margin() > 0) {
      h_prev = next.gamma - p.gamma;
      // A branch that advances only by steps near the rounding of γ does not continue:
      // its constraints hold at this strain only (a fold, or an inconsistent network).
      crawl = h_prev < 1e3 * opt_.min_step ? crawl + 1 : 0;
      if (crawl > 20) {
        res.end = BranchEnd::Fold;
        res.last = std::move(next);
        break;
      }
      prev = std::move(p);
      have_prev = true;
      p = std::move(next);
      ++res.points;
      continue;
    }
    // An event in (p, next]: Illinois on the margin.
    BranchPoint a = std::move(p), b = std::move(next);
    double fa = a.margin(), fb = b.margin();
    int side = 0;
    bool b_valid = true;
    double w_last = std::numeric_limits<double>::infinity();
    while (b.gamma - a.gamma > opt_.event_tolerance) {
      const double w = b.gamma - a.gamma;
      double c = b_valid ? a.gamma + w * fa / (fa - fb) : a.gamma + 0.5 * w;
      // A regula falsi estimate within 1e-3 w of an end: in the superlinear regime the
      // root is that close to the end, so probe twice as far from the end — the probe then
      // lands just past the root and closes the bracket (never nearer the end than a
      // quarter of the tolerance). Outside that regime (the last probe shrank the bracket
      // by less than half: a margin that jumps, not a smooth root) bisect.
      const double near = 1e-3 * w, inset = std::min(0.25 * opt_.event_tolerance, 0.25 * w);
      const bool superlinear = opt_.fast_event_location && w <= 0.5 * w_last;
      w_last = w;
      if (!(c > a.gamma + near && c < b.gamma - near)) {
        if (superlinear && c > a.gamma && c <= a.gamma + near)
          c = a.gamma + std::max(2.0 * (c - a.gamma), inset);
        else if (superlinear && c < b.gamma && c >= b.gamma - near)
          c = b.gamma - std::max(2.0 * (b.gamma - c), inset);
        else
          c = a.gamma + 0.5 * w;
      }
      BranchPoint pc;
      bracket_.emplace(&a, &b);
      const bool ok_c = point_at(a, c, pc);
      bracket_.reset();
      if (!ok_c) {  // the corrector fails past a fold: bisect towards it
        b.gamma = c;
        b_valid = false;
        side = 0;
        continue;
      }
      const double fc = pc.margin();
      if (fc > 0) {
        a = std::move(pc);
        fa = fc;
        if (side == 1) fb *= 0.5;
        side = 1;
      } else {
        b = std::move(pc);
        fb = fc;
        b_valid = true;
        if (side == -1) fa *= 0.5;
        side = -1;
      }
    }
    res.end = b_valid ? b.limiting() : BranchEnd::Fold;
    res.last = std::move(a);
    if (b_valid) res.beyond = std::move(b);
    res.corrections = static_cast<int>(corrections_ - c0);
    return res;
  }
  res.last = std::move(p);
  res.corrections = static_cast<int>(corrections_ - c0);
  return res;
}

std::vector<int> positive_reductions(const Disks& disks, const Cell& cell, const Vec& x, const Backbone& b) {
  std::vector<int> out;
  const int n = disks.n();
  for (std::size_t k = 0; k < b.contacts.size(); ++k) {
    std::vector<Contact> rest = b.contacts;
    rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(k));
    const Backbone r = find_backbone(rest, n);
    if (r.size < 2 || static_cast<int>(r.contacts.size()) < 2 * r.size - 1) continue;
    double residual = 0;
    const std::vector<double> f = network_forces(disks, cell, x, r, &residual);
    if (!(residual < 1e-9)) continue;
    if (std::all_of(f.begin(), f.end(), [](double v) { return v > 0; })) out.push_back(static_cast<int>(k));
  }
  return out;
}

}  // namespace msfam::sim
