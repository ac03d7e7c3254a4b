#include "io/catalog_file.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "io/cli.hpp"
#include "io/h5.hpp"

namespace msfam::io {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// /packings/explore_hits, /packings/found_by and the /explore round table.
void write_exploration(H5Writer& out, const sim::ExploreResult& x) {
  std::vector<std::uint8_t> found_by;
  for (const sim::FoundBy f : x.found_by) found_by.push_back(static_cast<std::uint8_t>(f));
  out.write("/packings/explore_hits", x.hits);
  out.write("/packings/found_by", found_by);
  std::vector<std::int64_t> round, kicks, ms, evaluations, new_states, new_classes, new_images, states, classes;
  std::vector<double> seconds, unseen;
  for (const auto& r : x.rounds) {
    unseen.push_back(r.unseen_mass);
    round.push_back(r.round);
    kicks.push_back(r.kicks);
    ms.push_back(r.ms_packings);
    evaluations.push_back(r.evaluations);
    new_states.push_back(r.new_states);
    new_classes.push_back(r.new_classes);
    new_images.push_back(r.new_images);
    states.push_back(r.states);
    classes.push_back(r.classes);
    seconds.push_back(r.seconds);
  }
  out.write("/explore/round", round);
  out.write("/explore/kicks", kicks);
  out.write("/explore/ms_packings", ms);
  out.write("/explore/evaluations", evaluations);
  out.write("/explore/new_states", new_states);
  out.write("/explore/new_classes", new_classes);
  out.write("/explore/new_images", new_images);
  out.write("/explore/states", states);
  out.write("/explore/classes", classes);
  out.write("/explore/seconds", seconds);
  out.write("/explore/unseen_mass", unseen);
  out.attr("/", "explore_closed", static_cast<std::int64_t>(x.closed ? 1 : 0));
  out.attr("/", "explore_seconds", x.seconds);
  out.attr("/", "states_before_exploration", static_cast<std::int64_t>(x.states_before));
  out.attr("/", "classes_before_exploration", static_cast<std::int64_t>(x.classes_before));
  out.attr("/", "states_found_by_trials", x.states_found(sim::FoundBy::Trial));
  out.attr("/", "states_found_by_kicks", x.states_found(sim::FoundBy::Kick));
  out.attr("/", "states_found_as_images", x.states_found(sim::FoundBy::Image));
  out.attr("/", "states_found_by_contact_breaking", x.states_found(sim::FoundBy::ContactBreak));
  out.attr("/", "states_found_by_restarts", x.states_found(sim::FoundBy::Restart));
  // Per re-jam protocol (explorations with several protocols; one for `explore`).
  const auto Q = static_cast<hsize_t>(x.protocol_hits.size());
  if (Q > 0) {
    const auto K = static_cast<hsize_t>(x.hits.size());
    std::vector<std::int64_t> ph, pk, pm;
    std::vector<double> pu;
    for (const auto& h : x.protocol_hits) ph.insert(ph.end(), h.begin(), h.end());
    for (const auto& r : x.rounds)
      for (hsize_t q = 0; q < Q; ++q) {
        pk.push_back(q < r.protocol_kicks.size() ? r.protocol_kicks[q] : 0);
        pm.push_back(q < r.protocol_ms_packings.size() ? r.protocol_ms_packings[q] : 0);
        pu.push_back(q < r.protocol_unseen_mass.size() ? r.protocol_unseen_mass[q] : kNaN);
      }
    const auto R = static_cast<hsize_t>(x.rounds.size());
    out.write("/explore/protocol_hits", ph, {Q, K});
    out.write("/explore/protocol_kicks", pk, {R, Q});
    out.write("/explore/protocol_ms_packings", pm, {R, Q});
    out.write("/explore/protocol_unseen_mass", pu, {R, Q});
    std::vector<std::int64_t> fbp(x.found_by_protocol.begin(), x.found_by_protocol.end());
    fbp.resize(x.hits.size(), -1);
    out.write("/packings/found_by_protocol", fbp);
    std::vector<std::string> names = x.protocols;
    names.resize(Q);
    out.write_strings("/explore/protocols", names);
  }
  // per-packing flags of the exploration, padded with 0 to every packing
  auto write_flags = [&](const char* name, std::vector<std::uint8_t> flags) {
    if (flags.empty()) return;
    flags.resize(x.hits.size(), 0);
    out.write(name, flags);
  };
  write_flags("/packings/imaged", x.imaged);
  write_flags("/packings/broken", x.broken);
}
/// /audit (sim/audit.hpp): per state and the counts as root attributes.
void write_audit(H5Writer& out, const CatalogRun& run) {
  const CatalogAudit a = audit_catalog(run);
  std::vector<std::int64_t> excess;
  std::vector<double> gap, force, balance, load, margin;
  std::vector<std::uint8_t> flags;
  for (const auto& s : a.states) {
    excess.push_back(s.excess);
    gap.push_back(s.min_gap);
    force.push_back(s.min_force);
    balance.push_back(s.balance_residual);
    load.push_back(s.rattler_load);
    margin.push_back(s.ms_margin);
    flags.push_back(static_cast<std::uint8_t>((s.near_gap ? 1 : 0) | (s.near_force ? 2 : 0) | (s.near_ms ? 4 : 0) |
                                              (s.loaded_rattler ? 8 : 0) | (s.hypostatic ? 16 : 0) |
                                              (s.unbalanced ? 32 : 0)));
  }
  out.write("/audit/excess_contacts", excess);
  out.write("/audit/min_gap", gap);
  out.write("/audit/min_force", force);
  out.write("/audit/balance_residual", balance);
  out.write("/audit/rattler_load", load);
  out.write("/audit/ms_margin", margin);
  out.write("/audit/flags", flags);
  const sim::AuditSummary& m = a.summary;
  for (const auto& [name, v] : {std::pair{"isostatic", m.isostatic}, {"hyperstatic", m.hyperstatic}, {"hypostatic", m.hypostatic},
                                {"unbalanced", m.unbalanced}, {"near", m.near}, {"near_gap", m.near_gap},
                                {"near_force", m.near_force}, {"near_ms", m.near_ms}, {"loaded_rattler", m.loaded_rattler}})
    out.attr("/", std::string("audit_") + name, static_cast<std::int64_t>(v));
  out.attr("/", "audit_min_gap", m.min_gap);
  out.attr("/", "audit_min_force", m.min_force);
  out.attr("/", "audit_min_ms_margin", m.min_ms_margin);
  out.attr("/", "audit_max_rattler_load", m.max_rattler_load);
  out.attr("/", "audit_max_balance_residual", m.max_balance_residual);
}
}  // namespace

