// msfam transitions — the integer-strain transition map of a γ = 0 catalog (docs/methods.md §5):
// every state sheared quasistatically to γ = 1 and identified in the catalog. Output:
// data/schema/map.md (read by `msfam orbits` and `msfam master chain`).
#include <cmath>
#include <filesystem>
#include <iostream>

#include <fmt/core.h>
#include <unistd.h>

#include "io/catalog_file.hpp"
#include "io/cli.hpp"
#include "io/parameters.hpp"
#include "io/h5.hpp"
#include "sim/transitions.hpp"

namespace msfam {
namespace {

using cli::UsageError;

struct TransitionsArgs {
  std::string catalog;
  std::string output;
  double dgamma = 1e-3;
  // Default re-jam: the reference protocol's φ bisection with LM minimizations (as fast
  // as, and more robust than, "fast" after small strain steps; bench/notes/2026-12-lab-notebook.md "## shear").
  std::string protocol = "reference";
  std::string minimizer = "lm";
  double noise = 0;
  int repeats = 1;
  std::uint64_t seed = 1;
  int threads = 0;
  bool follow_new = true;
  int max_new = 1000;
  double event_resolution = 1e-6;
  bool no_refine = false;
  bool no_continuation = false;
  bool no_rattler_replacement = false;
  bool stepping = false;
  double max_step = 0.02;
  double event_tolerance = 1e-12;
  double jump_offset = 1e-6;
  bool json = false;
};


void run_transitions(const TransitionsArgs& a) {
  if (a.catalog.empty()) throw UsageError("--catalog FILE.h5 is required");
  if (a.output.empty()) throw UsageError("-o FILE.h5 is required");
  if (!(a.dgamma > 0 && a.dgamma <= 0.1)) throw UsageError("--dgamma must be in (0, 0.1]");
  if (!(a.noise >= 0) || !std::isfinite(a.noise)) throw UsageError("--noise must be >= 0");
  if (a.repeats < 1) throw UsageError("--repeats must be >= 1");
  if (a.repeats > 1 && a.noise == 0) throw UsageError("--repeats > 1 needs --noise > 0 (the map is deterministic)");
  if (a.max_new < 0) throw UsageError("--max-new must be >= 0");
  if (!(a.event_resolution > 0)) throw UsageError("--event-resolution must be > 0");
  sim::TransitionOptions opt;
  try {
    opt.shear = sim::ShearOptions::for_protocol(a.protocol);
    if (!a.minimizer.empty()) opt.shear.protocol.set_minimizer(a.minimizer);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  opt.shear.dgamma = a.dgamma;
  opt.shear.noise = a.noise;
  opt.shear.seed = a.seed;
  opt.shear.event_resolution = a.event_resolution;
  opt.shear.refine_events = !a.no_refine;
  opt.shear.continuation = !a.no_continuation;
  opt.shear.rattler_replacement = !a.no_rattler_replacement;
  opt.shear.event_driven = !a.stepping;
  opt.shear.branch.max_step = a.max_step;
  opt.shear.branch.event_tolerance = a.event_tolerance;
  opt.shear.branch.min_step = std::min(opt.shear.branch.min_step, a.event_tolerance);
  opt.shear.branch.first_step = std::min(opt.shear.branch.first_step, a.max_step);
  opt.shear.jump_offset = a.jump_offset;
  if (const std::string why = opt.shear.branch.validate(); !why.empty()) throw UsageError(why);
  if (!(a.jump_offset > 0 && a.jump_offset <= 1e-2)) throw UsageError("--jump-offset must be in (0, 1e-2]");
  if (const std::string why = opt.shear.validate(); !why.empty()) throw UsageError(why);
  cli::check_output_path(a.output, {a.catalog});
  io::CatalogRun cat;
  try {
    cat = io::read_catalog(a.catalog);
  } catch (const std::exception& e) {
    throw UsageError(std::string("cannot read catalog: ") + e.what());
  }
  if (std::abs(cat.gamma - std::nearbyint(cat.gamma)) > 1e-12)
    throw UsageError(fmt::format("catalog is at gamma = {}, the map needs an integer-strain catalog", cat.gamma));
  if (cat.result.catalog.distinct_polarized() == 0) throw UsageError("catalog has no states");
  opt.repeats = a.repeats;
  opt.threads = cli::resolve_threads(a.threads);
  opt.follow_new = a.follow_new;
  opt.max_new = a.max_new;
  const sim::Potential pot(sim::Disks{cat.result.catalog.states().front().packing.diameter},
                           sim::PairLaw{cat.alpha});
  cli::Progress progress("transitions", static_cast<std::int64_t>(cat.result.catalog.distinct_polarized()) * a.repeats);
  opt.progress = [&](std::int64_t k) { progress.tick(k); };
  const sim::TransitionResult res = sim::transition_map(pot, cat.result.catalog, opt);
  progress.finish();

  nlohmann::json params = {{"catalog", a.catalog},
                           {"n", cat.n},
                           {"alpha", cat.alpha},
                           {"catalog_protocol", cat.protocol},
                           {"dgamma", a.dgamma},
                           {"protocol", a.protocol},
                           {"noise", a.noise},
                           {"repeats", a.repeats},
                           {"seed", a.seed},
                           {"follow_new", a.follow_new},
                           {"max_new", a.max_new},
                           {"phi_tolerance", opt.phi_tolerance},
                           {"position_tolerance", opt.position_tolerance}};
  params.update(io::shear_parameters(opt.shear));
  const int K = static_cast<int>(res.states.size());
  const int n = cat.n;
  io::H5Writer out(a.output);
  cli::write_provenance(out, "transitions", params);
  std::vector<std::int64_t> dest(res.dest.begin(), res.dest.end());
  std::vector<double> phi;
  for (const auto& s : res.states) phi.push_back(s.packing.phi_j);
  out.write("/map/dest", dest);
  out.write("/map/phi_j", phi);
  std::vector<std::int64_t> tf, tt, tc;
  for (const auto& c : res.transitions) {
    tf.push_back(c.from);
    tt.push_back(c.to);
    tc.push_back(c.count);
  }
  out.write("/map/transitions/from", tf);
  out.write("/map/transitions/to", tt);
  out.write("/map/transitions/count", tc);
  out.attr("/", "n", static_cast<std::int64_t>(n));
  out.attr("/", "states", static_cast<std::int64_t>(K));
  out.attr("/", "catalog_states", static_cast<std::int64_t>(res.catalog_states));
  out.attr("/", "repeats", static_cast<std::int64_t>(a.repeats));
  out.attr("/", "new_states", static_cast<std::int64_t>(res.new_states()));
  out.attr("/", "dgamma", a.dgamma);
  out.attr("/", "noise", a.noise);
  out.attr("/", "protocol", a.protocol);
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
  std::vector<std::int64_t> p_start, p_rep, p_dest, p_ms, p_steps, p_notms, p_rec, p_nev;
  std::vector<double> p_phi0, p_phi1, p_sec;
  std::vector<std::int64_t> e_path, e_type, e_lost, e_gained, e_viol;
  std::vector<double> e_gamma, e_lo, e_hi, e_pb, e_pa, e_pob, e_disp;
  std::int64_t jumps = 0, kinks = 0, continuous = 0, violations = 0, not_ms_end = 0, unidentified = 0;
  std::vector<std::int64_t> e_rejammed, e_cause;
  std::vector<std::int64_t> w_points, w_corr, w_pivots, w_rejams, w_ambiguous, w_stepping;
  sim::EventPathStats work;
  for (std::size_t k = 0; k < res.paths.size(); ++k) {
    const auto& o = res.paths[k];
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
    w_points.push_back(o.work.branch_points);
    w_corr.push_back(o.work.corrections);
    w_pivots.push_back(o.work.pivots);
    w_rejams.push_back(o.work.rejams);
    w_ambiguous.push_back(o.work.ambiguous);
    w_stepping.push_back(o.work.stepping);
    work.branch_points += o.work.branch_points;
    work.corrections += o.work.corrections;
    work.pivots += o.work.pivots;
    work.rejams += o.work.rejams;
    work.ambiguous += o.work.ambiguous;
    work.stepping += o.work.stepping;
    if (!o.ms_end) ++not_ms_end;
    else if (o.dest < 0) ++unidentified;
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
      jumps += e.type == sim::EventType::Jump;
      kinks += e.type == sim::EventType::Kink;
      continuous += e.type == sim::EventType::Continuous;
      violations += e.phi_violation;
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
  out.write("/paths/branch_points", w_points);
  out.write("/paths/corrections", w_corr);
  out.write("/paths/pivots", w_pivots);
  out.write("/paths/rejams", w_rejams);
  out.write("/paths/ambiguous", w_ambiguous);
  out.write("/paths/stepping_steps", w_stepping);
  out.commit();

  const double paths = static_cast<double>(res.paths.size());
  if (a.json) {
    cli::print_json({{"n", n},
                     {"states", res.catalog_states},
                     {"total_states", K},
                     {"new_states", res.new_states()},
                     {"seconds", res.seconds},
                     {"map", res.dest},
                     {"repeats", a.repeats},
                     {"transitions", tc.size()},
                     {"jumps", jumps},
                     {"kinks", kinks},
                     {"continuous", continuous},
                     {"jump_phi_violations", violations},
                     {"event_driven", opt.shear.event_driven},
                     {"branch_points", work.branch_points},
                     {"corrections", work.corrections},
                     {"pivots", work.pivots},
                     {"rejams", work.rejams},
                     {"ambiguous_pivots", work.ambiguous},
                     {"stepping_steps", work.stepping},
                     {"not_ms_at_end", not_ms_end},
                     {"unidentified", unidentified},
                     {"protocol", a.protocol},
                     {"dgamma", a.dgamma},
                     {"noise", a.noise},
                     {"seed", a.seed}});
  } else {
    std::cout << fmt::format(
        "N = {}  catalog states {}  new states {}  dgamma {}  protocol {}  {:.2f} s\n"
        "per path: {:.2f} jumps, {:.2f} kinks, {:.2f} other continuous changes; "
        "{} jumps lowered phi_J; {} paths not MS at gamma=1\n",
        n, res.catalog_states, res.new_states(), a.dgamma, a.protocol, res.seconds, jumps / paths,
        kinks / paths, continuous / paths, violations, not_ms_end);
    for (int s = 0; s < K; ++s)
      std::cout << fmt::format("{:>4} -> {:>4}   phi_J {:.12f}\n", s, res.dest[static_cast<std::size_t>(s)],
                               phi[static_cast<std::size_t>(s)]);
  }
}

void setup_transitions(CLI::App& app) {
  auto a = std::make_shared<TransitionsArgs>();
  app.add_option("--catalog", a->catalog, "catalog of MS packings at gamma = 0 (enumerate)")->required();
  app.add_option("-o,--output", a->output, "output map (HDF5, data/schema/map.md)")->required();
  app.add_option("--dgamma", a->dgamma, "strain step")->default_val(1e-3);
  app.add_option("--protocol", a->protocol, "re-jam protocol: reference | fast")->default_val("reference");
  app.add_option("--minimizer", a->minimizer, "minimizer of the re-jams: cg | fire | lm | gn (cg = the published reference protocol; gn = lm on the Gauss-Newton matrix)")->default_val("lm");
  app.add_option("--noise", a->noise, "Gaussian displacement width after each step (small diameters)")->default_val(0.0);
  app.add_option("--repeats", a->repeats, "noisy runs per start")->default_val(1);
  app.add_option("--seed", a->seed, "noise seed")->default_val(1)->check(cli::seed_validator());
  cli::add_threads_option(app, a->threads);
  app.add_option("--max-new", a->max_new, "largest number of new states to append")->default_val(1000);
  app.add_flag("!--no-follow-new", a->follow_new, "do not shear the new states found");
  app.add_option("--event-resolution", a->event_resolution, "bisection resolution of event strains")->default_val(1e-6);
  app.add_flag("--no-refine", a->no_refine, "do not bisect events (bracket = one strain step)");
  app.add_flag("--no-continuation", a->no_continuation, "re-jam with the protocol at every step");
  app.add_flag("--no-rattler-replacement", a->no_rattler_replacement,
               "do not re-place rattlers that overlap their cage when a continued network fails to be placed");
  app.add_flag("--stepping", a->stepping,
               "fixed strain steps of --dgamma with bisected events instead of the event-driven continuation");
  app.add_option("--max-step", a->max_step, "event-driven: largest strain step along a contact network")->default_val(0.02);
  app.add_option("--event-tolerance", a->event_tolerance, "event-driven: event strains located to within this")->default_val(1e-12);
  app.add_option("--jump-offset", a->jump_offset, "event-driven: a jump is re-jammed from the event state strained by this")->default_val(1e-6);
  app.add_flag("--json", a->json, "print a JSON summary on stdout");
  app.callback([a] { run_transitions(*a); });
}

const bool registered = cli::register_command(
    {"transitions", "integer-strain transition map of a gamma = 0 catalog", setup_transitions});

}  // namespace
}  // namespace msfam
