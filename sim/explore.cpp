#include "sim/explore.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <map>
#include <optional>
#include <numbers>

#include <omp.h>

#include "sim/rng.hpp"
#include "sim/symmetry.hpp"

namespace msfam::sim {

std::string ExploreOptions::validate() const {
  if (kicks < 1) return "kicks must be >= 1";
  if (!(decompress >= 0 && decompress < 0.5)) return "decompress must be in [0, 0.5)";
  // Finite and at most 1000 σ_s: a kick far beyond the cell is meaningless and a huge one
  // overflows the cell's image arithmetic.
  if (!(amplitude >= 0 && amplitude <= 1000)) return "amplitude must be in [0, 1000]";
  if (!(until_complete > 0 && until_complete < 1)) return "until-complete must be in (0, 1)";
  if (max_rounds < 1) return "max rounds must be >= 1";
  return {};
}

namespace {
/// The random stream of kick k of state s in round r: distinct from every trial's stream
/// (those are Stream(seed, t)) because the seed is mixed with a constant first.
Stream kick_stream(std::uint64_t seed, std::uint64_t key) {
  return Stream(splitmix64(seed ^ 0x6578706C6F726521ULL), key);  // "explore!"
}
std::uint64_t kick_key(int round, std::size_t state, int kick) {
  return splitmix64(splitmix64(static_cast<std::uint64_t>(round)) ^ static_cast<std::uint64_t>(state)) +
         static_cast<std::uint64_t>(kick);
}
}  // namespace

Packing kick_and_rejam(const Potential& pot, const Packing& packing, const ProtocolOptions& protocol,
                       const AnalysisOptions& analysis, const ExploreOptions& opt, std::uint64_t rng_stream) {
  Stream rng = kick_stream(opt.seed, rng_stream);
  Cell cell = packing.cell;
  Vec x = packing.x;
  // Affine decompression: positions scale with the box at fixed strain, so every pair
  // image vector scales by the same factor.
  const double side = pot.disks().side_for_phi(packing.phi_j - opt.decompress);
  x *= side / cell.L;
  cell.L = side;
  for (int i = 0; i < pot.n(); ++i) {
    // Uniform in the disk of radius `amplitude`: r = a sqrt(u) (area element r dr dθ).
    const double r = opt.amplitude * std::sqrt(rng.uniform());
    const double theta = 2.0 * std::numbers::pi * rng.uniform();
    x[2 * i] += r * std::cos(theta);
    x[2 * i + 1] += r * std::sin(theta);
  }
  return analyze(pot, jam_from_start(pot, cell, std::move(x), protocol), analysis);
}

std::vector<Packing> symmetry_images(const Potential& pot, const Packing& packing, const AnalysisOptions& analysis) {
  std::vector<Packing> out;
  for (const Mat2& R : lattice_symmetries(packing.cell)) {
    if (R == Mat2::Identity() || R == -Mat2::Identity()) continue;  // the same state (symmetry.hpp)
    JamResult image;
    image.success = true;
    image.cell = packing.cell;
    image.x = packing.x;
    for (int i = 0; i < pot.n(); ++i) {
      const Vec2 r = R * Vec2(packing.x[2 * i], packing.x[2 * i + 1]);
      image.x[2 * i] = r.x();
      image.x[2 * i + 1] = r.y();
    }
    wrap_positions(image.cell, image.x);
    image.phi = packing.phi_protocol;
    image.energy_per_particle = packing.energy_per_particle;  // pair distances are unchanged
    out.push_back(analyze(pot, image, analysis));
  }
  return out;
}

namespace {

/// CPU seconds of the process (all threads), for the per-protocol cost of a round.
double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

/// End points met in a round's sweep (sim/contact_breaking.hpp VertexKey), by φ.
class SeenPoints {
 public:
  /// True if no point with the same key was inserted before (then it is kept).
  bool insert(VertexKey key) {
    for (auto it = by_phi_.lower_bound(key.phi - 1e-10); it != by_phi_.end() && it->first <= key.phi + 1e-10; ++it)
      if (it->second.same(key)) return false;
    const double phi = key.phi;
    by_phi_.emplace(phi, std::move(key));
    return true;
  }