CatalogAudit audit_catalog(const CatalogRun& run) {
  CatalogAudit a;
  const auto& states = run.result.catalog.states();
  if (states.empty()) return a;
  const sim::Potential pot(sim::Disks{states.front().packing.diameter}, sim::PairLaw{run.alpha});
  sim::AuditOptions opt;
  opt.ms_threshold = run.parameters.value("ms_threshold", opt.ms_threshold);
  for (const auto& s : states) {
    a.states.push_back(sim::audit_state(pot, s.packing, opt));
    a.summary.add(a.states.back());
  }
  return a;
}

nlohmann::json audit_json(const sim::AuditSummary& m) {
  auto finite = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"states", m.states},         {"isostatic", m.isostatic},   {"hyperstatic", m.hyperstatic},
          {"hypostatic", m.hypostatic}, {"unbalanced", m.unbalanced}, {"near", m.near},
          {"near_gap", m.near_gap},     {"near_force", m.near_force}, {"near_ms", m.near_ms},
          {"loaded_rattler", m.loaded_rattler}, {"min_gap", finite(m.min_gap)}, {"min_force", finite(m.min_force)},
          {"min_ms_margin", finite(m.min_ms_margin)}, {"max_rattler_load", finite(m.max_rattler_load)},
          {"max_balance_residual", finite(m.max_balance_residual)}};
}

void write_catalog(const std::string& path, const std::string& stage, const CatalogRun& run) {
  H5Writer out(path);
  write_catalog(out, stage, run);
  out.commit();
}

