#pragma once
// Exploration of a catalog's neighbourhood: re-jams from perturbed copies of every known
// packing, to find the states that random starts reach too rarely to be sampled.
//
// Random trials find a state with its basin probability p under the protocol, so closing
// a catalog by trials alone needs ~10/p trials, and the last states of an N = 8 or 10
// enumeration have tiny p (docs/methods.md §9).
// But a rare packing is a neighbour of other packings in configuration space: a kick
// from a known state lands in it far more often than a random start does.
//
// One kick of state s: take s's packing at the protocol's stop (φ ≈ φ_J, inside the
// target window), scale it affinely to φ_J − decompress (positions with the box, at the
// same strain), displace every disk by a vector drawn uniformly from the disk of radius
// `amplitude` (σ_s units), and run the protocol from there as from a random start
// (jam_from_start: the fast protocols' step schedule on), then analyse the stop as a
// trial's (MS test, Newton jamming point, fingerprint). A round kicks every state of the
// catalog (with `images` on: the first state of every class) `kicks` times; each kick
// draws from its own random stream (seed, round, state, kick), and the results are
// inserted in (state, kick) order, so the outcome does not depend on the thread count.
// A kick costs less than a trial: it starts from a packing, not from φ0 = 0.50.
//
// When to stop (as `enumerate --until-complete`, docs/methods.md §9): after each round, the
// Good–Turing estimate over the kicks, f1/n (n kicks that ended in an MS packing, f1
// classes — with images off: states — that exactly one of them reached), is the
// probability that the next kick lands in a class (state) no kick has reached yet. That
// bounds the chance that it lands in one the catalog lacks, so the catalog is closed
// under kicks to that level once f1/n < until_complete (with n ≥ 1/until_complete, since
// f1/n cannot resolve less). Otherwise exploration stops after max_rounds and `closed`
// is false. A class that one kick in K reaches is found reliably only with EPS well
// below 1/K; where N = 8 and 10 closed: bench/RESULTS.md "Counts".
//
// Polarizations (docs/methods.md §4): at integer and half-integer strain the lattice symmetries
// (symmetry.hpp) map an MS packing onto MS packings with the same eigenvalues. With
// `images` on, every state's images are built directly after each round: the window
// state rotated or mirrored (R·x, same cell, wrapped), then analysed from scratch like a
// trial's stop, so an image is in the catalog only if it passes the MS test itself.
// Random trials reach the images of a class equally often at γ = 0 (the protocol is
// symmetric), so a class seen a few times misses some of its images by chance only; this
// fills them in, and the exploration's question becomes which classes exist.
//
// Frequencies stay those of the trials: a kick adds 0 to a state's trial count, and a
// state first found by a kick has count 0 and first_trial kNoTrial (−1 in files).
// The kicks that landed in each state are counted separately (`hits`). The richness
// estimates (Good–Turing, Chao1) therefore still describe the random trials alone; the
// explored catalog says which states exist.
#include <algorithm>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim/contact_breaking.hpp"
#include "sim/enumerate.hpp"

