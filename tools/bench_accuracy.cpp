// msfam bench accuracy — speed against accuracy (docs/methods.md §9).
//
// Jamming: every method and setting of the grid below enumerates the same trials (seed,
// 0 … T−1) at (N, γ) and records per row
//   * CPU seconds per MS packing (CLOCK_PROCESS_CPUTIME_ID over the row, i.e. summed
//     over the worker threads, so other processes on the machine do not inflate it),
//   * energy/gradient and Hessian evaluations per MS packing, MS yield,
//   * φ_J error: "no Newton" rows take the protocol's stopping φ as φ_J and are judged
//     by |φ_protocol − φ_J^Newton| of the same trial; "Newton" rows (the default: φ_J and
//     the fingerprint from the Newton solve of the contact network, sim/jamming_point.hpp)
//     by the spread |φ_J(trial) − φ_J(first trial of its state)| — the Newton value
//     itself is the reference, so what is left is its reproducibility;
//   * enumeration correctness against a reference catalog (the default protocol with
//     --reference-trials trials): states and classes found, reference states missed,
//     extra states (a state split in two, or a spurious one). "No Newton" rows key the
//     catalog on the protocol's stopping state (φ_protocol, stiffness eigenvalues and
//     positions at the stop) with the default tolerances — what the catalog would be
//     without the Newton finish.
// Rows are matched to reference states by a loose comparison (|Δφ| < 1e-6, eigenvalues
// within 1e-5 λ_max, positions within 1e-5 σ_s; distinct N = 6 states differ by far more,
// bench/RESULTS.md), so a row's own tolerances, not the matching, decide merges and splits.
//
// Shear: the integer-strain transition map of the reference catalog's states
// (sim/transitions.hpp, follow_new off) for a grid of δγ, event resolution, force
// tolerance and continuation, against a reference map with a small δγ and tight
// tolerances: CPU seconds per unit strain per start, fraction of starts whose
// destination differs from the reference map's (unidentified counts as wrong).
//
// Output: BENCH.h5 (data/schema/bench_accuracy.md) and a table or --json on stdout.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <optional>

#include <Eigen/Eigenvalues>
#include <fmt/core.h>

#include "io/cli.hpp"
#include "io/h5.hpp"
#include "io/parameters.hpp"
#include "sim/enumerate.hpp"
#include "sim/transitions.hpp"