 private:
  std::multimap<double, VertexKey> by_phi_;
};

/// The random stream key of kick k of state s in round r by protocol q (q = 0: the
/// single-protocol explore's keys).
std::uint64_t protocol_kick_key(int round, std::size_t state, int kick, std::size_t q) {
  const std::uint64_t key = kick_key(round, state, kick);
  return q == 0 ? key : splitmix64(key ^ splitmix64(0x70726F746F636F6CULL + q));  // "protocol"
}

ExploreResult explore_impl(EnumerationResult& run, const Potential& pot, const std::vector<ExploreProtocol>& protocols,
                           const AnalysisOptions& analysis, const ExploreOptions& opt, ExploreResult prior,
                           bool cross_protocol_rule) {
  const auto t0 = std::chrono::steady_clock::now();
  Catalog& cat = run.catalog;
  const auto states_at_start = cat.states().size();
  const std::size_t Q = protocols.size();
  ExploreResult out = std::move(prior);
  out.closed = false;
  if (out.rounds.empty()) {
    out.states_before = cat.distinct_polarized();
    out.classes_before = cat.distinct();
  }
  out.hits.resize(states_at_start, 0);
  out.found_by.resize(states_at_start, FoundBy::Trial);
  std::vector<std::uint8_t>& imaged = out.imaged;
  imaged.resize(states_at_start, 0);
  std::vector<std::uint8_t>& broken = out.broken;
  broken.resize(states_at_start, 0);
  // Per-protocol records: a prior of one unnamed protocol (older files) is protocol 0's.
  out.protocols.resize(Q);
  for (std::size_t q = 0; q < Q; ++q) out.protocols[q] = protocols[q].name;
  if (out.protocol_hits.empty()) out.protocol_hits.push_back(out.hits);
  out.protocol_hits.resize(Q);
  for (auto& h : out.protocol_hits) h.resize(states_at_start, 0);
  out.found_by_protocol.resize(states_at_start, -1);
  for (std::size_t s = 0; s < states_at_start; ++s)
    if (out.found_by[s] == FoundBy::Kick && out.found_by_protocol[s] < 0) out.found_by_protocol[s] = 0;
  // Per-state bookkeeping follows every insertion (new index) and finalize (remap).
  auto grow = [&](std::size_t s, FoundBy how, int q) {
    if (s < out.hits.size()) return;
    out.hits.resize(s + 1, 0);
    out.found_by.resize(s + 1, how);
    out.found_by_protocol.resize(s + 1, static_cast<std::int8_t>(q));
    for (auto& h : out.protocol_hits) h.resize(s + 1, 0);
    imaged.resize(s + 1, 0);
    broken.resize(s + 1, 0);
  };
  // One move's outcome: count it, insert it (a move is not a trial: count 0, and
  // kNoTrial leaves first_trial as it was) and record its state.
  auto insert = [&](ExploreRound& rec, Packing& p, std::size_t q, FoundBy how) {
    rec.evaluations += p.evaluations;
    if (!p.mechanically_stable) return;
    ++rec.ms_packings;
    ++rec.protocol_ms_packings[q];
    const auto s = static_cast<std::size_t>(cat.add(std::move(p), kNoTrial, 0));
    grow(s, how, static_cast<int>(q));
    ++out.hits[s];
    ++out.protocol_hits[q][s];
  };
  // Work is done in blocks (bounded memory) and inserted in index order.
  constexpr std::int64_t block = 4096;
  std::vector<Packing> results;
  const int first_round = out.rounds.empty() ? 0 : out.rounds.back().round + 1;
  for (int round = first_round; round < first_round + opt.max_rounds && !out.closed; ++round) {
    const auto tr = std::chrono::steady_clock::now();
    ExploreRound rec;
    rec.round = round;
    rec.protocol_kicks.assign(Q, 0);
    rec.protocol_ms_packings.assign(Q, 0);
    rec.protocol_unseen_mass.assign(Q, 1.0);
    RoundCost cost;
    cost.protocol_cpu_seconds.assign(Q, 0.0);
    cost.protocol_new_classes.assign(Q, 0);
    cost.protocol_new_states.assign(Q, 0);
    cost.protocol_paths.assign(Q, 0);
    cost.protocol_repeats.assign(Q, 0);
    const int states0 = cat.distinct_polarized(), classes0 = cat.distinct();
    // 1. Kicks, `kicks` times each, of every state present at the start of the round;
    //    with images on, of one state per class: the kicks of a class's other states are
    //    the symmetry images of its kicks, and their outcomes' images are added below.
    std::vector<std::size_t> kicked;
    for (std::size_t s = 0; s < cat.states().size(); ++s)
      if (!opt.images || cat.states()[s].polarization == 0) kicked.push_back(s);
    // 1a. Contact-breaking moves of every kicked state not broken yet by protocol q
    //     (sim/contact_breaking.hpp). Each move's path is followed; an end point already
    //     met in this round (the same vertex along another edge or from another state, or
    //     its symmetry image: same VertexKey) is not tested or re-jammed again, and at depth
    //     2 an end vertex that is not an MS packing has its own edges followed once.
    //     Results are inserted in (move, depth-1 end, its depth-2 ends) order; the
    //     de-duplication keeps the first in that order, so nothing depends on threads.
    //     A state's depth-1 paths depend on its packing and the path options only, not
    //     on the re-jam: move sets with the same path options share them in the round.
    struct StatePaths {
      BreakMoves nets;
      std::vector<BreakPath> paths;  // one per move of nets
    };
    std::map<std::size_t, StatePaths> shared;
    std::optional<ContactBreakOptions> shared_for;
    auto same_paths = [](const ContactBreakOptions& a, const ContactBreakOptions& b) {
      return a.step == b.step && a.max_travel == b.max_travel && a.gap_tolerance == b.gap_tolerance;
    };
    for (std::size_t q = 0; q < Q; ++q) {
      if (protocols[q].move != MoveKind::ContactBreak) continue;
      const double cpu0 = cpu_seconds();
      const int classes_q = cat.distinct(), states_q = cat.distinct_polarized();
      const ContactBreakOptions& bo = protocols[q].breaking;
      const auto bit = static_cast<std::uint8_t>(1U << q);
      std::vector<std::size_t> todo;
      for (const std::size_t s : kicked)
        if (!(broken[s] & bit)) todo.push_back(s);
      std::int64_t jams = 0, paths_followed = 0, repeats = 0;
      if (!shared_for || !same_paths(*shared_for, bo)) {
        shared.clear();
        shared_for = bo;
      }
      {
        std::vector<std::size_t> missing;
        for (const std::size_t s : todo)
          if (!shared.count(s)) missing.push_back(s);
        std::vector<StatePaths> fresh(missing.size());
#pragma omp parallel for schedule(dynamic, 4) num_threads(opt.threads)
        for (std::size_t k = 0; k < missing.size(); ++k) fresh[k].nets = break_moves(pot, cat.states()[missing[k]].packing);
        std::vector<std::pair<std::size_t, std::size_t>> work;  // (missing state, move)
        for (std::size_t k = 0; k < missing.size(); ++k) {
          fresh[k].paths.resize(fresh[k].nets.moves.size());
          for (std::size_t m = 0; m < fresh[k].nets.moves.size(); ++m) work.emplace_back(k, m);
        }
#pragma omp parallel for schedule(dynamic, 4) num_threads(opt.threads)
        for (std::size_t w = 0; w < work.size(); ++w) {
          const auto [k, m] = work[w];
          const auto [network, contact] = fresh[k].nets.moves[m];
          fresh[k].paths[m] = follow_floppy_mode(pot, fresh[k].nets.networks[static_cast<std::size_t>(network)], contact, bo);
        }
        paths_followed += static_cast<std::int64_t>(work.size());
        for (std::size_t k = 0; k < missing.size(); ++k) shared.emplace(missing[k], std::move(fresh[k]));
      }
      std::vector<std::pair<std::size_t, std::size_t>> moves;  // (state, move), in state then move order
      for (const std::size_t s : todo)
        for (std::size_t m = 0; m < shared.at(s).nets.moves.size(); ++m) moves.emplace_back(s, m);
      auto network_of = [&](const std::pair<std::size_t, std::size_t>& mv) -> const BreakableNetwork& {
        const StatePaths& sp = shared.at(mv.first);
        return sp.nets.networks[static_cast<std::size_t>(sp.nets.moves[mv.second].first)];
      };
      const auto total = static_cast<std::int64_t>(moves.size());
      SeenPoints seen;
      for (std::int64_t b0 = 0; b0 < total; b0 += block) {
        const std::int64_t b1 = std::min(total, b0 + block);
        const auto B = static_cast<std::size_t>(b1 - b0);
        // Depth 1: the paths and their end points' keys.
        std::vector<const BreakPath*> path(B);
        std::vector<VertexKey> key(B);
#pragma omp parallel for schedule(dynamic, 4) num_threads(opt.threads)
        for (std::size_t j = 0; j < B; ++j) {
          const auto& mv = moves[static_cast<std::size_t>(b0) + j];
          path[j] = &shared.at(mv.first).paths[mv.second];
          if (path[j]->steps > 0) key[j] = vertex_key(pot, path[j]->cell, path[j]->x);
        }
        std::vector<std::size_t> first;  // moves whose end point is new this round
        for (std::size_t j = 0; j < B; ++j) {
          if (path[j]->steps == 0) continue;  // the path did not start: no end point
          if (seen.insert(key[j])) first.push_back(j);
          else ++repeats;
        }
        // Each new end point: its packing (the vertex if MS, else the re-jam) and, at depth
        // 2 where it is not a packing, the paths of its own edges but the one back.
        std::vector<Packing> one(first.size());
        std::vector<std::vector<BreakPath>> sub(first.size());
        std::vector<BreakableNetwork> vertex(first.size());
#pragma omp parallel for schedule(dynamic, 2) num_threads(opt.threads)
        for (std::size_t f = 0; f < first.size(); ++f) {
          const std::size_t j = first[f];
          const auto& mv = moves[static_cast<std::size_t>(b0) + j];
          const BreakableNetwork& net = network_of(mv);
          const BreakPath& end = *path[j];
          one[f] = resolve_path_end(pot, net, end, protocols[q].options, analysis, bo);
          if (bo.depth < 2 || end.end != BreakEnd::GapClosed) continue;
          if (one[f].mechanically_stable && std::abs(one[f].phi_j - end.phi) <= 1e-9) continue;  // V is that packing
          const int contact = shared.at(mv.first).nets.moves[mv.second].second;
          vertex[f] = end_vertex_network(net, contact, end);
          const int back = static_cast<int>(vertex[f].backbone.contacts.size()) - 1;
          for (int c = 0; c < back; ++c) sub[f].push_back(follow_floppy_mode(pot, vertex[f], c, bo));
        }
        std::vector<std::pair<std::size_t, std::size_t>> second;  // (f, edge) whose end point is new
        for (std::size_t f = 0; f < first.size(); ++f) {
          paths_followed += static_cast<std::int64_t>(sub[f].size());
          for (std::size_t e = 0; e < sub[f].size(); ++e) {
            if (sub[f][e].steps == 0) continue;
            if (seen.insert(vertex_key(pot, sub[f][e].cell, sub[f][e].x))) second.emplace_back(f, e);
            else ++repeats;
          }
        }
        std::vector<Packing> two(second.size());
#pragma omp parallel for schedule(dynamic, 4) num_threads(opt.threads)
        for (std::size_t t = 0; t < second.size(); ++t) {
          const auto [f, e] = second[t];
          two[t] = resolve_path_end(pot, vertex[f], sub[f][e], protocols[q].options, analysis, bo);
        }
        std::size_t t = 0;
        for (std::size_t f = 0; f < first.size(); ++f) {
          ++jams;
          insert(rec, one[f], q, FoundBy::ContactBreak);
          for (; t < second.size() && second[t].first == f; ++t) {
            ++jams;
            insert(rec, two[t], q, FoundBy::ContactBreak);
          }
        }
      }
      for (const std::size_t s : todo) broken[s] |= bit;
      rec.protocol_kicks[q] = jams;
      rec.kicks += jams;
      cost.protocol_paths[q] = paths_followed;
      cost.protocol_repeats[q] = repeats;
      cost.protocol_cpu_seconds[q] = cpu_seconds() - cpu0;
      cost.protocol_new_classes[q] = cat.distinct() - classes_q;
      cost.protocol_new_states[q] = cat.distinct_polarized() - states_q;
    }
    // 1b. Kicks and restarts. With the cross-protocol rule, a protocol whose part of the
    //     rule held after the last round (f1_q/n_q < EPS with n_q ≥ 1/EPS) pauses: its
    //     estimate is recomputed after this round (classes others find raise it), and it
    //     runs again in the next round if it no longer holds. The rounds then spend their
    //     moves on the protocols that still decide the stop.
    auto satisfied = [&](std::size_t q) {
      if (!cross_protocol_rule || out.rounds.empty()) return false;
      const ExploreRound& last = out.rounds.back();
      if (q >= last.protocol_unseen_mass.size()) return false;
      std::int64_t n = protocols[q].pool_trials ? run.ms_packings : 0;
      for (const ExploreRound& r : out.rounds) n += q < r.protocol_ms_packings.size() ? r.protocol_ms_packings[q] : 0;
      return static_cast<double>(n) * opt.until_complete >= 1.0 && last.protocol_unseen_mass[q] < opt.until_complete;
    };
    for (std::size_t q = 0; q < Q; ++q) {
      if (protocols[q].move == MoveKind::ContactBreak || satisfied(q)) continue;
      const bool restart = protocols[q].move == MoveKind::Restart;
      if (restart && cat.states().empty()) continue;  // the strain is that of the catalog's packings
      const double cpu0 = cpu_seconds();
      const int classes_q = cat.distinct(), states_q = cat.distinct_polarized();
      const int kicks = protocols[q].kicks;
      const auto total = restart ? static_cast<std::int64_t>(kicks) : static_cast<std::int64_t>(kicked.size()) * kicks;
      // Restart t of round r by protocol q: trial r·kicks + t of a seed of its own (the
      // trial phase's streams are Stream(seed, t)).
      const std::uint64_t restart_seed = splitmix64(opt.seed ^ splitmix64(0x7265737461727421ULL + q));  // "restart!"
      for (std::int64_t b0 = 0; b0 < total; b0 += block) {
        const std::int64_t b1 = std::min(total, b0 + block);
        results.assign(static_cast<std::size_t>(b1 - b0), Packing{});
#pragma omp parallel for schedule(dynamic, 4) num_threads(opt.threads)
        for (std::int64_t j = b0; j < b1; ++j) {
          if (restart) {
            results[static_cast<std::size_t>(j - b0)] =
                run_trial(pot, cat.states().front().packing.cell.gamma, protocols[q].options, restart_seed,
                          static_cast<std::int64_t>(round) * kicks + j, analysis);
            continue;
          }
          const std::size_t s = kicked[static_cast<std::size_t>(j / kicks)];
          const int k = static_cast<int>(j % kicks);
          results[static_cast<std::size_t>(j - b0)] = kick_and_rejam(pot, cat.states()[s].packing, protocols[q].options,
                                                                     analysis, opt, protocol_kick_key(round, s, k, q));
        }
        for (Packing& p : results) insert(rec, p, q, restart ? FoundBy::Restart : FoundBy::Kick);
      }
      rec.protocol_kicks[q] = total;
      rec.kicks += total;
      cost.protocol_cpu_seconds[q] = cpu_seconds() - cpu0;
      cost.protocol_new_classes[q] = cat.distinct() - classes_q;
      cost.protocol_new_states[q] = cat.distinct_polarized() - states_q;
    }
    // 2. Symmetry images of the states not imaged yet (those found this round included).
    if (opt.images) {
      const double cpu0 = cpu_seconds();
      std::vector<std::size_t> todo;
      for (std::size_t s = 0; s < cat.states().size(); ++s)
        if (!imaged[s]) todo.push_back(s);
      std::vector<std::vector<Packing>> images(todo.size());
#pragma omp parallel for schedule(dynamic, 4) num_threads(opt.threads)
      for (std::size_t k = 0; k < todo.size(); ++k)
        images[k] = symmetry_images(pot, cat.states()[todo[k]].packing, analysis);
      const int before_images = cat.distinct_polarized();
      for (std::size_t k = 0; k < todo.size(); ++k) {
        imaged[todo[k]] = 1;
        for (Packing& p : images[k]) {
          if (!p.mechanically_stable) continue;
          const auto s = static_cast<std::size_t>(cat.add(std::move(p), kNoTrial, 0));
          grow(s, FoundBy::Image, -1);
          imaged[s] = 1;  // its images are those of the state it came from
        }
      }
      rec.new_images = cat.distinct_polarized() - before_images;
      cost.images_cpu_seconds = cpu_seconds() - cpu0;
    }
    // 3. Re-sort (new states take their place among the classes) and follow the indices.
    const std::vector<int> remap = cat.finalize();
    auto follow = [&](auto& per_state) {
      auto moved = per_state;
      for (std::size_t s = 0; s < per_state.size(); ++s) moved[static_cast<std::size_t>(remap[s])] = per_state[s];
      per_state = std::move(moved);
    };
    follow(out.hits);
    follow(out.found_by);
    follow(out.found_by_protocol);
    for (auto& h : out.protocol_hits) follow(h);
    follow(imaged);
    follow(broken);
    for (auto& t : run.trials)
      if (t.state >= 0) t.state = remap[static_cast<std::size_t>(t.state)];
    rec.states = cat.distinct_polarized();
    rec.classes = cat.distinct();
    rec.new_states = rec.states - states0;
    rec.new_classes = rec.classes - classes0;
    rec.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tr).count();
    // With images, the question is which classes exist (their states follow): count
    // kicks per class. Without, per state.
    auto per_species = [&](const std::vector<std::int64_t>& hits) {
      if (!opt.images) return hits;
      std::vector<std::int64_t> species(cat.classes().size(), 0);
      for (std::size_t s = 0; s < hits.size(); ++s) species[static_cast<std::size_t>(cat.states()[s].class_id)] += hits[s];
      return species;
    };
    if (!cross_protocol_rule) {
      const Richness kicks = richness(per_species(out.hits));
      rec.unseen_mass = kicks.unseen_mass;
      rec.protocol_unseen_mass.assign(Q, kicks.unseen_mass);
      out.closed = static_cast<double>(kicks.sample) * opt.until_complete >= 1.0 && kicks.unseen_mass < opt.until_complete;
    } else {
      out.closed = true;
      rec.unseen_mass = 0;
      for (std::size_t q = 0; q < Q; ++q) {
        if (protocols[q].move == MoveKind::ContactBreak) {
          // Exact closure: the fraction of the states to kick whose moves are still to be made.
          const auto bit = static_cast<std::uint8_t>(1U << q);
          std::int64_t due = 0, pending = 0;
          for (std::size_t s = 0; s < cat.states().size(); ++s) {
            if (opt.images && cat.states()[s].polarization != 0) continue;
            ++due;
            pending += (broken[s] & bit) ? 0 : 1;
          }
          const double u = due > 0 ? static_cast<double>(pending) / static_cast<double>(due) : 0.0;
          rec.protocol_unseen_mass[q] = u;
          out.closed = out.closed && pending == 0;
          continue;
        }
        // Restarts with the trials' protocol are the same random process as the trials:
        // with pool_trials their estimate counts the trials' hits too (docs/methods.md §9).
        std::vector<std::int64_t> hits = out.protocol_hits[q];
        if (protocols[q].pool_trials)
          for (std::size_t st = 0; st < hits.size() && st < cat.states().size(); ++st) hits[st] += cat.states()[st].count;
        const std::vector<std::int64_t> species = per_species(hits);
        std::int64_t n = 0, f1 = 0;
        for (const std::int64_t h : species) {
          n += h;
          f1 += h <= 1 ? 1 : 0;  // reached once by q, or only by trials / other protocols
        }
        const double u = n > 0 ? static_cast<double>(f1) / static_cast<double>(n) : 1.0;
        rec.protocol_unseen_mass[q] = u;
        rec.unseen_mass = std::max(rec.unseen_mass, u);
        out.closed = out.closed && static_cast<double>(n) * opt.until_complete >= 1.0 && u < opt.until_complete;
      }
    }
    out.rounds.push_back(rec);
    out.costs.push_back(cost);
    if (opt.on_round) opt.on_round(rec);
  }
  out.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace

ExploreResult explore(EnumerationResult& run, const Potential& pot, const ProtocolOptions& protocol,
                      const AnalysisOptions& analysis, const ExploreOptions& opt, ExploreResult prior) {
  return explore_impl(run, pot, {ExploreProtocol{"", protocol, opt.kicks, MoveKind::Kick, {}}}, analysis, opt, std::move(prior), false);
}

ExploreResult explore(EnumerationResult& run, const Potential& pot, const std::vector<ExploreProtocol>& protocols,
                      const AnalysisOptions& analysis, const ExploreOptions& opt, ExploreResult prior) {
  return explore_impl(run, pot, protocols, analysis, opt, std::move(prior), true);
}

}  // namespace msfam::sim