namespace msfam::sim {

struct ExploreRound;

/// The kind of exploration move: a random kick, the deterministic contact-breaking
/// moves of sim/contact_breaking.hpp (one per contact of an isostatic backbone), or a
/// random restart (a trial's random start and protocol, run_trial, on streams of their
/// own): restarts make the trials a method of the stop rule like the others, so a class
/// that only moves from known packings reach counts as seen once for them, and a class
/// whose basin no move from a known packing enters (N = 6, γ = 0.23: the state with the
/// lowest φ_J, 4 trials in 10^4) is still looked for until they stop finding singletons.
enum class MoveKind : std::uint8_t { Kick = 0, ContactBreak = 1, Restart = 2 };

/// One re-jam protocol of a multi-protocol exploration (see explore() below): its name
/// (as recorded in files), its options, its kind of move and, for kicks, its kicks per
/// kicked state and round (for restarts: restarts per round). Contact-breaking moves are
/// made once per kicked state (they are deterministic): every state whose moves with this
/// protocol have not been made yet.
struct ExploreProtocol {
  std::string name;
  ProtocolOptions options;
  int kicks = 50;
  MoveKind move = MoveKind::Kick;
  ContactBreakOptions breaking;  ///< of contact-breaking moves
  /// Restarts only: the catalog's trials were run with this protocol, so the restarts'
  /// Good–Turing estimate pools their hits with the trials' counts (the same random
  /// process: a random start and this protocol); n then includes the trials' MS packings.
  bool pool_trials = false;
};

struct ExploreOptions {
  int kicks = 50;            ///< kicks per kicked state and round (every state; one per class with images)
  double decompress = 0.1;   ///< start the re-jam at φ_J − decompress
  double amplitude = 0.5;    ///< largest displacement of a disk (σ_s), uniform in a disk
  double until_complete = 1e-5;  ///< stop when the kicks' Good–Turing unseen mass is below this
  int max_rounds = 200;      ///< cap on the rounds
  bool images = true;        ///< add the lattice-symmetry images of every state
  std::function<void(const ExploreRound&)> on_round;  ///< called after every round (progress)
  std::uint64_t seed = 1;
  int threads = 1;
  /// Empty if valid, else what is wrong.
  [[nodiscard]] std::string validate() const;
};

struct ExploreRound {
  int round = 0;
  std::int64_t kicks = 0;
  std::int64_t ms_packings = 0;  ///< kicks that ended in an MS packing
  std::int64_t evaluations = 0;  ///< energy/gradient evaluations of the kicks' re-jams
  int new_states = 0, new_classes = 0;  ///< added by the kicks and images of this round
  int new_images = 0;            ///< of new_states, added as symmetry images
  int states = 0, classes = 0;   ///< catalog size after the round
  double unseen_mass = 1;        ///< Good–Turing f1/n over all kicks so far, per class (images) or state (see above); with several protocols the largest of theirs
  double seconds = 0;            ///< wall time of the round
  // Per protocol (one entry each; a single-protocol exploration has one):
  std::vector<std::int64_t> protocol_kicks;        ///< kicks of this protocol in the round
  std::vector<std::int64_t> protocol_ms_packings;  ///< of those, ending in an MS packing
  std::vector<double> protocol_unseen_mass;        ///< its stop-rule estimate after the round
};

/// Cost and yield per protocol of one round (not kept in catalog files: `msfam catalog`
/// copies them into its record after every round, for the discovery curves).
struct RoundCost {
  std::vector<double> protocol_cpu_seconds;        ///< process CPU seconds of its moves (all threads)
  std::vector<int> protocol_new_classes, protocol_new_states;  ///< classes and states its moves added
  std::vector<std::int64_t> protocol_paths;        ///< contact-breaking: floppy-mode paths followed (depth 1 and 2)
  std::vector<std::int64_t> protocol_repeats;      ///< contact-breaking: path ends met before in the round (not tested or re-jammed)
  double images_cpu_seconds = 0;                   ///< CPU seconds of the symmetry images
};

/// How a state entered the catalog.
enum class FoundBy : std::uint8_t { Trial = 0, Kick = 1, Image = 2, ContactBreak = 3, Restart = 4 };

struct ExploreResult {
  std::vector<ExploreRound> rounds;
  std::vector<RoundCost> costs;    ///< of the rounds this process ran (the last is rounds.back()'s)
  std::vector<std::int64_t> hits;  ///< per state of the (re-finalized) catalog: kicks that landed in it
  std::vector<FoundBy> found_by;   ///< per state
  std::vector<std::uint8_t> imaged;  ///< per state: its images were added (files written by `catalog` keep it; others re-image)
  std::vector<std::uint8_t> broken;  ///< per state: bit q set once its contact-breaking moves with protocol q were made
  /// Names of the re-jam protocols, in order; protocol_hits[q][s]: kicks of protocol q
  /// that landed in state s (Σ_q = hits); found_by_protocol[s]: the protocol whose kick
  /// added state s (−1 if not a kick).
  std::vector<std::string> protocols;
  std::vector<std::vector<std::int64_t>> protocol_hits;
  std::vector<std::int8_t> found_by_protocol;
  int states_before = 0, classes_before = 0;
  bool closed = false;             ///< stopped by until_complete (not by max_rounds)
  double seconds = 0;
  /// States that entered the catalog this way.
  [[nodiscard]] std::int64_t states_found(FoundBy how) const {
    return static_cast<std::int64_t>(std::count(found_by.begin(), found_by.end(), how));
  }
};

/// Explore around every state of `run.catalog` (a finalized enumeration at the strain of
/// its packings) with `protocol`; new states are added to run.catalog (count 0,
/// first_trial kNoTrial), which is finalized again and run.trials remapped. `prior` is
/// an earlier exploration of the same catalog to continue (its hits, found_by and rounds;
/// round numbers, and so the random streams, go on from its last); empty for a catalog
/// of trials only.
ExploreResult explore(EnumerationResult& run, const Potential& pot, const ProtocolOptions& protocol,
                      const AnalysisOptions& analysis, const ExploreOptions& opt, ExploreResult prior = {});

/// Exploration with several re-jam protocols (docs/methods.md §9, "Completion across
/// protocols"): every round kicks each kicked state protocols[q].kicks times with each
/// protocol q (streams distinct per protocol; protocol 0's are those of the
/// single-protocol explore), results inserted in (protocol, state, kick) order.
/// Stop rule: per kick or restart protocol q, over classes (states with images off), f1_q counts the
/// classes exactly one of q's kicks reached *and* the catalog's classes that none of
/// q's kicks reached (found by trials, by another protocol or by contact-breaking moves: a
/// class only one method reaches counts as seen once for the others); n_q is q's MS kicks.
/// Closed once every kick protocol has f1_q/n_q < until_complete with n_q ≥
/// 1/until_complete, and every contact-breaking protocol has made the moves of every
/// kicked state (closure under contact breaking is exact: its unseen mass is recorded as
/// the fraction of kicked states still to be broken). Contact-breaking moves of a round
/// come before its kicks, in (state, contact) order; protocols in the order given, and
/// protocols are limited to 8 (the bits of `broken`). With one protocol this is the
/// single-protocol rule except for the classes no kick reached. A kick or restart
/// protocol whose part of the rule held after the previous round makes no moves in this
/// one (its estimate is still recomputed after it; if classes found by others raise it
/// above EPS, the protocol runs again next round).
ExploreResult explore(EnumerationResult& run, const Potential& pot, const std::vector<ExploreProtocol>& protocols,
                      const AnalysisOptions& analysis, const ExploreOptions& opt, ExploreResult prior = {});

/// The lattice-symmetry images of `packing` other than ±I (symmetry.hpp), each analysed
/// as a protocol stop; those that are not MS come back with mechanically_stable false.
std::vector<Packing> symmetry_images(const Potential& pot, const Packing& packing, const AnalysisOptions& analysis);

/// One kick of `packing` (see above) with the random stream `rng_stream` of `seed`.
Packing kick_and_rejam(const Potential& pot, const Packing& packing, const ProtocolOptions& protocol,
                       const AnalysisOptions& analysis, const ExploreOptions& opt, std::uint64_t rng_stream);

}  // namespace msfam::sim