namespace msfam {

namespace {

using cli::UsageError;

struct AccuracyArgs {
  int n = 6;
  double gamma = 0;
  std::int64_t trials = 6000;
  std::int64_t reference_trials = 20000;
  std::uint64_t seed = 1;
  int threads = 0;
  double row_seconds = 300;  // wall cap per jamming row (checked between blocks)
  std::string part = "all";  // jamming | shear | all
  std::string output;
  bool json = false;
};

struct JamMethod {
  std::string label;
  std::string protocol;
  sim::ProtocolOptions opt;
  bool newton = true;
};

std::vector<JamMethod> jamming_grid() {
  std::vector<JamMethod> grid;
  auto add = [&](const std::string& label, const std::string& proto, auto&& tweak) {
    JamMethod m{label, proto, sim::ProtocolOptions::named(proto), true};
    tweak(m.opt);
    grid.push_back(m);
  };
  auto none = [](sim::ProtocolOptions&) {};
  // Reference compression/decompression (docs/methods.md §2): CG, its tolerance loose → tight, the
  // published energy-change criterion, and the other minimizers.
  for (double tol : {1e-5, 1e-7, 1e-9, 1e-11})
    add(fmt::format("reference cg ftol={:g}", tol), "reference",
        [tol](sim::ProtocolOptions& o) { o.minimize.force_tolerance = tol; });
  add("reference cg dE<1e-16 (published)", "reference", [](sim::ProtocolOptions& o) {
    o.minimize.energy_change_per_particle = 1e-16;
  });
  add("reference fire ftol=1e-9", "reference",
      [](sim::ProtocolOptions& o) { o.minimizer = sim::MinimizerKind::FIRE; });
  add("reference lm ftol=1e-9", "reference",
      [](sim::ProtocolOptions& o) { o.minimizer = sim::MinimizerKind::LM; });
  // Fast protocol: first step coarse → fine, tolerance loose → tight, minimizers.
  for (double step : {1e-2, 5e-3, 2e-3, 1e-3, 5e-4})
    add(fmt::format("fast lm step={:g}", step), "fast",
        [step](sim::ProtocolOptions& o) { o.fast_dphi_initial = step; });
  for (double tol : {1e-5, 1e-7, 1e-11})
    add(fmt::format("fast lm step=0.001 ftol={:g}", tol), "fast",
        [tol](sim::ProtocolOptions& o) { o.minimize.force_tolerance = tol; });
  add("fast fire step=0.001", "fast", [](sim::ProtocolOptions& o) { o.minimizer = sim::MinimizerKind::FIRE; });
  add("fast cg step=0.001", "fast", [](sim::ProtocolOptions& o) { o.minimizer = sim::MinimizerKind::CG; });
  (void)none;
  return grid;
}

/// The packing as the catalog would see it without the Newton finish: φ_J, positions and
/// stiffness eigenvalues taken at the protocol's stopping state.
sim::Packing without_newton(const sim::Potential& pot, const sim::Packing& p) {
  sim::Packing q = p;
  q.phi_j = p.phi_protocol;
  q.jam_cell = p.cell;
  q.x_jam = p.x;
  sim::Backbone b;
  b.rattler = p.rattler;
  b.contacts = p.contacts;
  b.size = p.backbone_size;
  Eigen::SelfAdjointEigenSolver<sim::Mat> es(sim::stiffness_matrix(b), Eigen::EigenvaluesOnly);
  q.fingerprint = es.eigenvalues();
  (void)pot;
  return q;
}

/// Loose identity used only to match a row's states to the reference states.
bool loosely_same(const sim::Packing& a, const sim::StateGeometry& ga, const sim::Packing& b,
                  const sim::StateGeometry& gb) {
  if (a.backbone_size != b.backbone_size || std::abs(a.phi_j - b.phi_j) > 1e-6) return false;
  if (a.fingerprint.size() != b.fingerprint.size()) return false;
  const double scale = std::max(a.fingerprint.maxCoeff(), b.fingerprint.maxCoeff());
  if (!((a.fingerprint - b.fingerprint).array().abs() <= 1e-5 * scale).all()) return false;
  return sim::same_state(ga, gb, 1e-5);
}

struct Correctness {
  int found_states = 0, found_classes = 0, matched = 0, missed = 0, extra = 0;
};

Correctness compare(const sim::Catalog& row, const sim::Catalog& ref) {
  Correctness c;
  c.found_states = row.distinct_polarized();
  c.found_classes = row.distinct();
  std::vector<char> hit(ref.states().size(), 0);
  for (const auto& s : row.states()) {
    bool any = false;
    for (std::size_t k = 0; k < ref.states().size(); ++k) {
      const auto& r = ref.states()[k];
      if (loosely_same(s.packing, s.geometry, r.packing, r.geometry)) {
        if (hit[k]) ++c.extra;  // a second row state on one reference state: a split
        hit[k] = 1;
        any = true;
        break;
      }
    }
    if (!any) ++c.extra;  // not in the reference at all (spurious, or the reference is short)
  }
  c.matched = static_cast<int>(std::count(hit.begin(), hit.end(), 1));
  c.missed = static_cast<int>(ref.states().size()) - c.matched;
  return c;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

struct JamRow {
  std::string label, protocol, minimizer;
  bool newton = true;
  double force_tolerance = 0, step = 0;
  std::int64_t trials = 0, ms = 0;
  double cpu = 0, evals_per_ms = 0, hess_per_ms = 0;
  double phi_err_median = 0, phi_err_max = 0;
  Correctness cor;
};

/// Run one method's trials; returns the rows with and without the Newton finish.
std::pair<JamRow, JamRow> run_method(const sim::Potential& pot, const JamMethod& m, const AccuracyArgs& a,
                                     int threads, const sim::Catalog& reference) {
  const std::int64_t block = 256;
  std::vector<sim::Packing> packings(static_cast<std::size_t>(block));
  sim::Catalog with(sim::CatalogOptions{}), without(sim::CatalogOptions{});
  std::vector<double> phi_trial;   // Newton φ_J per MS trial
  std::vector<int> state_trial;    // its state in `with`
  std::vector<double> bias;        // |φ_protocol − φ_J|
  JamRow row;
  row.label = m.label;
  row.protocol = m.protocol;
  row.minimizer = sim::to_string(m.opt.minimizer);
  row.force_tolerance = m.opt.minimize.force_tolerance;
  row.step = m.protocol == "reference" ? m.opt.dphi_initial : m.opt.fast_dphi_initial;
  std::int64_t evals = 0, hess = 0;
  const double wall0 = cli::now_seconds();
  double cpu = 0;
  for (std::int64_t b0 = 0; b0 < a.trials; b0 += block) {
    if (cli::now_seconds() - wall0 > a.row_seconds) break;
    const std::int64_t b1 = std::min(a.trials, b0 + block);
    const double c0 = cli::process_cpu_seconds();
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads)
    for (std::int64_t t = b0; t < b1; ++t)
      packings[static_cast<std::size_t>(t - b0)] = sim::run_trial(pot, a.gamma, m.opt, a.seed, t);
    cpu += cli::process_cpu_seconds() - c0;
    for (std::int64_t t = b0; t < b1; ++t) {
      sim::Packing& p = packings[static_cast<std::size_t>(t - b0)];
      ++row.trials;
      evals += p.evaluations;
      hess += p.hessian_evaluations;
      if (!p.mechanically_stable) continue;
      ++row.ms;
      bias.push_back(std::abs(p.phi_protocol - p.phi_j));
      without.add(without_newton(pot, p), t);
      phi_trial.push_back(p.phi_j);
      state_trial.push_back(with.add(std::move(p), t));
    }
  }
  const double per_ms = row.ms ? 1.0 / static_cast<double>(row.ms) : std::numeric_limits<double>::quiet_NaN();
  row.cpu = cpu;
  row.evals_per_ms = static_cast<double>(evals) * per_ms;
  row.hess_per_ms = static_cast<double>(hess) * per_ms;
  JamRow no = row;
  no.newton = false;
  no.label = m.label + " (no Newton)";
  no.phi_err_median = median(bias);
  no.phi_err_max = bias.empty() ? std::numeric_limits<double>::quiet_NaN() : *std::max_element(bias.begin(), bias.end());
  std::vector<double> spread;
  for (std::size_t k = 0; k < phi_trial.size(); ++k)
    spread.push_back(std::max(1e-17, std::abs(phi_trial[k] - with.states()[static_cast<std::size_t>(state_trial[k])].packing.phi_j)));
  row.phi_err_median = median(spread);
  row.phi_err_max = spread.empty() ? std::numeric_limits<double>::quiet_NaN() : *std::max_element(spread.begin(), spread.end());
  with.finalize();
  without.finalize();
  row.cor = compare(with, reference);
  no.cor = compare(without, reference);
  return {row, no};
}

struct ShearSetting {
  std::string label;
  sim::ShearOptions opt;
};

std::vector<ShearSetting> shear_grid() {
  std::vector<ShearSetting> g;
  auto base = [] { return sim::ShearOptions::for_protocol("fast"); };
  for (double dg : {1e-2, 5e-3, 2e-3, 1e-3}) {
    auto o = base();
    o.dgamma = dg;
    g.push_back({fmt::format("dgamma={:g}", dg), o});
  }
  {
    auto o = base();
    o.event_resolution = 1e-4;
    g.push_back({"dgamma=0.001 resolution=1e-4", o});
  }
  {
    auto o = base();
    o.refine_events = false;
    g.push_back({"dgamma=0.001 no event refinement", o});
  }
  {
    auto o = base();
    o.protocol.minimize.force_tolerance = 1e-6;
    g.push_back({"dgamma=0.001 ftol=1e-6", o});
  }
  return g;
}

/// The reference map: half the default δγ and a 100× finer event resolution. (A first
/// attempt with δγ = 2.5e-4 and force tolerance 1e-11 had used 2.5 CPU minutes without
/// finishing on the loaded machine and was stopped.)
sim::ShearOptions shear_reference() {
  auto o = sim::ShearOptions::for_protocol("fast");
  o.dgamma = 5e-4;
  o.event_resolution = 1e-8;
  return o;
}

struct ShearRow {
  std::string label;
  double dgamma = 0, event_resolution = 0, force_tolerance = 0;
  bool continuation = true, refine = true;
  int starts = 0, wrong = 0, unidentified = 0;
  double cpu = 0;
  std::vector<int> dest;
};

ShearRow run_shear(const sim::Potential& pot, const sim::Catalog& cat, const std::string& label,
                   const sim::ShearOptions& so, int threads) {
  sim::TransitionOptions to;
  to.shear = so;
  to.threads = threads;
  to.follow_new = false;
  const double c0 = cli::process_cpu_seconds();
  const sim::TransitionResult r = sim::transition_map(pot, cat, to);
  ShearRow row;
  row.cpu = cli::process_cpu_seconds() - c0;
  row.label = label;
  row.dgamma = so.dgamma;
  row.event_resolution = so.event_resolution;
  row.force_tolerance = so.protocol.minimize.force_tolerance;
  row.continuation = so.continuation;
  row.refine = so.refine_events;
  row.starts = r.catalog_states;
  row.dest.assign(r.dest.begin(), r.dest.begin() + r.catalog_states);
  for (int d : row.dest) row.unidentified += d < 0 ? 1 : 0;
  return row;
}

void run_accuracy(const AccuracyArgs& a) {
  cli::check_disks("--n", a.n);
  if (a.trials < 1 || a.reference_trials < 1) throw UsageError("--trials and --reference-trials must be >= 1");
  if (a.part != "all" && a.part != "jamming" && a.part != "shear")
    throw UsageError("--part must be jamming, shear or all");
  cli::check_strain("--gamma", a.gamma);
  if (a.output.empty()) throw UsageError("-o BENCH.h5 is required");
  if (a.part == "shear" && a.gamma != 0)
    throw UsageError("--part shear needs --gamma 0 (the map runs from the gamma = 0 catalog)");
  cli::check_output_path(a.output);
  const int threads = cli::resolve_threads(a.threads);
  const sim::Potential pot(sim::Disks::bidisperse(a.n));

  // Reference catalog: the default protocol, many trials.
  sim::EnumerationOptions eo;
  eo.n = a.n;
  eo.gamma = a.gamma;
  eo.seed = a.seed + 1000;  // other streams than the rows'
  eo.trial_end = a.reference_trials;
  eo.threads = threads;
  eo.protocol = sim::ProtocolOptions::named("fast");
  std::cerr << fmt::format("bench accuracy: reference catalog, {} trials\n", a.reference_trials);
  const sim::EnumerationResult ref = sim::enumerate(eo);
  std::cerr << fmt::format("  {}/{} (N_s/N_s^p)\n", ref.catalog.distinct(), ref.catalog.distinct_polarized());

  io::H5Writer out(a.output);
  nlohmann::json report = {{"benchmark", "accuracy"},
                           {"n", a.n},
                           {"gamma", a.gamma},
                           {"threads", threads},
                           {"reference_distinct", ref.catalog.distinct()},
                           {"reference_distinct_polarized", ref.catalog.distinct_polarized()}};
  if (a.part != "shear") {
    std::vector<JamRow> rows;
    for (const auto& m : jamming_grid()) {
      std::cerr << "  jamming: " << m.label << "\n";
      auto [with, without] = run_method(pot, m, a, threads, ref.catalog);
      rows.push_back(with);
      rows.push_back(without);
      if (!a.json)
        for (const JamRow* r : {&with, &without})
          std::cout << fmt::format("{:<44} {:>6} {:>6.3f} {:>10.3g} s/MS {:>9.0f} ev/MS {:>9.2g} {:>9.2g}  {}/{} missed {} extra {}\n",
                                   r->label, r->trials, static_cast<double>(r->ms) / static_cast<double>(r->trials),
                                   r->cpu / static_cast<double>(r->ms), r->evals_per_ms, r->phi_err_median,
                                   r->phi_err_max, r->cor.found_classes, r->cor.found_states, r->cor.missed,
                                   r->cor.extra);
    }
    std::vector<std::string> label, protocol, minimizer;
    std::vector<std::int64_t> newton, trials, ms, found, found_c, missed, extra;
    std::vector<double> cpu, per_ms, evals, hess, err_med, err_max, ftol, step;
    nlohmann::json jrows = nlohmann::json::array();
    for (const auto& r : rows) {
      label.push_back(r.label);
      protocol.push_back(r.protocol);
      minimizer.push_back(r.minimizer);
      newton.push_back(r.newton);
      trials.push_back(r.trials);
      ms.push_back(r.ms);
      found.push_back(r.cor.found_states);
      found_c.push_back(r.cor.found_classes);
      missed.push_back(r.cor.missed);
      extra.push_back(r.cor.extra);
      cpu.push_back(r.cpu);
      per_ms.push_back(r.cpu / static_cast<double>(r.ms));
      evals.push_back(r.evals_per_ms);
      hess.push_back(r.hess_per_ms);
      err_med.push_back(r.phi_err_median);
      err_max.push_back(r.phi_err_max);
      ftol.push_back(r.force_tolerance);
      step.push_back(r.step);
      jrows.push_back({{"label", r.label},
                       {"protocol", r.protocol},
                       {"minimizer", r.minimizer},
                       {"newton", r.newton},
                       {"force_tolerance", r.force_tolerance},
                       {"step", r.step},
                       {"trials", r.trials},
                       {"ms_packings", r.ms},
                       {"ms_yield", static_cast<double>(r.ms) / static_cast<double>(r.trials)},
                       {"cpu_seconds", r.cpu},
                       {"cpu_seconds_per_ms", r.cpu / static_cast<double>(r.ms)},
                       {"evaluations_per_ms", r.evals_per_ms},
                       {"hessians_per_ms", r.hess_per_ms},
                       {"phi_error_median", r.phi_err_median},
                       {"phi_error_max", r.phi_err_max},
                       {"distinct", r.cor.found_classes},
                       {"distinct_polarized", r.cor.found_states},
                       {"missed", r.cor.missed},
                       {"extra", r.cor.extra}});
    }
    out.write_strings("/jamming/label", label);
    out.write_strings("/jamming/protocol", protocol);
    out.write_strings("/jamming/minimizer", minimizer);
    out.write("/jamming/newton", newton);
    out.write("/jamming/force_tolerance", ftol);
    out.write("/jamming/step", step);
    out.write("/jamming/trials", trials);
    out.write("/jamming/ms_packings", ms);
    out.write("/jamming/cpu_seconds", cpu);
    out.write("/jamming/cpu_seconds_per_ms", per_ms);
    out.write("/jamming/evaluations_per_ms", evals);
    out.write("/jamming/hessians_per_ms", hess);
    out.write("/jamming/phi_error_median", err_med);
    out.write("/jamming/phi_error_max", err_max);
    out.write("/jamming/distinct", found_c);
    out.write("/jamming/distinct_polarized", found);
    out.write("/jamming/missed", missed);
    out.write("/jamming/extra", extra);
    report["jamming"] = jrows;
  }
  if (a.part != "jamming" && a.gamma == 0) {
    std::cerr << "  shear: reference map\n";
    const ShearRow refmap = run_shear(pot, ref.catalog, "reference", shear_reference(), threads);
    std::vector<ShearRow> rows;
    for (const auto& s : shear_grid()) {
      std::cerr << "  shear: " << s.label << "\n";
      ShearRow r = run_shear(pot, ref.catalog, s.label, s.opt, threads);
      for (std::size_t k = 0; k < r.dest.size(); ++k)
        r.wrong += (r.dest[k] < 0 || r.dest[k] != refmap.dest[k]) ? 1 : 0;
      rows.push_back(r);
      if (!a.json)
        std::cout << fmt::format("{:<36} {:>10.3g} s/strain/start  wrong {}/{}  unidentified {}\n", r.label,
                                 r.cpu / r.starts, r.wrong, r.starts, r.unidentified);
    }
    rows.push_back(refmap);
    std::vector<std::string> label;
    std::vector<double> dg, res, ftol, cpu, per, wrongf;
    std::vector<std::int64_t> cont, refine, starts, wrong, unid, refdest;
    nlohmann::json srows = nlohmann::json::array();
    for (const auto& r : rows) {
      label.push_back(r.label);
      dg.push_back(r.dgamma);
      res.push_back(r.event_resolution);
      ftol.push_back(r.force_tolerance);
      cont.push_back(r.continuation);
      refine.push_back(r.refine);
      starts.push_back(r.starts);
      wrong.push_back(r.wrong);
      unid.push_back(r.unidentified);
      cpu.push_back(r.cpu);
      per.push_back(r.cpu / std::max(1, r.starts));
      wrongf.push_back(static_cast<double>(r.wrong) / std::max(1, r.starts));
      srows.push_back({{"label", r.label},
                       {"dgamma", r.dgamma},
                       {"event_resolution", r.event_resolution},
                       {"force_tolerance", r.force_tolerance},
                       {"continuation", r.continuation},
                       {"refine_events", r.refine},
                       {"starts", r.starts},
                       {"wrong", r.wrong},
                       {"unidentified", r.unidentified},
                       {"wrong_fraction", wrongf.back()},
                       {"cpu_seconds", r.cpu},
                       {"cpu_seconds_per_unit_strain", per.back()}});
    }
    for (int d : refmap.dest) refdest.push_back(d);
    out.write_strings("/shear/label", label);
    out.write("/shear/dgamma", dg);
    out.write("/shear/event_resolution", res);
    out.write("/shear/force_tolerance", ftol);
    out.write("/shear/continuation", cont);
    out.write("/shear/refine_events", refine);
    out.write("/shear/starts", starts);
    out.write("/shear/wrong", wrong);
    out.write("/shear/unidentified", unid);
    out.write("/shear/cpu_seconds", cpu);
    out.write("/shear/cpu_seconds_per_unit_strain", per);
    out.write("/shear/wrong_fraction", wrongf);
    out.write("/shear/reference_dest", refdest);
    report["shear"] = srows;
  }
  nlohmann::json params = {{"n", a.n},
                           {"gamma", a.gamma},
                           {"trials", a.trials},
                           {"reference_trials", a.reference_trials},
                           {"seed", a.seed},
                           {"threads", threads},
                           {"row_seconds", a.row_seconds},
                           {"part", a.part},
                           {"reference_protocol", io::protocol_parameters(eo.protocol)},
                           {"shear_reference", io::shear_parameters(shear_reference())}};
  cli::write_provenance(out, "bench accuracy", params);
  out.attr("/", "n", static_cast<std::int64_t>(a.n));
  out.attr("/", "gamma", a.gamma);
  out.attr("/", "reference_distinct", static_cast<std::int64_t>(ref.catalog.distinct()));
  out.attr("/", "reference_distinct_polarized", static_cast<std::int64_t>(ref.catalog.distinct_polarized()));
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) > 0) out.attr("/", "load_average", load[0]);
  report["load_average"] = load[0];
  out.commit();
  if (a.json) cli::print_json(report);
}

}  // namespace

/// Register `bench accuracy` under the `bench` command (called from tools/cmd_bench.cpp).
void setup_bench_accuracy(CLI::App& bench) {
  CLI::App* p = bench.add_subcommand("accuracy", "speed against accuracy of the jamming and shear methods");
  auto a = std::make_shared<AccuracyArgs>();
  p->add_option("--n", a->n, "number of disks")->default_val(6);
  p->add_option("--gamma", a->gamma, "strain of the enumeration")->default_val(0.0);
  p->add_option("--trials", a->trials, "trials per jamming method and setting")->default_val(6000);
  p->add_option("--reference-trials", a->reference_trials, "trials of the reference catalog")->default_val(20000);
  p->add_option("--seed", a->seed, "random seed")->default_val(1)->check(cli::seed_validator());
  p->add_option("--row-seconds", a->row_seconds, "wall-time cap per jamming row")->default_val(300);
  p->add_option("--part", a->part, "jamming | shear | all")->default_val("all");
  cli::add_threads_option(*p, a->threads);
  p->add_option("-o,--output", a->output, "output file (HDF5)")->required();
  p->add_flag("--json", a->json, "print JSON on stdout");
  p->callback([a] { run_accuracy(*a); });
}

}  // namespace msfam
