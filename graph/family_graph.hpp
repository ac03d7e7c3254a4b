#pragma once
// The family graph (docs/methods.md §6, §7): geometrical families as vertices, family-switch events
// (jumps and kinks, docs/methods.md §5) as directed edges from the family left to the family entered,
// carrying how many events of each type were seen.
//
// Per family the "inflow" statistic of docs/methods.md §6: the number of distinct trajectories that
// JUMP onto it (kinks are continuous changes and are not counted), divided by the family's
// length in strain, to be set against its mean φ_J (higher-φ_J families collect more).
//
// Boost.Graph adjacency_list (bidirectional, so in-edges of a family are direct); the
// parallel per-family list of trajectory ids gives the distinct-trajectory count.
#include <cstdint>
#include <span>
#include <vector>

#include <boost/graph/adjacency_list.hpp>

namespace msfam::graph {

enum class SwitchType : std::uint8_t { jump = 0, kink = 1 };

struct Family {
  double gamma_begin = 0.0;  ///< strain where the contact network appears
  double gamma_end = 0.0;    ///< strain where it ends
  double mean_phi_j = 0.0;   ///< φ_J averaged over the family's strain interval
  [[nodiscard]] double length() const { return gamma_end - gamma_begin; }
};

struct SwitchEvent {
  std::int64_t from_family = 0;  ///< family left
  std::int64_t to_family = 0;    ///< family entered
  SwitchType type = SwitchType::jump;
  double strain = 0.0;           ///< strain of the event
  std::int64_t trajectory = 0;   ///< which shear run (start state) it happened in
};

/// Edge payload: events seen from one family to another.
struct FamilyEdge {
  std::int64_t jumps = 0;
  std::int64_t kinks = 0;
};

struct FamilyInflow {
  double length = 0.0;
  double mean_phi_j = 0.0;
  std::int64_t jump_events = 0;   ///< jump events onto the family
  std::int64_t kink_events = 0;   ///< kink events onto the family
  std::int64_t trajectories = 0;  ///< distinct trajectories that jump onto it
  /// trajectories / length; NaN for a family of zero length.
  double per_unit_length = 0.0;
};

class FamilyGraph {
 public:
  using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::bidirectionalS,
                                      boost::no_property, FamilyEdge>;

  explicit FamilyGraph(std::vector<Family> families);

  /// Adds one event; throws std::invalid_argument if a family index is out of range.
  void add_event(const SwitchEvent& event);

  [[nodiscard]] std::int64_t families() const {
    return static_cast<std::int64_t>(families_.size());
  }
  /// Number of distinct (from, to) family pairs with at least one event.
  [[nodiscard]] std::int64_t edges() const;
  /// Events seen from -> to (zero if none).
  [[nodiscard]] FamilyEdge events(std::int64_t from, std::int64_t to) const;
  /// Per family, in family order.
  [[nodiscard]] std::vector<FamilyInflow> inflow() const;
  [[nodiscard]] const Graph& graph() const { return g_; }

 private:
  std::vector<Family> families_;
  Graph g_;
  std::vector<std::vector<std::int64_t>> jump_trajectories_;  // per target family
};

/// Pearson correlation of two equally long samples, skipping pairs with a NaN; NaN if
/// fewer than two pairs remain or a sample has zero variance. Used for inflow per unit
/// length against mean φ_J.
[[nodiscard]] double pearson_correlation(std::span<const double> x, std::span<const double> y);

}  // namespace msfam::graph
