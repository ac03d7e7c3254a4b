#pragma once
// A contact network followed exactly in strain between family-switch events
// (docs/methods.md §5.1, event-driven continuation).
//
// Between events a state is its backbone network C (contacts c = (i, j, m, n), image
// offsets in the working cell of shift g, sim/shear.cpp) and the network's jamming point
// z(γ) = (x_backbone, L): the solution of r_c(z, γ) = σ_c for every c ∈ C
// (sim/jamming_point.hpp). z(γ) is smooth in γ. It is followed by a predictor along the
// tangent dz/dγ and the Gauss–Newton corrector of the jamming point. Rattlers sit at
// their cage centres (sim/cage.hpp): the local maximum of their clearance, a function of
// the backbone and γ alone.
//
// Four margins are watched along the branch, each zero at its kind of event:
//   force      f_min / f̄: the smallest contact force over the mean force (a contact opens);
//   gap        (r_p − σ_p)/σ_p: the smallest gap of a backbone pair image that is not a
//              contact (a contact closes);
//   stability  λ_3/λ_max − threshold: the first non-translation eigenvalue of the
//              network's stiffness matrix at jamming (the network stops being rigid);
//   cage       the smallest clearance of a rattler at its cage centre (σ_s): the cage
//              closes on it.
// margin(γ) = min of the four is continuous; the branch ends at its first root, located
// by the Illinois method (regula falsi with halving of the stale end) to |Δγ| ≤
// event_tolerance. A corrector that does not converge even for tiny steps (the branch
// folds back in γ) ends the branch as well.
//
// The step: each margin is extrapolated along the branch (gaps from the tangent, forces,
// stability and cages from the last two points) to the strain where it would reach zero; the
// step goes `overshoot` times as far as the nearest such strain (so one step usually
// brackets an event that is coming), at most max_step.
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "sim/potential.hpp"
#include "sim/stability.hpp"

namespace msfam::sim {

struct BranchOptions {
  double max_step = 0.02;          ///< largest strain step along a branch
  double first_step = 1e-4;        ///< first step of a branch (no margin rates known yet)
  double overshoot = 1.5;          ///< step to this × the predicted strain of the nearest event
  double min_step = 1e-13;         ///< a corrector failing for steps below this: the branch folds
  double event_tolerance = 1e-12;  ///< event strains are located to within this
  double gap_horizon = 0.3;        ///< σ_s: non-contact images closer than σ + this are watched
  double ms_threshold = 1e-10;     ///< relative stiffness eigenvalue of the MS test
  int max_points = 100000;         ///< bound on the points of one follow() call
  /// Event location (true): an Illinois estimate within 1e-3 of the bracket from one end
  /// is taken past the root (the bracket closes in ~9 probes on a smooth margin, not ~25),
  /// and the probes interpolate the stability margin between the bracket's ends when both
  /// are above kStableInBracket. false: bisection near the ends and an eigen-solve at every
  /// probe — what `families` uses, whose N = 4 ends at the hyperstatic junctions near
  /// γ ≈ 0.40, where the elastic forces jump, are classified from those probes.
  bool fast_event_location = true;
  [[nodiscard]] std::string validate() const;
};

enum class BranchEnd : std::int8_t {
  Reached = 0,    ///< the target strain, no event before it
  ForceZero = 1,  ///< a contact force reached zero (a contact opens)
  GapZero = 2,    ///< a gap reached zero (a contact closes)
  Unstable = 3,   ///< the stiffness matrix lost a mode with all forces positive
  Fold = 4,       ///< the corrector fails: the branch does not continue in γ
  Rattler = 5,    ///< a rattler's cage closed on it (its clearance reached zero)
  Bound = 6,      ///< max_points reached
};
const char* to_string(BranchEnd e);

/// The network's jamming point at one strain, with its margins.
struct BranchPoint {
  double gamma = 0;               ///< true strain (cell.gamma is gamma − g)
  Cell cell;                      ///< working cell, side L at the jamming point
  Vec x;                          ///< every disk: backbone solved, rattlers affine or pushed
  Vec tangent;                    ///< dz/dγ: backbone coordinates (index order), then dL/dγ
  std::vector<Contact> contacts;  ///< the network, re-evaluated at the solution (r = σ)
  std::vector<double> force;      ///< per contact, Σ f_c ∂r_c/∂L = 1
  double force_margin = 0;        ///< f_min / f̄
  int weakest = -1;               ///< contact with f_min
  double gap_margin = 0;          ///< smallest (r − σ)/σ of a watched non-contact image
  Contact closest;                ///< that image (i, j, m, n)
  double gap_rate = 0;            ///< d(gap_margin)/dγ along the tangent
  double stability_margin = 0;    ///< λ_3/λ_max − ms_threshold
  double cage_margin = std::numeric_limits<double>::infinity();  ///< smallest rattler clearance (σ_s)
  /// A force or a gap counts as crossed once it is below −kTouch (relative): a pair that
  /// touches along a whole stretch of strain without carrying load (a contact implied by a
  /// symmetry of the network, its gap ≡ 0 to rounding) is not an event at every step, and
  /// the located strain moves by only kTouch / (rate of the margin) ≲ 1e-11.
  static constexpr double kTouch = 1e-12;
  [[nodiscard]] double margin() const;
  [[nodiscard]] BranchEnd limiting() const;  ///< the margin that is smallest
};

class Branch {
 public:
  /// The network b (offsets in the working cell of shift g) of disks `pot`.
  Branch(const Potential& pot, Backbone b, int g, BranchOptions opt);