void write_catalog(H5Writer& out, const std::string& stage, const CatalogRun& run) {
  const auto& cat = run.result.catalog;
  const auto& states = cat.states();
  const auto K = static_cast<hsize_t>(states.size());
  const int n = run.n;
  const auto N = static_cast<hsize_t>(n);
  std::vector<double> positions, positions_jam, diameters, box, box_jam, gamma, phi_j, phi_p,
      energy, fingerprint, jam_residual, lambda_max;
  std::vector<std::int64_t> count, first_trial, class_id, polarization, backbone, n_contacts;
  std::vector<std::uint8_t> rattler, uncertain;
  std::vector<double> spread, nearest;
  std::vector<std::int64_t> c_packing, c_i, c_j, c_m, c_n;
  std::vector<double> c_force;
  for (std::size_t k = 0; k < states.size(); ++k) {
    const auto& s = states[k];
    const auto& p = s.packing;
    for (int i = 0; i < 2 * n; ++i) positions.push_back(p.x[i]);
    for (int i = 0; i < 2 * n; ++i) positions_jam.push_back(p.x_jam[i]);
    diameters.insert(diameters.end(), p.diameter.begin(), p.diameter.end());
    box.push_back(p.cell.L);
    box_jam.push_back(p.jam_cell.L);
    gamma.push_back(p.cell.gamma);
    phi_j.push_back(p.phi_j);
    phi_p.push_back(p.phi_protocol);
    energy.push_back(p.energy_per_particle);
    jam_residual.push_back(p.jam_residual);
    lambda_max.push_back(p.stability.lambda_max);
    for (int i = 0; i < 2 * n; ++i)
      fingerprint.push_back(i < p.fingerprint.size() ? p.fingerprint[i] : kNaN);
    count.push_back(s.count);
    first_trial.push_back(s.first_trial == sim::kNoTrial ? -1 : s.first_trial);
    class_id.push_back(s.class_id);
    polarization.push_back(s.polarization);
    backbone.push_back(p.backbone_size);
    n_contacts.push_back(static_cast<std::int64_t>(p.contacts.size()));
    rattler.insert(rattler.end(), p.rattler.begin(), p.rattler.end());
    uncertain.push_back(s.uncertain ? 1 : 0);
    spread.push_back(s.fingerprint_spread);
    nearest.push_back(s.nearest_class);
    for (std::size_t c = 0; c < p.contacts.size(); ++c) {
      c_packing.push_back(static_cast<std::int64_t>(k));
      c_i.push_back(p.contacts[c].i);
      c_j.push_back(p.contacts[c].j);
      c_m.push_back(p.contacts[c].m);
      c_n.push_back(p.contacts[c].n);
      c_force.push_back(c < p.forces.size() ? p.forces[c] : kNaN);
    }
  }
  out.write("/packings/positions", positions, {K, N, 2});
  out.write("/packings/positions_jamming", positions_jam, {K, N, 2});
  out.write("/packings/diameters", diameters, {K, N});
  out.write("/packings/box_length", box, {K});
  out.write("/packings/box_length_jamming", box_jam, {K});
  out.write("/packings/gamma", gamma, {K});
  out.write("/packings/phi_j", phi_j, {K});
  out.write("/packings/phi_protocol", phi_p, {K});
  out.write("/packings/energy_per_particle", energy, {K});
  out.write("/packings/jamming_residual", jam_residual, {K});
  out.write("/packings/lambda_max", lambda_max, {K});
  out.write("/packings/fingerprint", fingerprint, {K, 2 * N});
  out.write("/packings/count", count, {K});
  out.write("/packings/first_trial", first_trial, {K});
  out.write("/packings/eigen_class", class_id, {K});
  out.write("/packings/polarization", polarization, {K});
  out.write("/packings/backbone_size", backbone, {K});
  out.write("/packings/n_contacts", n_contacts, {K});
  out.write("/packings/rattler", rattler, {K, N});
  out.write("/packings/uncertain", uncertain, {K});
  out.write("/packings/fingerprint_spread", spread, {K});
  out.write("/packings/nearest_class_distance", nearest, {K});
  out.write("/contacts/packing", c_packing);
  out.write("/contacts/i", c_i);
  out.write("/contacts/j", c_j);
  out.write("/contacts/m", c_m);
  out.write("/contacts/n", c_n);
  out.write("/contacts/force", c_force);
  std::vector<std::int64_t> cls_count, cls_states, cls_pred, cls_rep;
  for (const auto& c : cat.classes()) {
    cls_count.push_back(c.count);
    cls_states.push_back(static_cast<std::int64_t>(c.states.size()));
    cls_pred.push_back(c.predicted_states);
    cls_rep.push_back(c.states.front());
  }
  out.write("/classes/count", cls_count);
  out.write("/classes/states", cls_states);
  out.write("/classes/predicted_states", cls_pred);
  out.write("/classes/representative", cls_rep);
  std::vector<std::int64_t> t_trial, t_state, t_min, t_eval, t_hess, t_rec;
  std::vector<double> t_bias;
  for (const auto& r : run.result.trials) {
    t_trial.push_back(r.trial);
    t_state.push_back(r.state);
    t_min.push_back(r.minimizations);
    t_eval.push_back(r.evaluations);
    t_hess.push_back(r.hessian_evaluations);
    t_rec.push_back(r.recoveries);
    t_bias.push_back(r.phi_bias);
  }
  out.write("/trials/trial", t_trial);
  out.write("/trials/state", t_state);
  out.write("/trials/phi_bias", t_bias);
  out.write("/trials/minimizations", t_min);
  out.write("/trials/evaluations", t_eval);
  out.write("/trials/hessian_evaluations", t_hess);
  out.write("/trials/recoveries", t_rec);
  cli::write_provenance(out, stage, run.parameters);
  out.attr("/", "n", static_cast<std::int64_t>(run.n));
  out.attr("/", "gamma", run.gamma);
  out.attr("/", "alpha", run.alpha);
  out.attr("/", "protocol", run.protocol);
  out.attr("/", "trials", static_cast<std::int64_t>(run.result.trials.size()));
  out.attr("/", "ms_packings", run.result.ms_packings);
  out.attr("/", "distinct", static_cast<std::int64_t>(cat.distinct()));
  out.attr("/", "distinct_polarized", static_cast<std::int64_t>(cat.distinct_polarized()));
  out.attr("/", "predicted_polarized", static_cast<std::int64_t>(cat.predicted_polarized()));
  out.attr("/", "seconds", run.result.seconds);
  // Completeness estimates (sim/richness.hpp): over states (N_s^p) and classes (N_s).
  const sim::Richness rs = sim::state_richness(cat), rc = sim::class_richness(cat);
  for (const auto& [suffix, r] : {std::pair{std::string("polarized"), rs}, std::pair{std::string("classes"), rc}}) {
    out.attr("/", "good_turing_unseen_" + suffix, r.unseen_mass);
    out.attr("/", "singletons_" + suffix, r.f1);
    out.attr("/", "doubletons_" + suffix, r.f2);
    out.attr("/", "chao1_" + suffix, r.chao1);
    out.attr("/", "chao1_sd_" + suffix, r.chao1_sd);
    out.attr("/", "chao1_lower_" + suffix, r.chao1_lower);
    out.attr("/", "chao1_upper_" + suffix, r.chao1_upper);
  }
  if (run.exploration) write_exploration(out, *run.exploration);
  if (!run.record.is_null()) out.attr("/", "catalog_record", run.record.dump());
  write_audit(out, run);
  out.attr("/", "uncertain", static_cast<std::int64_t>(cat.uncertain()));
  out.attr("/", "complete", static_cast<std::int64_t>(run.result.complete ? 1 : 0));
  // The same estimates along the run (what an adaptive stop saw), every check interval.
  const std::int64_t interval = run.parameters.value("check_interval", std::int64_t{256});
  std::vector<std::int64_t> r_trials, r_ms, r_ds, r_dc;
  std::vector<double> r_gts, r_gtc, r_cs, r_csd, r_cc, r_ccd;
  for (const auto& pt : sim::richness_curve(run.result, interval)) {
    r_trials.push_back(pt.trials);
    r_ms.push_back(pt.ms_packings);
    r_ds.push_back(pt.states.observed);
    r_dc.push_back(pt.classes.observed);
    r_gts.push_back(pt.states.unseen_mass);
    r_gtc.push_back(pt.classes.unseen_mass);
    r_cs.push_back(pt.states.chao1);
    r_csd.push_back(pt.states.chao1_sd);
    r_cc.push_back(pt.classes.chao1);
    r_ccd.push_back(pt.classes.chao1_sd);
  }
  out.write("/richness/trials", r_trials);
  out.write("/richness/ms_packings", r_ms);
  out.write("/richness/distinct_polarized", r_ds);
  out.write("/richness/distinct", r_dc);
  out.write("/richness/good_turing_unseen_polarized", r_gts);
  out.write("/richness/good_turing_unseen_classes", r_gtc);
  out.write("/richness/chao1_polarized", r_cs);
  out.write("/richness/chao1_sd_polarized", r_csd);
  out.write("/richness/chao1_classes", r_cc);
  out.write("/richness/chao1_sd_classes", r_ccd);
}

