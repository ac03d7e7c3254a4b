#include "io/map_file.hpp"

#include <cmath>
#include <cstring>
#include <iostream>
#include <iterator>
#include <stdexcept>
#include <utility>

#include <fmt/core.h>

#include "io/cli.hpp"
#include "io/h5.hpp"
#include "io/parameters.hpp"

namespace msfam::io {

using cli::UsageError;

sim::TransitionOptions TransitionsSettings::options() const {
  if (!(dgamma > 0 && dgamma <= 0.1)) throw UsageError("--dgamma must be in (0, 0.1]");
  if (!(noise >= 0) || !std::isfinite(noise)) throw UsageError("--noise must be >= 0");
  if (repeats < 1) throw UsageError("--repeats must be >= 1");
  if (repeats > 1 && noise == 0) throw UsageError("--repeats > 1 needs --noise > 0 (the map is deterministic)");
  if (max_new < 0) throw UsageError("--max-new must be >= 0");
  if (!(event_resolution > 0)) throw UsageError("--event-resolution must be > 0");
  sim::TransitionOptions opt;
  try {
    opt.shear = sim::ShearOptions::for_protocol(protocol);
    if (!minimizer.empty()) opt.shear.protocol.set_minimizer(minimizer);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  opt.shear.dgamma = dgamma;
  opt.shear.noise = noise;
  opt.shear.seed = seed;
  opt.shear.event_resolution = event_resolution;
  opt.shear.refine_events = !no_refine;
  opt.shear.continuation = !no_continuation;
  opt.shear.rattler_replacement = !no_rattler_replacement;
  opt.shear.event_driven = !stepping;
  opt.shear.branch.max_step = max_step;
  opt.shear.branch.event_tolerance = event_tolerance;
  opt.shear.branch.min_step = std::min(opt.shear.branch.min_step, event_tolerance);
  opt.shear.branch.first_step = std::min(opt.shear.branch.first_step, max_step);
  opt.shear.jump_offset = jump_offset;
  if (const std::string why = opt.shear.branch.validate(); !why.empty()) throw UsageError(why);
  if (!(jump_offset > 0 && jump_offset <= 1e-2)) throw UsageError("--jump-offset must be in (0, 1e-2]");
  if (const std::string why = opt.shear.validate(); !why.empty()) throw UsageError(why);
  opt.repeats = repeats;
  opt.follow_new = follow_new;
  opt.max_new = max_new;
  opt.start_begin = static_cast<int>(state_begin);
  opt.start_end = static_cast<int>(state_end);
  return opt;
}

nlohmann::json TransitionsSettings::parameters(const CatalogRun& cat, const sim::TransitionOptions& opt) const {
  nlohmann::json params = {{"catalog", catalog},
                           {"n", cat.n},
                           {"alpha", cat.alpha},
                           {"catalog_protocol", cat.protocol},
                           {"dgamma", dgamma},
                           {"protocol", protocol},
                           {"noise", noise},
                           {"repeats", repeats},
                           {"seed", seed},
                           {"follow_new", follow_new},
                           {"max_new", max_new},
                           {"phi_tolerance", opt.phi_tolerance},
                           {"position_tolerance", opt.position_tolerance},
                           {"state_begin", state_begin},
                           {"state_end", state_end}};
  params.update(shear_parameters(opt.shear));
  return params;
}

TransitionsSettings TransitionsSettings::from_parameters(const nlohmann::json& p) {
  TransitionsSettings s;
  try {
    s.catalog = p.at("catalog").get<std::string>();
    s.dgamma = p.at("dgamma").get<double>();
    s.protocol = p.at("protocol").get<std::string>();
    // "gn" is LM on the Gauss-Newton matrix (ProtocolOptions::set_minimizer).
    s.minimizer = p.at("lm_gauss_newton").get<bool>() ? "gn" : p.at("minimizer").get<std::string>();
    s.noise = p.at("noise").get<double>();
    s.repeats = p.at("repeats").get<int>();
    s.seed = p.at("seed").get<std::uint64_t>();
    s.follow_new = p.at("follow_new").get<bool>();
    s.max_new = p.at("max_new").get<int>();
    s.event_resolution = p.at("event_resolution").get<double>();
    s.no_refine = !p.at("refine_events").get<bool>();
    s.no_continuation = !p.at("continuation").get<bool>();
    s.no_rattler_replacement = !p.at("rattler_replacement").get<bool>();
    s.stepping = !p.at("event_driven").get<bool>();
    s.max_step = p.at("max_step").get<double>();
    s.event_tolerance = p.at("event_tolerance").get<double>();
    s.jump_offset = p.at("jump_offset").get<double>();
    s.state_begin = p.at("state_begin").get<std::int64_t>();
    s.state_end = p.at("state_end").get<std::int64_t>();
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("parameters of a transitions run: ") + e.what());
  }
  return s;
}

nlohmann::json without_state_range(nlohmann::json parameters) {
  parameters.erase("state_begin");
  parameters.erase("state_end");
  return parameters;
}

std::string first_difference(const nlohmann::json& a, const nlohmann::json& b) {
  for (const auto& [k, v] : a.items())
    if (!b.contains(k) || b.at(k) != v) return k;
  for (const auto& [k, v] : b.items())
    if (!a.contains(k)) return k;
  return "";
}

// ---------------------------------------------------------------------------------------
// The path table

namespace {

template <class T>
const T& at(const std::vector<T>& v, std::size_t k, const std::string& what) {
  if (k >= v.size()) throw std::runtime_error("path table: " + what + " is too short");
  return v[k];
}

/// The per-path work counters of the event-driven shear (sim::EventPathStats) and their
/// datasets, in file order: the one list that the writer and the reader of the path table use.
constexpr std::pair<const char*, std::int64_t sim::EventPathStats::*> kWorkColumns[] = {
    {"/paths/branch_points", &sim::EventPathStats::branch_points},
    {"/paths/corrections", &sim::EventPathStats::corrections},
    {"/paths/pivots", &sim::EventPathStats::pivots},
    {"/paths/rejams", &sim::EventPathStats::rejams},
    {"/paths/caged_rattler_rejams", &sim::EventPathStats::cage_rejams},
    {"/paths/ambiguous", &sim::EventPathStats::ambiguous},
    {"/paths/landing_junctions", &sim::EventPathStats::landing_junctions},
    {"/paths/stepping_steps", &sim::EventPathStats::stepping},
    {"/paths/fallback_no_branch", &sim::EventPathStats::fallback_no_branch},
    {"/paths/fallback_stuck", &sim::EventPathStats::fallback_stuck},
    {"/paths/fallback_caged_rattler", &sim::EventPathStats::fallback_rattler},
    {"/paths/fallback_burst", &sim::EventPathStats::fallback_burst},
};

}  // namespace

void write_path_table(H5Writer& out, int n, const std::vector<StoredPath>& paths) {
  std::vector<std::int64_t> p_start, p_rep, p_dest, p_ms, p_steps, p_notms, p_rec, p_nev;
  std::vector<double> p_phi0, p_phi1, p_sec;
  std::vector<std::vector<std::int64_t>> work(std::size(kWorkColumns));
  std::vector<std::int64_t> e_path, e_type, e_lost, e_gained, e_viol, e_rejammed, e_cause;
  std::vector<double> e_gamma, e_lo, e_hi, e_pb, e_pa, e_pob, e_disp;
  std::vector<std::int64_t> c_event, c_change, c_i, c_j, c_m, c_n;  // as in trajectory files
  std::vector<double> s_L, s_gamma, s_x, f_L, f_gamma, f_x;
  const auto coords = static_cast<std::size_t>(2 * n);
  for (std::size_t k = 0; k < paths.size(); ++k) {
    const sim::PathOutcome& o = paths[k].outcome;
    p_start.push_back(o.start);
    p_rep.push_back(o.repeat);
    p_dest.push_back(o.dest);
    p_ms.push_back(o.ms_end);
    p_steps.push_back(o.steps);
    p_notms.push_back(o.not_ms_steps);
    p_rec.push_back(o.recoveries);
    p_nev.push_back(static_cast<std::int64_t>(o.events.size()));
    p_phi0.push_back(o.phi_start);
    p_phi1.push_back(o.phi_end);
    p_sec.push_back(o.seconds);
    for (std::size_t c = 0; c < work.size(); ++c) work[c].push_back(o.work.*kWorkColumns[c].second);
    for (const auto& e : o.events) {
      e_path.push_back(static_cast<std::int64_t>(k));
      e_type.push_back(static_cast<std::int64_t>(e.type));
      e_gamma.push_back(e.gamma());
      e_lo.push_back(e.gamma_lo);
      e_hi.push_back(e.gamma_hi);
      e_pb.push_back(e.phi_before);
      e_pa.push_back(e.phi_after);
      e_pob.push_back(e.phi_old_branch);
      e_disp.push_back(e.displacement);
      e_lost.push_back(static_cast<std::int64_t>(e.lost.size()));
      e_gained.push_back(static_cast<std::int64_t>(e.gained.size()));
      e_viol.push_back(e.phi_violation);
      e_rejammed.push_back(e.rejammed);
      e_cause.push_back(static_cast<std::int64_t>(e.cause));
      for (int change : {-1, 1})
        for (const auto& c : change < 0 ? e.lost : e.gained) {
          c_event.push_back(static_cast<std::int64_t>(e_path.size()) - 1);
          c_change.push_back(change);
          c_i.push_back(c.i);
          c_j.push_back(c.j);
          c_m.push_back(c.m);
          c_n.push_back(c.n);
        }
    }
    const StoredPath& sp = paths[k];
    if (sp.start_x.size() != static_cast<Eigen::Index>(coords) || o.end_x.size() != static_cast<Eigen::Index>(coords))
      throw std::runtime_error(fmt::format("path {}: start or end configuration has not {} coordinates", k, coords));
    s_L.push_back(sp.start_cell.L);
    s_gamma.push_back(sp.start_cell.gamma);
    f_L.push_back(o.end_cell.L);
    f_gamma.push_back(o.end_cell.gamma);
    for (std::size_t i = 0; i < coords; ++i) {
      s_x.push_back(sp.start_x[static_cast<Eigen::Index>(i)]);
      f_x.push_back(o.end_x[static_cast<Eigen::Index>(i)]);
    }
  }
  out.write("/paths/start", p_start);
  out.write("/paths/repeat", p_rep);
  out.write("/paths/dest", p_dest);
  out.write("/paths/ms_end", p_ms);
  out.write("/paths/steps", p_steps);
  out.write("/paths/not_ms_steps", p_notms);
  out.write("/paths/recoveries", p_rec);
  out.write("/paths/events", p_nev);
  out.write("/paths/phi_start", p_phi0);
  out.write("/paths/phi_end", p_phi1);
  out.write("/paths/seconds", p_sec);
  out.write("/events/path", e_path);
  out.write("/events/type", e_type);
  out.write("/events/gamma", e_gamma);
  out.write("/events/gamma_lo", e_lo);
  out.write("/events/gamma_hi", e_hi);
  out.write("/events/phi_before", e_pb);
  out.write("/events/phi_after", e_pa);
  out.write("/events/phi_old_branch", e_pob);
  out.write("/events/displacement", e_disp);
  out.write("/events/lost", e_lost);
  out.write("/events/gained", e_gained);
  out.write("/events/phi_violation", e_viol);
  out.write("/events/rejammed", e_rejammed);
  out.write("/events/cause", e_cause);
  for (std::size_t c = 0; c < work.size(); ++c) out.write(kWorkColumns[c].first, work[c]);
  out.write("/events/contacts/event", c_event);
  out.write("/events/contacts/change", c_change);
  out.write("/events/contacts/i", c_i);
  out.write("/events/contacts/j", c_j);
  out.write("/events/contacts/m", c_m);
  out.write("/events/contacts/n", c_n);
  const auto P = static_cast<hsize_t>(paths.size());
  out.write("/path_states/start_box_length", s_L);
  out.write("/path_states/start_gamma", s_gamma);
  out.write("/path_states/start_positions", s_x, {P, static_cast<hsize_t>(n), 2});
  out.write("/path_states/end_box_length", f_L);
  out.write("/path_states/end_gamma", f_gamma);
  out.write("/path_states/end_positions", f_x, {P, static_cast<hsize_t>(n), 2});
}

std::vector<StoredPath> read_path_table(const H5Reader& in, int n) {
  auto ints = [&](const char* name) { return in.read_int(name).data; };
  auto reals = [&](const char* name) { return in.read_double(name).data; };
  const auto p_start = ints("/paths/start"), p_rep = ints("/paths/repeat"), p_dest = ints("/paths/dest"),
             p_ms = ints("/paths/ms_end"), p_steps = ints("/paths/steps"), p_notms = ints("/paths/not_ms_steps"),
             p_rec = ints("/paths/recoveries"), p_nev = ints("/paths/events");
  const auto p_phi0 = reals("/paths/phi_start"), p_phi1 = reals("/paths/phi_end"), p_sec = reals("/paths/seconds");
  std::vector<std::vector<std::int64_t>> work;
  // a counter added after a file was written reads as zeros (data/schema/map.md)
  for (const auto& [name, member] : kWorkColumns)
    work.push_back(in.exists(name) ? ints(name) : std::vector<std::int64_t>(p_start.size(), 0));
  const auto e_path = ints("/events/path"), e_type = ints("/events/type"), e_lost = ints("/events/lost"),
             e_gained = ints("/events/gained"), e_viol = ints("/events/phi_violation"),
             e_rejammed = ints("/events/rejammed"), e_cause = ints("/events/cause");
  const auto e_lo = reals("/events/gamma_lo"), e_hi = reals("/events/gamma_hi"), e_pb = reals("/events/phi_before"),
             e_pa = reals("/events/phi_after"), e_pob = reals("/events/phi_old_branch"),
             e_disp = reals("/events/displacement");
  const auto c_event = ints("/events/contacts/event"), c_change = ints("/events/contacts/change"),
             c_i = ints("/events/contacts/i"), c_j = ints("/events/contacts/j"), c_m = ints("/events/contacts/m"),
             c_n = ints("/events/contacts/n");
  const auto s_L = reals("/path_states/start_box_length"), s_gamma = reals("/path_states/start_gamma"),
             s_x = reals("/path_states/start_positions"), f_L = reals("/path_states/end_box_length"),
             f_gamma = reals("/path_states/end_gamma"), f_x = reals("/path_states/end_positions");
  const std::size_t P = p_start.size();
  const auto coords = static_cast<std::size_t>(2 * n);
  if (s_x.size() != P * coords || f_x.size() != P * coords)
    throw std::runtime_error(in.path() + ": /path_states positions do not have " + std::to_string(P) + " x " +
                             std::to_string(n) + " x 2 entries");
  std::vector<StoredPath> paths(P);
  for (std::size_t k = 0; k < P; ++k) {
    sim::PathOutcome& o = paths[k].outcome;
    o.start = static_cast<int>(p_start[k]);
    o.repeat = static_cast<int>(at(p_rep, k, "/paths/repeat"));
    o.dest = static_cast<int>(at(p_dest, k, "/paths/dest"));
    o.ms_end = at(p_ms, k, "/paths/ms_end") != 0;
    o.steps = at(p_steps, k, "/paths/steps");
    o.not_ms_steps = at(p_notms, k, "/paths/not_ms_steps");
    o.recoveries = at(p_rec, k, "/paths/recoveries");
    o.phi_start = at(p_phi0, k, "/paths/phi_start");
    o.phi_end = at(p_phi1, k, "/paths/phi_end");
    o.seconds = at(p_sec, k, "/paths/seconds");
    for (std::size_t c = 0; c < work.size(); ++c)
      o.work.*kWorkColumns[c].second = at(work[c], k, kWorkColumns[c].first);
    o.end_cell = {at(f_L, k, "/path_states/end_box_length"), at(f_gamma, k, "/path_states/end_gamma")};
    o.end_x = Eigen::Map<const sim::Vec>(f_x.data() + k * coords, static_cast<Eigen::Index>(coords));
    paths[k].start_cell = {at(s_L, k, "/path_states/start_box_length"), at(s_gamma, k, "/path_states/start_gamma")};
    paths[k].start_x = Eigen::Map<const sim::Vec>(s_x.data() + k * coords, static_cast<Eigen::Index>(coords));
    o.events.reserve(static_cast<std::size_t>(at(p_nev, k, "/paths/events")));
  }
  std::vector<sim::ShearEvent> events(e_path.size());
  for (std::size_t r = 0; r < c_event.size(); ++r) {
    const auto e = static_cast<std::size_t>(c_event[r]);
    if (e >= events.size()) throw std::runtime_error(in.path() + ": /events/contacts/event[" + std::to_string(r) + "] is out of range");
    const sim::LabeledContact c{static_cast<int>(at(c_i, r, "/events/contacts/i")), static_cast<int>(at(c_j, r, "/events/contacts/j")),
                                static_cast<int>(at(c_m, r, "/events/contacts/m")), static_cast<int>(at(c_n, r, "/events/contacts/n"))};
    (at(c_change, r, "/events/contacts/change") < 0 ? events[e].lost : events[e].gained).push_back(c);
  }
  for (std::size_t e = 0; e < e_path.size(); ++e) {
    const auto k = static_cast<std::size_t>(e_path[e]);
    if (k >= P) throw std::runtime_error(in.path() + ": /events/path[" + std::to_string(e) + "] is out of range");
    sim::ShearEvent& ev = events[e];
    ev.type = static_cast<sim::EventType>(at(e_type, e, "/events/type"));
    ev.gamma_lo = at(e_lo, e, "/events/gamma_lo");
    ev.gamma_hi = at(e_hi, e, "/events/gamma_hi");
    ev.phi_before = at(e_pb, e, "/events/phi_before");
    ev.phi_after = at(e_pa, e, "/events/phi_after");
    ev.phi_old_branch = at(e_pob, e, "/events/phi_old_branch");
    ev.displacement = at(e_disp, e, "/events/displacement");
    if (static_cast<std::int64_t>(ev.lost.size()) != at(e_lost, e, "/events/lost") ||
        static_cast<std::int64_t>(ev.gained.size()) != at(e_gained, e, "/events/gained"))
      throw std::runtime_error(in.path() + ": /events/contacts do not match /events/lost, /events/gained at event " + std::to_string(e));
    ev.phi_violation = at(e_viol, e, "/events/phi_violation") != 0;
    ev.rejammed = at(e_rejammed, e, "/events/rejammed") != 0;
    ev.cause = static_cast<sim::BranchEnd>(at(e_cause, e, "/events/cause"));
    paths[k].outcome.events.push_back(std::move(ev));
  }
  for (std::size_t k = 0; k < P; ++k)
    if (static_cast<std::int64_t>(paths[k].outcome.events.size()) != p_nev[k])
      throw std::runtime_error(in.path() + ": /paths/events[" + std::to_string(k) + "] does not match /events/path");
  return paths;
}

// ---------------------------------------------------------------------------------------
// Finished paths

FinishedPaths::Key FinishedPaths::key(const sim::Cell& cell, const sim::Vec& x, int state, int repeat) const {
  std::vector<std::uint64_t> bits(static_cast<std::size_t>(x.size()) + 2);
  std::memcpy(&bits[0], &cell.L, sizeof(double));
  std::memcpy(&bits[1], &cell.gamma, sizeof(double));
  std::memcpy(bits.data() + 2, x.data(), sizeof(double) * static_cast<std::size_t>(x.size()));
  return {noisy_ ? state : -1, repeat, std::move(bits)};
}

void FinishedPaths::add(StoredPath path) {
  Key k = key(path.start_cell, path.start_x, path.outcome.start, path.outcome.repeat);
  paths_.emplace(std::move(k), std::move(path.outcome));
}

const sim::PathOutcome* FinishedPaths::find(const sim::Packing& start, int state, int repeat) const {
  const auto it = paths_.find(key(start.cell, start.x, state, repeat));
  return it == paths_.end() ? nullptr : &it->second;
}

// ---------------------------------------------------------------------------------------
// Map files and checkpoints

void write_map_file(const std::string& path, const nlohmann::json& parameters, int n,
                    const sim::TransitionResult& res, const TransitionsSettings& settings) {
  const int K = static_cast<int>(res.states.size());
  H5Writer out(path);
  cli::write_provenance(out, "transitions", parameters);
  // the /map group and its attributes: the one writer of that part of the format
  graph::TransitionMap map;
  map.n = n;
  map.catalog_states = res.catalog_states;
  map.repeats = settings.repeats;
  map.dest.assign(res.dest.begin(), res.dest.end());
  for (const auto& s : res.states) map.phi_j.push_back(s.packing.phi_j);
  map.transitions.states = K;
  for (const auto& c : res.transitions) {
    map.transitions.from.push_back(c.from);
    map.transitions.to.push_back(c.to);
    map.transitions.count.push_back(c.count);
  }
  write_transition_map(out, map);
  out.attr("/", "new_states", static_cast<std::int64_t>(res.new_states()));
  out.attr("/", "dgamma", settings.dgamma);
  out.attr("/", "noise", settings.noise);
  out.attr("/", "protocol", settings.protocol);
  out.attr("/", "seconds", res.seconds);
  // new states: positions at γ = 0 (mapped back from γ = 1)
  {
    std::vector<double> pos, posj, box, boxj;
    std::vector<std::int64_t> from, bb;
    std::vector<std::uint8_t> ratt;
    for (int k = res.catalog_states; k < K; ++k) {
      const auto& p = res.states[static_cast<std::size_t>(k)].packing;
      for (int i = 0; i < 2 * n; ++i) pos.push_back(p.x[i]);
      for (int i = 0; i < 2 * n; ++i) posj.push_back(p.x_jam[i]);
      box.push_back(p.cell.L);
      boxj.push_back(p.jam_cell.L);
      from.push_back(res.states[static_cast<std::size_t>(k)].found_from);
      bb.push_back(p.backbone_size);
      ratt.insert(ratt.end(), p.rattler.begin(), p.rattler.end());
    }
    const auto nn = static_cast<hsize_t>(K - res.catalog_states);
    out.write("/new_states/positions", pos, {nn, static_cast<hsize_t>(n), 2});
    out.write("/new_states/positions_jamming", posj, {nn, static_cast<hsize_t>(n), 2});
    out.write("/new_states/box_length", box);
    out.write("/new_states/box_length_jamming", boxj);
    out.write("/new_states/found_from", from);
    out.write("/new_states/backbone_size", bb);
    out.write("/new_states/rattler", ratt, {nn, static_cast<hsize_t>(n)});
  }
  // one row per (start, repeat) path, and the events along them
  std::vector<StoredPath> rows;
  rows.reserve(res.paths.size());
  for (const auto& o : res.paths) {
    const sim::Packing& start = res.states[static_cast<std::size_t>(o.start)].packing;
    rows.push_back({o, start.cell, start.x});
  }
  write_path_table(out, n, rows);
  out.commit();
}

void write_checkpoint(const std::string& path, const nlohmann::json& parameters, int n,
                      const std::vector<StoredPath>& paths) {
  H5Writer out(path);
  cli::write_provenance(out, "transitions-checkpoint", parameters);
  out.attr("/", "n", static_cast<std::int64_t>(n));
  write_path_table(out, n, paths);
  out.commit();
}

Checkpoint read_checkpoint(const std::string& path) {
  const H5Reader in(path);
  const std::string stage = in.has_attr("/", "stage") ? in.attr_string("/", "stage") : "";
  if (stage != "transitions-checkpoint" && stage != "transitions")
    throw std::runtime_error(path + " is neither a transitions checkpoint nor a map");
  if (stage == "transitions" && !in.exists("/path_states"))
    throw std::runtime_error(path + " is a map without /path_states (written before checkpoints existed)");
  Checkpoint c;
  c.parameters = nlohmann::json::parse(in.attr_string("/", "parameters"));
  c.paths = read_path_table(in, static_cast<int>(in.attr_int("/", "n")));
  return c;
}

// ---------------------------------------------------------------------------------------
// Summaries

namespace {
struct EventTally {
  std::int64_t jumps = 0, kinks = 0, continuous = 0, violations = 0, not_ms_end = 0, unidentified = 0;
  sim::EventPathStats work;
};
EventTally tally(const sim::TransitionResult& res) {
  EventTally t;
  for (const auto& o : res.paths) {
    t.work += o.work;
    if (!o.ms_end) ++t.not_ms_end;
    else if (o.dest < 0) ++t.unidentified;
    for (const auto& e : o.events) {
      t.jumps += e.type == sim::EventType::Jump;
      t.kinks += e.type == sim::EventType::Kink;
      t.continuous += e.type == sim::EventType::Continuous;
      t.violations += e.phi_violation;
    }
  }
  return t;
}
}  // namespace

nlohmann::json map_summary(const sim::TransitionResult& res, int n, const TransitionsSettings& settings,
                           bool event_driven) {
  const EventTally t = tally(res);
  return {{"n", n},
          {"states", res.catalog_states},
          {"total_states", res.states.size()},
          {"new_states", res.new_states()},
          {"seconds", res.seconds},
          {"map", res.dest},
          {"repeats", settings.repeats},
          {"transitions", res.transitions.size()},
          {"jumps", t.jumps},
          {"kinks", t.kinks},
          {"continuous", t.continuous},
          {"jump_phi_violations", t.violations},
          {"event_driven", event_driven},
          {"branch_points", t.work.branch_points},
          {"corrections", t.work.corrections},
          {"pivots", t.work.pivots},
          {"rejams", t.work.rejams},
          {"caged_rattler_rejams", t.work.cage_rejams},
          {"ambiguous_pivots", t.work.ambiguous},
          {"landing_junctions", t.work.landing_junctions},
          {"stepping_steps", t.work.stepping},
          {"fallbacks", {{"no_branch", t.work.fallback_no_branch},
                         {"stuck", t.work.fallback_stuck},
                         {"caged_rattler", t.work.fallback_rattler},
                         {"burst", t.work.fallback_burst}}},
          {"not_ms_at_end", t.not_ms_end},
          {"unidentified", t.unidentified},
          {"protocol", settings.protocol},
          {"dgamma", settings.dgamma},
          {"noise", settings.noise},
          {"seed", settings.seed},
          {"state_begin", settings.state_begin},
          {"state_end", settings.state_end},
          {"paths", res.paths.size()}};
}

void print_map_table(const sim::TransitionResult& res, int n, const TransitionsSettings& settings) {
  const EventTally t = tally(res);
  const double paths = static_cast<double>(res.paths.size());
  std::cout << fmt::format(
      "N = {}  catalog states {}  new states {}  dgamma {}  protocol {}  {:.2f} s\n"
      "per path: {:.2f} jumps, {:.2f} kinks, {:.2f} other continuous changes; "
      "{} jumps lowered phi_J; {} paths not MS at gamma=1\n",
      n, res.catalog_states, res.new_states(), settings.dgamma, settings.protocol, res.seconds, t.jumps / paths,
      t.kinks / paths, t.continuous / paths, t.violations, t.not_ms_end);
  for (std::size_t s = 0; s < res.states.size(); ++s)
    std::cout << fmt::format("{:>4} -> {:>4}   phi_J {:.12f}\n", s, res.dest[s], res.states[s].packing.phi_j);
}

// ---- the /map group alone, as `msfam orbits` reads it -------------------------------

namespace {
std::vector<std::int64_t> map_ints_1d(const H5Reader& in, const std::string& path) {
  auto a = in.read_int(path);
  if (a.dims.size() != 1)
    throw InputError(in.path() + ": " + path + " must be one-dimensional");
  return std::move(a.data);
}
}  // namespace

MapSlice read_map_slice(const std::string& path) {
  const H5Reader in(path);
  MapSlice slice;
  slice.stage = in.has_attr("/", "stage") ? in.attr_string("/", "stage") : "";
  if (slice.stage != "transitions") return slice;
  slice.parameters = nlohmann::json::parse(in.attr_string("/", "parameters"));
  slice.paths = read_path_table(in, static_cast<int>(in.attr_int("/", "n")));
  return slice;
}

graph::TransitionMap read_transition_map(const std::string& path) {
  const H5Reader in(path);
  graph::TransitionMap m;
  m.dest = map_ints_1d(in, "/map/dest");
  auto phi = in.read_double("/map/phi_j");
  if (phi.dims.size() != 1)
    throw InputError(path + ": /map/phi_j must be one-dimensional");
  m.phi_j = std::move(phi.data);
  in.expect_open_interval("/map/phi_j", m.phi_j, 0, 1);  // φ_J of MS states
  m.n = in.attr_int("/", "n");
  const std::int64_t k = in.attr_int("/", "states");
  if (k != static_cast<std::int64_t>(m.dest.size()))
    throw InputError(path + ": attribute states = " + std::to_string(k) +
                             " but /map/dest has " + std::to_string(m.dest.size()) + " entries");
  m.catalog_states = in.attr_int("/", "catalog_states");
  // A slice of a map (`transitions --state-range`) leaves the other starts unknown (-1):
  // not a map to analyse until `msfam merge` has joined the slices.
  if (in.has_attr("/", "parameters")) {
    const auto p = nlohmann::json::parse(in.attr_string("/", "parameters"), nullptr, false);
    if (p.is_object() && p.contains("state_begin") && p.contains("state_end") &&
        (p["state_begin"] != 0 || p["state_end"] != m.catalog_states))
      throw std::runtime_error(path + " is a slice of a map (catalog states [" + p["state_begin"].dump() + ", " +
                               p["state_end"].dump() + ") of " + std::to_string(m.catalog_states) +
                               "): merge the slices first (msfam merge)");
  }
  m.repeats = in.attr_int("/", "repeats");
  m.transitions.states = k;
  if (in.exists("/map/transitions")) {
    m.transitions.from = map_ints_1d(in, "/map/transitions/from");
    m.transitions.to = map_ints_1d(in, "/map/transitions/to");
    m.transitions.count = map_ints_1d(in, "/map/transitions/count");
  }
  try {
    m.validate(path);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  return m;
}

void write_transition_map(H5Writer& out, const graph::TransitionMap& map) {
  out.write("/map/dest", map.dest);
  out.write("/map/phi_j", map.phi_j);
  out.write("/map/transitions/from", map.transitions.from);
  out.write("/map/transitions/to", map.transitions.to);
  out.write("/map/transitions/count", map.transitions.count);
  out.attr("/", "n", map.n);
  out.attr("/", "states", map.states());
  out.attr("/", "catalog_states", map.catalog_states);
  out.attr("/", "repeats", map.repeats);
}

}  // namespace msfam::io