  [[nodiscard]] const Backbone& backbone() const { return b_; }
  [[nodiscard]] int shift() const { return g_; }

  /// The jamming point at true strain `gamma` of the cell of side `cell.L`, corrected from
  /// positions x (each rattler centred in its cage from where x has it). False if the
  /// corrector does not converge.
  bool start(const Cell& true_cell, const Vec& x, BranchPoint& out);

  /// The jamming point at strain gamma, predicted from `near` along its tangent.
  bool point_at(const BranchPoint& near, double gamma, BranchPoint& out);

  struct Result {
    BranchEnd end = BranchEnd::Reached;
    BranchPoint last;     ///< the last point on the branch (at the event: its lower side)
    BranchPoint beyond;   ///< the first point past the event (valid for Force/Gap/Unstable)
    int points = 0;       ///< accepted steps
    int corrections = 0;  ///< corrector calls, event location included
  };
  /// Follow from p (margin > 0) towards gamma_end until an event or gamma_end.
  Result follow(BranchPoint p, double gamma_end);

  /// Number of corrector calls made so far.
  [[nodiscard]] std::int64_t corrections() const { return corrections_; }

  /// The backbone pair images that are not network contacts and whose relative gap
  /// (r − σ)/σ at p is below `tolerance`: the pairs that touch at p (at a gap event, the
  /// closing pair and any that close with it by a symmetry of the packing).
  [[nodiscard]] std::vector<Contact> closed_gaps(const BranchPoint& p, double tolerance) const;

 private:
  /// visit(c, gap) for every backbone pair image c within relative gap `horizon` that is not
  /// a contact of p's network (c.r, c.vx, c.vy, c.sigma set).
  template <class F>
  void for_each_open_image(const BranchPoint& p, double horizon, F&& visit) const;
  bool correct(double gamma, const Cell& cell_guess, Vec x_guess, BranchPoint& out);
  void measure(BranchPoint& p) const;

  const Potential* pot_;
  Backbone b_;
  int g_;
  BranchOptions opt_;
  std::vector<int> idx_;
  std::vector<int> rattlers_;  ///< the disks outside the backbone
  /// During event location, the bracket's two ends (measure interpolates the stability
  /// margin between them when both are above kStableInBracket).
  std::optional<std::pair<const BranchPoint*, const BranchPoint*>> bracket_;
  static constexpr double kStableInBracket = 1e-3;
  std::int64_t corrections_ = 0;
};

/// Of an enlarged network (one contact more than a network that continues: a contact has
/// just closed, or a junction that is hyperstatic at its strain), the contacts whose removal
/// leaves a network with all forces positive at the point (x, cell) where every constraint
/// holds. For a generic junction exactly one (the ratio test of the enlarged network's
/// self-stress). Indices into b.contacts.
std::vector<int> positive_reductions(const Disks& disks, const Cell& cell, const Vec& x, const Backbone& b);

}  // namespace msfam::sim