CatalogRun read_catalog(const std::string& path) {
  const H5Reader in(path);
  return read_catalog(in);
}

CatalogRun read_catalog(const H5Reader& in) {
  const std::string& path = in.path();
  CatalogRun run;
  run.stage = in.has_attr("/", "stage") ? in.attr_string("/", "stage") : "";
  if (run.stage != "enumerate" && run.stage != "merge" && run.stage != "explore" && run.stage != "catalog")
    throw InputError(path + " is not a catalog file (written by enumerate, merge, explore or catalog)");
  // Validation at the door (every check throws InputError "FILE: DATASET: problem"):
  // shapes agree with n and K, indices in range, values finite and physical.
  run.n = static_cast<int>(in.attr_int_in("/", "n", 2, cli::kMaxDisks));
  run.gamma = in.attr_finite("/", "gamma");
  if (!(std::abs(run.gamma) <= cli::kMaxAbsStrain)) in.reject("attribute gamma", "|gamma| exceeds the strain range");
  run.alpha = in.attr_finite("/", "alpha");
  if (!(run.alpha >= 1 && run.alpha <= 10)) in.reject("attribute alpha", "pair-law exponent not in [1, 10]");
  run.seed = static_cast<std::uint64_t>(in.attr_int("/", "seed"));
  run.protocol = in.attr_string("/", "protocol");
  run.result.seconds = in.attr_double("/", "seconds");
  sim::CatalogOptions copt;
  try {
    run.parameters = nlohmann::json::parse(in.attr_string("/", "parameters"));
    copt.phi_tolerance = run.parameters.at("phi_tolerance").get<double>();
    copt.fingerprint_tolerance = run.parameters.at("fingerprint_tolerance").get<double>();
    copt.position_tolerance = run.parameters.at("position_tolerance").get<double>();
    copt.ms_threshold = run.parameters.value("ms_threshold", copt.ms_threshold);
  } catch (const nlohmann::json::exception& e) {
    in.reject("attribute parameters", e.what());
  }
  for (const double t : {copt.phi_tolerance, copt.fingerprint_tolerance, copt.position_tolerance, copt.ms_threshold})
    if (!(std::isfinite(t) && t >= 0)) in.reject("attribute parameters", "a tolerance is negative or not finite");
  const int n = run.n;
  const auto pos = in.read_double("/packings/positions");
  const auto pos_j = in.read_double("/packings/positions_jamming");
  const auto diam = in.read_double("/packings/diameters");
  const auto box = in.read_double("/packings/box_length");
  const auto box_j = in.read_double("/packings/box_length_jamming");
  const auto gam = in.read_double("/packings/gamma");
  const auto phi_j = in.read_double("/packings/phi_j");
  const auto phi_p = in.read_double("/packings/phi_protocol");
  const auto energy = in.read_double("/packings/energy_per_particle");
  const auto jres = in.read_double("/packings/jamming_residual");
  const auto lmax = in.read_double("/packings/lambda_max");
  const auto fp = in.read_double("/packings/fingerprint");
  const auto count = in.read_int("/packings/count");
  auto first = in.read_int("/packings/first_trial");
  const auto backbone = in.read_int("/packings/backbone_size");
  const auto ratt = in.read_uint8("/packings/rattler");
  const auto cp = in.read_int("/contacts/packing");
  const auto ci = in.read_int("/contacts/i");
  const auto cj = in.read_int("/contacts/j");
  const auto cm = in.read_int("/contacts/m");
  const auto cn = in.read_int("/contacts/n");
  const auto cf = in.read_double("/contacts/force");
  if (phi_j.dims.size() != 1) in.reject("/packings/phi_j", "must be one-dimensional");
  const std::size_t K = phi_j.size();
  const auto Kd = static_cast<hsize_t>(K), Nd = static_cast<hsize_t>(n);
  in.expect_dims("/packings/positions", pos, {Kd, Nd, 2});
  in.expect_dims("/packings/positions_jamming", pos_j, {Kd, Nd, 2});
  in.expect_dims("/packings/diameters", diam, {Kd, Nd});
  in.expect_dims("/packings/rattler", ratt, {Kd, Nd});
  in.expect_dims("/packings/fingerprint", fp, {Kd, 2 * Nd});
  for (const auto& [name, a] : {std::pair{"/packings/box_length", &box}, {"/packings/box_length_jamming", &box_j},
                                {"/packings/gamma", &gam}, {"/packings/phi_protocol", &phi_p},
                                {"/packings/energy_per_particle", &energy}, {"/packings/jamming_residual", &jres},
                                {"/packings/lambda_max", &lmax}})
    in.expect_dims(name, *a, {Kd});
  for (const auto& [name, a] : {std::pair{"/packings/count", &count}, {"/packings/first_trial", &first},
                                {"/packings/backbone_size", &backbone}})
    in.expect_dims(name, *a, {Kd});
  in.expect_finite("/packings/diameters", diam.data, true);
  in.expect_open_interval("/packings/box_length", box.data, 0, cli::kMaxBoxLength);
  in.expect_open_interval("/packings/box_length_jamming", box_j.data, 0, cli::kMaxBoxLength);
  in.expect_finite("/packings/gamma", gam.data);
  in.expect_open_interval("/packings/gamma", gam.data, -cli::kMaxAbsStrain, cli::kMaxAbsStrain);
  in.expect_open_interval("/packings/phi_j", phi_j.data, 0, 1);
  in.expect_finite("/packings/energy_per_particle", energy.data);
  in.expect_index("/packings/count", count.data, 0, std::numeric_limits<std::int64_t>::max());
  in.expect_index("/packings/first_trial", first.data, -1, std::numeric_limits<std::int64_t>::max());
  in.expect_index("/packings/backbone_size", backbone.data, 2, n + 1);
  for (std::size_t k = 0; k < K; ++k) {
    // Positions are wrapped into the cell (data/schema/catalog.md); allow a margin of a few
    // cell lengths, but no value that would overflow the image arithmetic.
    for (const auto* a : {&pos, &pos_j}) {
      const double L = a == &pos ? box.data[k] : box_j.data[k];
      for (int i = 0; i < 2 * n; ++i) {
        const double x = a->data[k * 2 * n + static_cast<std::size_t>(i)];
        if (!(std::abs(x) <= (3 + std::abs(gam.data[k])) * L))
          in.reject(a == &pos ? "/packings/positions" : "/packings/positions_jamming",
                    "state " + std::to_string(k) + ": coordinate " + std::to_string(x) +
                        " is not finite or far outside the cell of side " + std::to_string(L));
      }
    }
    int rattlers = 0;
    for (int i = 0; i < n; ++i) {
      const auto r = ratt.data[k * static_cast<std::size_t>(n) + static_cast<std::size_t>(i)];
      if (r > 1) in.reject("/packings/rattler", "state " + std::to_string(k) + ": value " + std::to_string(r) + " is not 0 or 1");
      rattlers += r;
    }
    if (backbone.data[k] != n - rattlers)
      in.reject("/packings/backbone_size", "state " + std::to_string(k) + ": " + std::to_string(backbone.data[k]) +
                                               " disagrees with the " + std::to_string(n - rattlers) +
                                               " non-rattlers of /packings/rattler");
    for (std::int64_t i = 0; i < 2 * backbone.data[k]; ++i)
      if (!std::isfinite(fp.data[k * 2 * static_cast<std::size_t>(n) + static_cast<std::size_t>(i)]))
        in.reject("/packings/fingerprint", "state " + std::to_string(k) + ": eigenvalue " + std::to_string(i) + " is not finite");
  }
  const hsize_t C = cp.size();
  for (const auto& [name, a] : {std::pair{"/contacts/packing", &cp}, {"/contacts/i", &ci}, {"/contacts/j", &cj},
                                {"/contacts/m", &cm}, {"/contacts/n", &cn}})
    in.expect_dims(name, *a, {C});
  in.expect_dims("/contacts/force", cf, {C});
  in.expect_index("/contacts/packing", cp.data, 0, static_cast<std::int64_t>(K));
  in.expect_index("/contacts/i", ci.data, 0, n);
  in.expect_index("/contacts/j", cj.data, 0, n);
  // Image indices: a contact spans at most half the cell, so |m|, |n| <= 1 + |gamma|.
  const auto image_bound = static_cast<std::int64_t>(2 + cli::kMaxAbsStrain);
  in.expect_index("/contacts/m", cm.data, -image_bound, image_bound + 1);
  in.expect_index("/contacts/n", cn.data, -2, 3);
  for (hsize_t c = 0; c < C; ++c)
    if (ci.data[c] == cj.data[c] && cm.data[c] == 0 && cn.data[c] == 0)
      in.reject("/contacts/i", "contact " + std::to_string(c) + " joins disk " + std::to_string(ci.data[c]) + " to itself");
  {
    const auto cls_rep = in.read_int("/classes/representative");
    const auto eigen_class = in.read_int("/packings/eigen_class");
    const auto polarization = in.read_int("/packings/polarization");
    in.expect_dims("/packings/polarization", polarization, {Kd});
    in.expect_index("/packings/polarization", polarization.data, 0, static_cast<std::int64_t>(std::max<std::size_t>(K, 1)));
    in.expect_dims("/packings/eigen_class", eigen_class, {Kd});
    in.expect_index("/classes/representative", cls_rep.data, 0, static_cast<std::int64_t>(K));
    in.expect_index("/packings/eigen_class", eigen_class.data, 0, static_cast<std::int64_t>(cls_rep.size()));
  }
  for (auto& t : first.data)
    if (t < 0) t = sim::kNoTrial;  // a state no trial reached (explore)
  std::vector<sim::Packing> packings(K);
  for (std::size_t k = 0; k < K; ++k) {
    sim::Packing& p = packings[k];
    p.mechanically_stable = true;
    p.diameter.assign(diam.data.begin() + static_cast<long>(k * n), diam.data.begin() + static_cast<long>((k + 1) * n));
    p.cell = {box.data[k], gam.data[k]};
    p.jam_cell = {box_j.data[k], gam.data[k]};
    p.x = Eigen::Map<const sim::Vec>(pos.data.data() + k * 2 * n, 2 * n);
    p.x_jam = Eigen::Map<const sim::Vec>(pos_j.data.data() + k * 2 * n, 2 * n);
    p.phi_j = phi_j.data[k];
    p.phi_protocol = phi_p.data[k];
    p.energy_per_particle = energy.data[k];
    p.jam_residual = jres.data[k];
    p.stability.lambda_max = lmax.data[k];
    p.backbone_size = static_cast<int>(backbone.data[k]);
    p.rattler.assign(ratt.data.begin() + static_cast<long>(k * n), ratt.data.begin() + static_cast<long>((k + 1) * n));
    const int m = 2 * p.backbone_size;
    p.fingerprint = Eigen::Map<const sim::Vec>(fp.data.data() + k * 2 * n, m);
  }
  for (std::size_t c = 0; c < cp.size(); ++c) {
    sim::Packing& p = packings[static_cast<std::size_t>(cp.data[c])];
    sim::Contact ct;
    ct.i = static_cast<int>(ci.data[c]);
    ct.j = static_cast<int>(cj.data[c]);
    ct.m = static_cast<int>(cm.data[c]);
    ct.n = static_cast<int>(cn.data[c]);
    ct.sigma = 0.5 * (p.diameter[static_cast<std::size_t>(ct.i)] + p.diameter[static_cast<std::size_t>(ct.j)]);
    ct.vx = p.x[2 * ct.j] - p.x[2 * ct.i] + p.cell.L * (ct.m + ct.n * p.cell.gamma);
    ct.vy = p.x[2 * ct.j + 1] - p.x[2 * ct.i + 1] + p.cell.L * ct.n;
    ct.r = std::hypot(ct.vx, ct.vy);
    p.contacts.push_back(ct);
    p.forces.push_back(cf.data[c]);
  }
  // Rebuild the catalog by re-inserting in order of first trial: the same identities.
  std::vector<std::size_t> order(K);
  for (std::size_t k = 0; k < K; ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return first.data[a] < first.data[b]; });
  run.result.catalog = sim::Catalog(copt);
  std::vector<int> file_to_insert(K);
  for (std::size_t k : order)
    file_to_insert[k] = run.result.catalog.add(packings[k], first.data[k], count.data[k]);
  const std::vector<int> remap = run.result.catalog.finalize();
  const auto t_trial = in.read_int("/trials/trial");
  const auto t_state = in.read_int("/trials/state");
  const auto t_bias = in.read_double("/trials/phi_bias");
  const auto t_min = in.read_int("/trials/minimizations");
  const auto t_eval = in.read_int("/trials/evaluations");
  const auto t_hess = in.read_int("/trials/hessian_evaluations");
  // Catalogs written before recoveries existed have no /trials/recoveries (all 0).
  io::Array<std::int64_t> t_rec;
  if (in.exists("/trials/recoveries")) t_rec = in.read_int("/trials/recoveries");
  const hsize_t T = t_trial.size();
  for (const auto& [name, a] : {std::pair{"/trials/trial", &t_trial}, {"/trials/state", &t_state},
                                {"/trials/minimizations", &t_min}, {"/trials/evaluations", &t_eval},
                                {"/trials/hessian_evaluations", &t_hess}})
    in.expect_dims(name, *a, {T});
  in.expect_dims("/trials/phi_bias", t_bias, {T});
  if (!t_rec.data.empty()) in.expect_dims("/trials/recoveries", t_rec, {T});
  in.expect_index("/trials/trial", t_trial.data, 0, std::numeric_limits<std::int64_t>::max());
  in.expect_index("/trials/state", t_state.data, -1, static_cast<std::int64_t>(K));
  for (std::size_t t = 0; t < t_trial.size(); ++t) {
    sim::TrialRecord r;
    r.trial = t_trial.data[t];
    const auto s = t_state.data[t];
    r.state = s >= 0 ? remap[static_cast<std::size_t>(file_to_insert[static_cast<std::size_t>(s)])] : -1;
    r.phi_bias = t_bias.data[t];
    r.minimizations = static_cast<int>(t_min.data[t]);
    r.evaluations = t_eval.data[t];
    r.hessian_evaluations = t_hess.data[t];
    r.recoveries = t < t_rec.size() ? static_cast<int>(t_rec.data[t]) : 0;
    if (r.state >= 0) ++run.result.ms_packings;
    run.result.trials.push_back(r);
  }
  if (in.has_attr("/", "catalog_record")) {
    try {
      run.record = nlohmann::json::parse(in.attr_string("/", "catalog_record"));
    } catch (const nlohmann::json::exception& e) {
      in.reject("attribute catalog_record", e.what());
    }
  }
  if (run.stage == "explore" || (run.stage == "catalog" && in.exists("/explore/round"))) {
    // The per-state exploration records, in the order of the re-built catalog.
    sim::ExploreResult x;
    const auto hits = in.read_int("/packings/explore_hits");
    const auto found = in.read_uint8("/packings/found_by");
    in.expect_dims("/packings/explore_hits", hits, {Kd});
    in.expect_dims("/packings/found_by", found, {Kd});
    in.expect_index("/packings/explore_hits", hits.data, 0, std::numeric_limits<std::int64_t>::max());
    for (std::size_t k = 0; k < K; ++k)
      if (found.data[k] > static_cast<std::uint8_t>(sim::FoundBy::Restart))
        in.reject("/packings/found_by", "entry " + std::to_string(k) + " = " + std::to_string(found.data[k]) + " is not 0 … 4");
    x.hits.assign(K, 0);
    x.found_by.assign(K, sim::FoundBy::Trial);
    for (std::size_t k = 0; k < K; ++k) {
      const auto s = static_cast<std::size_t>(remap[static_cast<std::size_t>(file_to_insert[k])]);
      x.hits[s] = hits.data[k];
      x.found_by[s] = static_cast<sim::FoundBy>(found.data[k]);
    }
    const auto round = in.read_int("/explore/round");
    const auto kicks = in.read_int("/explore/kicks");
    const auto ms = in.read_int("/explore/ms_packings");
    const auto evaluations = in.read_int("/explore/evaluations");
    const auto new_states = in.read_int("/explore/new_states");
    const auto new_classes = in.read_int("/explore/new_classes");
    const auto new_images = in.read_int("/explore/new_images");
    const auto states = in.read_int("/explore/states");
    const auto classes = in.read_int("/explore/classes");
    const auto seconds = in.read_double("/explore/seconds");
    const auto unseen = in.read_double("/explore/unseen_mass");
    const hsize_t R = round.size();
    for (const auto& [name, a] : {std::pair{"/explore/round", &round}, {"/explore/kicks", &kicks},
                                  {"/explore/ms_packings", &ms}, {"/explore/evaluations", &evaluations},
                                  {"/explore/new_states", &new_states}, {"/explore/new_classes", &new_classes},
                                  {"/explore/new_images", &new_images}, {"/explore/states", &states},
                                  {"/explore/classes", &classes}})
      in.expect_dims(name, *a, {R});
    in.expect_dims("/explore/seconds", seconds, {R});
    in.expect_dims("/explore/unseen_mass", unseen, {R});
    for (std::size_t r = 0; r < round.size(); ++r)
      x.rounds.push_back({static_cast<int>(round.data[r]), kicks.data[r], ms.data[r], evaluations.data[r],
                          static_cast<int>(new_states.data[r]), static_cast<int>(new_classes.data[r]),
                          static_cast<int>(new_images.data[r]), static_cast<int>(states.data[r]),
                          static_cast<int>(classes.data[r]), unseen.data[r], seconds.data[r], {}, {}, {}});
    x.closed = in.attr_int("/", "explore_closed") != 0;
    x.seconds = in.attr_double("/", "explore_seconds");
    x.states_before = static_cast<int>(in.attr_int("/", "states_before_exploration"));
    x.classes_before = static_cast<int>(in.attr_int("/", "classes_before_exploration"));
    // Per-protocol records (absent before explorations had several protocols: then the
    // one protocol's hits are explore_hits, set up by sim::explore).
    if (in.exists("/explore/protocol_hits")) {
      const auto ph = in.read_int("/explore/protocol_hits");
      const auto pk = in.read_int("/explore/protocol_kicks");
      const auto pm = in.read_int("/explore/protocol_ms_packings");
      const auto pu = in.read_double("/explore/protocol_unseen_mass");
      const auto fbp = in.read_int("/packings/found_by_protocol");
      const std::size_t Q = ph.dims.empty() ? 0 : ph.dims[0];
      const auto Qd = static_cast<hsize_t>(Q);
      in.expect_dims("/explore/protocol_hits", ph, {Qd, Kd});
      in.expect_dims("/explore/protocol_kicks", pk, {R, Qd});
      in.expect_dims("/explore/protocol_ms_packings", pm, {R, Qd});
      in.expect_dims("/explore/protocol_unseen_mass", pu, {R, Qd});
      in.expect_dims("/packings/found_by_protocol", fbp, {Kd});
      in.expect_index("/packings/found_by_protocol", fbp.data, -1, static_cast<std::int64_t>(Q));
      x.protocols = in.read_strings("/explore/protocols");
      if (x.protocols.size() != Q)
        in.reject("/explore/protocols", "has " + std::to_string(x.protocols.size()) + " names, /explore/protocol_hits " +
                                            std::to_string(Q) + " rows");
      x.protocol_hits.assign(Q, std::vector<std::int64_t>(K, 0));
      x.found_by_protocol.assign(K, -1);
      for (std::size_t k = 0; k < K; ++k) {
        const auto s = static_cast<std::size_t>(remap[static_cast<std::size_t>(file_to_insert[k])]);
        for (std::size_t q = 0; q < Q; ++q) x.protocol_hits[q][s] = ph.data[q * K + k];
        x.found_by_protocol[s] = static_cast<std::int8_t>(fbp.data[k]);
      }
      for (std::size_t r = 0; r < x.rounds.size(); ++r)
        for (std::size_t q = 0; q < Q; ++q) {
          x.rounds[r].protocol_kicks.push_back(pk.data[r * Q + q]);
          x.rounds[r].protocol_ms_packings.push_back(pm.data[r * Q + q]);
          x.rounds[r].protocol_unseen_mass.push_back(pu.data[r * Q + q]);
        }
    }
    // per-packing flags, in the file's packing order, put into the catalog's order
    auto read_flags = [&](const char* name, std::vector<std::uint8_t>& flags) {
      if (!in.exists(name)) return;
      const auto f = in.read_uint8(name);
      in.expect_dims(name, f, {Kd});
      flags.assign(K, 0);
      for (std::size_t k = 0; k < K; ++k)
        flags[static_cast<std::size_t>(remap[static_cast<std::size_t>(file_to_insert[k])])] = f.data[k];
    };
    read_flags("/packings/imaged", x.imaged);
    read_flags("/packings/broken", x.broken);
    run.exploration = std::move(x);
  }
  return run;
}

}  // namespace msfam::io
