// msfam shear — quasistatic shear at zero pressure of catalog packings (docs/methods.md §5): φ_J(γ)
// per step, contact-network keys, positions at a stride, family-switch events. The file
// (data/schema/trajectory.md) is rewritten atomically every --checkpoint steps and holds
// the full state of every path, so `--resume` continues a killed run to the same result.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>

#include <fmt/core.h>
#include <unistd.h>

#include "io/catalog_file.hpp"
#include "io/cli.hpp"
#include "io/parameters.hpp"
#include "io/h5.hpp"
#include "io/schema_checks.hpp"
#include "sim/shear.hpp"

namespace msfam {
namespace {

using cli::UsageError;

struct ShearArgs {
  std::string input;
  std::vector<int> index;
  bool all = false;
  double gamma_max = 1.0;
  double dgamma = 1e-3;
  // Default re-jam: the reference protocol's φ bisection with LM minimizations (as fast
  // as, and more robust than, "fast" after small strain steps; bench/notes/2026-12-lab-notebook.md "## shear").
  std::string protocol = "reference";
  std::string minimizer = "lm";
  double noise = 0;
  std::uint64_t seed = 1;
  int frame_stride = 10;
  std::int64_t checkpoint = 200;
  bool resume = false;
  bool no_continuation = false;
  bool no_refine = false;
  bool no_rattler_replacement = false;
  int threads = 0;
  std::string output;
  bool json = false;
};


std::int64_t key_bits(std::uint64_t k) {
  std::int64_t v;
  std::memcpy(&v, &k, sizeof v);
  return v;
}
std::uint64_t key_from_bits(std::int64_t v) {
  std::uint64_t k;
  std::memcpy(&k, &v, sizeof k);
  return k;
}

void write_file(const std::string& path, const nlohmann::json& params, int n,
                const std::vector<int>& starts, const std::vector<sim::ShearPath>& paths,
                const std::vector<double>& diameter, bool complete) {
  io::H5Writer out(path);
  cli::write_provenance(out, "shear", params);
  const auto T = static_cast<hsize_t>(paths.size());
  const auto N = static_cast<hsize_t>(n);
  out.attr("/", "n", static_cast<std::int64_t>(n));
  out.attr("/", "trajectories", static_cast<std::int64_t>(T));
  out.attr("/", "complete", static_cast<std::int64_t>(complete));
  out.attr("/", "dgamma", params.at("dgamma").get<double>());
  out.attr("/", "gamma_max", params.at("gamma_max").get<double>());
  out.attr("/", "noise", params.at("noise").get<double>());
  out.attr("/", "protocol", params.at("protocol").get<std::string>());
  std::vector<std::int64_t> st(starts.begin(), starts.end());
  out.write("/trajectories/start", st);
  std::vector<std::int64_t> total, gamma0_dummy;
  std::vector<double> g0, gend;
  for (const auto& p : paths) {
    total.push_back(p.total_steps);
    g0.push_back(p.gamma0);
    gend.push_back(p.gamma_end);
  }
  out.write("/trajectories/total_steps", total);
  out.write("/trajectories/gamma_start", g0);
  out.write("/trajectories/gamma_end", gend);
  out.write("/diameters", diameter);
  // steps
  std::vector<std::int64_t> s_t, s_step, s_ms, s_rec, s_rejam, s_bb, s_nc, s_key;
  std::vector<double> s_g, s_phi, s_php, s_na;
  for (std::size_t t = 0; t < paths.size(); ++t)
    for (const auto& r : paths[t].records) {
      s_t.push_back(static_cast<std::int64_t>(t));
      s_step.push_back(r.step);
      s_g.push_back(r.gamma);
      s_phi.push_back(r.phi_j);
      s_php.push_back(r.phi_protocol);
      s_ms.push_back(r.ms);
      s_rec.push_back(r.recoveries);
      s_rejam.push_back(static_cast<std::int64_t>(r.rejam));
      s_bb.push_back(r.backbone_size);
      s_nc.push_back(r.n_contacts);
      s_key.push_back(key_bits(r.network_key));
      s_na.push_back(r.max_nonaffine);
    }
  out.write("/steps/trajectory", s_t);
  out.write("/steps/step", s_step);
  out.write("/steps/gamma", s_g);
  out.write("/steps/phi_j", s_phi);
  out.write("/steps/phi_protocol", s_php);
  out.write("/steps/ms", s_ms);
  out.write("/steps/recoveries", s_rec);
  out.write("/steps/rejam", s_rejam);
  out.write("/steps/backbone_size", s_bb);
  out.write("/steps/n_contacts", s_nc);
  out.write("/steps/network_key", s_key);
  out.write("/steps/max_nonaffine", s_na);
  // events
  std::vector<std::int64_t> e_t, e_step, e_type, e_nl, e_ng, e_viol, e_probes, e_msb, e_msa, e_ref;
  std::vector<double> e_g, e_lo, e_hi, e_pb, e_pa, e_d, e_pob;
  std::vector<std::int64_t> c_e, c_ch, c_i, c_j, c_m, c_n;
  for (std::size_t t = 0; t < paths.size(); ++t)
    for (const auto& e : paths[t].events) {
      const auto id = static_cast<std::int64_t>(e_t.size());
      e_t.push_back(static_cast<std::int64_t>(t));
      e_step.push_back(e.step);
      e_type.push_back(static_cast<std::int64_t>(e.type));
      e_g.push_back(e.gamma());
      e_lo.push_back(e.gamma_lo);
      e_hi.push_back(e.gamma_hi);
      e_pb.push_back(e.phi_before);
      e_pa.push_back(e.phi_after);
      e_pob.push_back(e.phi_old_branch);
      e_d.push_back(e.displacement);
      e_nl.push_back(static_cast<std::int64_t>(e.lost.size()));
      e_ng.push_back(static_cast<std::int64_t>(e.gained.size()));
      e_viol.push_back(e.phi_violation);
      e_probes.push_back(e.probes);
      e_ref.push_back(e.refined);
      e_msb.push_back(e.ms_before);
      e_msa.push_back(e.ms_after);
      for (int sign : {-1, 1})
        for (const auto& c : sign < 0 ? e.lost : e.gained) {
          c_e.push_back(id);
          c_ch.push_back(sign);
          c_i.push_back(c.i);
          c_j.push_back(c.j);
          c_m.push_back(c.m);
          c_n.push_back(c.n);
        }
    }
  out.write("/events/trajectory", e_t);
  out.write("/events/step", e_step);
  out.write("/events/type", e_type);
  out.write("/events/gamma", e_g);
  out.write("/events/gamma_lo", e_lo);
  out.write("/events/gamma_hi", e_hi);
  out.write("/events/phi_before", e_pb);
  out.write("/events/phi_after", e_pa);
  out.write("/events/phi_old_branch", e_pob);
  out.write("/events/displacement", e_d);
  out.write("/events/n_lost", e_nl);
  out.write("/events/n_gained", e_ng);
  out.write("/events/phi_violation", e_viol);
  out.write("/events/probes", e_probes);
  out.write("/events/refined", e_ref);
  out.write("/events/ms_before", e_msb);
  out.write("/events/ms_after", e_msa);
  out.write("/events/contacts/event", c_e);
  out.write("/events/contacts/change", c_ch);
  out.write("/events/contacts/i", c_i);
  out.write("/events/contacts/j", c_j);
  out.write("/events/contacts/m", c_m);
  out.write("/events/contacts/n", c_n);
  // frames
  std::vector<std::int64_t> f_t, f_step;
  std::vector<double> f_g, f_L, f_x;
  for (std::size_t t = 0; t < paths.size(); ++t)
    for (const auto& f : paths[t].frames) {
      f_t.push_back(static_cast<std::int64_t>(t));
      f_step.push_back(f.step);
      f_g.push_back(f.cell.gamma);
      f_L.push_back(f.cell.L);
      for (Eigen::Index i = 0; i < f.x.size(); ++i) f_x.push_back(f.x[i]);
    }
  out.write("/frames/trajectory", f_t);
  out.write("/frames/step", f_step);
  out.write("/frames/gamma", f_g);
  out.write("/frames/box_length", f_L);
  out.write("/frames/positions", f_x, {static_cast<hsize_t>(f_t.size()), N, 2});
  // the state every path continues from
  std::vector<double> x, L, g;
  std::vector<std::int64_t> w, step;
  for (const auto& p : paths) {
    for (Eigen::Index i = 0; i < p.current.x.size(); ++i) x.push_back(p.current.x[i]);
    w.insert(w.end(), p.current.wrap.begin(), p.current.wrap.end());
    L.push_back(p.current.cell.L);
    g.push_back(p.current.cell.gamma);
    step.push_back(p.current.step);
  }
  out.write("/state/positions", x, {T, N, 2});
  out.write("/state/wrap", w, {T, N, 2});
  out.write("/state/box_length", L);
  out.write("/state/gamma", g);
  out.write("/state/step", step);
  out.commit();
}

/// Restore paths from a (checkpoint) file written by write_file.
std::vector<sim::ShearPath> read_paths(const std::string& path, const sim::Potential& pot,
                                       const sim::ShearOptions& opt, int frame_stride) {
  const io::H5Reader in(path);
  const int n = pot.n();
  io::validate_trajectory_file(in, n);
  const auto start = in.read_int("/trajectories/start");
  const auto total = in.read_int("/trajectories/total_steps");
  const auto g0 = in.read_double("/trajectories/gamma_start");
  const auto gend = in.read_double("/trajectories/gamma_end");
  const std::size_t T = start.size();
  std::vector<sim::ShearPath> paths(T);
  for (std::size_t t = 0; t < T; ++t) {
    paths[t].total_steps = total.data[t];
    paths[t].gamma0 = g0.data[t];
    paths[t].gamma_end = gend.data[t];
    paths[t].frame_stride = frame_stride;
  }
  {
    const auto tr = in.read_int("/steps/trajectory"), st = in.read_int("/steps/step"),
               ms = in.read_int("/steps/ms"), rec = in.read_int("/steps/recoveries"),
               rj = in.read_int("/steps/rejam"), bb = in.read_int("/steps/backbone_size"),
               nc = in.read_int("/steps/n_contacts"), key = in.read_int("/steps/network_key");
    const auto g = in.read_double("/steps/gamma"), phi = in.read_double("/steps/phi_j"),
               php = in.read_double("/steps/phi_protocol"), na = in.read_double("/steps/max_nonaffine");
    for (std::size_t k = 0; k < tr.size(); ++k) {
      sim::ShearRecord r;
      r.step = st.data[k];
      r.gamma = g.data[k];
      r.phi_j = phi.data[k];
      r.phi_protocol = php.data[k];
      r.ms = ms.data[k] != 0;
      r.recoveries = static_cast<int>(rec.data[k]);
      r.rejam = static_cast<sim::Rejam>(rj.data[k]);
      r.backbone_size = static_cast<int>(bb.data[k]);
      r.n_contacts = static_cast<int>(nc.data[k]);
      r.network_key = key_from_bits(key.data[k]);
      r.max_nonaffine = na.data[k];
      paths[static_cast<std::size_t>(tr.data[k])].records.push_back(r);
    }
  }
  {
    const auto tr = in.read_int("/events/trajectory"), st = in.read_int("/events/step"),
               ty = in.read_int("/events/type"), viol = in.read_int("/events/phi_violation"),
               pr = in.read_int("/events/probes"), rf = in.read_int("/events/refined"), msb = in.read_int("/events/ms_before"),
               msa = in.read_int("/events/ms_after");
    const auto lo = in.read_double("/events/gamma_lo"), hi = in.read_double("/events/gamma_hi"),
               pb = in.read_double("/events/phi_before"), pa = in.read_double("/events/phi_after"),
               d = in.read_double("/events/displacement");
    // (absent in files written before 2026-12-13 22:00 UTC: NaN, i.e. no reference recorded)
    const bool has_pob = in.exists("/events/phi_old_branch");
    const auto pob = has_pob ? in.read_double("/events/phi_old_branch") : decltype(d){};
    const auto ce = in.read_int("/events/contacts/event"), ch = in.read_int("/events/contacts/change"),
               ci = in.read_int("/events/contacts/i"), cj = in.read_int("/events/contacts/j"),
               cm = in.read_int("/events/contacts/m"), cn = in.read_int("/events/contacts/n");
    std::vector<sim::ShearEvent> events(tr.size());
    for (std::size_t k = 0; k < tr.size(); ++k) {
      auto& e = events[k];
      e.step = st.data[k];
      e.type = static_cast<sim::EventType>(ty.data[k]);
      e.gamma_lo = lo.data[k];
      e.gamma_hi = hi.data[k];
      e.phi_before = pb.data[k];
      e.phi_after = pa.data[k];
      e.displacement = d.data[k];
      e.phi_violation = viol.data[k] != 0;
      if (has_pob) e.phi_old_branch = pob.data[k];
      e.probes = static_cast<int>(pr.data[k]);
      e.refined = rf.data[k] != 0;
      e.ms_before = msb.data[k] != 0;
      e.ms_after = msa.data[k] != 0;
    }
    for (std::size_t c = 0; c < ce.size(); ++c) {
      const sim::LabeledContact lc{static_cast<int>(ci.data[c]), static_cast<int>(cj.data[c]),
                                   static_cast<int>(cm.data[c]), static_cast<int>(cn.data[c])};
      auto& e = events[static_cast<std::size_t>(ce.data[c])];
      (ch.data[c] < 0 ? e.lost : e.gained).push_back(lc);
    }
    for (std::size_t k = 0; k < tr.size(); ++k)
      paths[static_cast<std::size_t>(tr.data[k])].events.push_back(std::move(events[k]));
  }
  {
    const auto tr = in.read_int("/frames/trajectory"), st = in.read_int("/frames/step");
    const auto g = in.read_double("/frames/gamma"), L = in.read_double("/frames/box_length"),
               x = in.read_double("/frames/positions");
    for (std::size_t k = 0; k < tr.size(); ++k)
      paths[static_cast<std::size_t>(tr.data[k])].frames.push_back(
          {st.data[k], sim::Cell{L.data[k], g.data[k]},
           Eigen::Map<const sim::Vec>(x.data.data() + k * 2 * static_cast<std::size_t>(n), 2 * n)});
  }
  const auto x = in.read_double("/state/positions");
  const auto w = in.read_int("/state/wrap");
  const auto L = in.read_double("/state/box_length");
  const auto g = in.read_double("/state/gamma");
  const auto st = in.read_int("/state/step");
  for (std::size_t t = 0; t < T; ++t) {
    sim::ShearState& s = paths[t].current;
    s.step = st.data[t];
    s.cell = {L.data[t], g.data[t]};
    s.x = Eigen::Map<const sim::Vec>(x.data.data() + t * 2 * static_cast<std::size_t>(n), 2 * n);
    s.wrap.assign(w.data.begin() + static_cast<long>(t * 2 * static_cast<std::size_t>(n)),
                  w.data.begin() + static_cast<long>((t + 1) * 2 * static_cast<std::size_t>(n)));
    sim::evaluate(pot, s, opt);
    if (!paths[t].records.empty()) {
      s.recoveries = paths[t].records.back().recoveries;
      s.rejam = paths[t].records.back().rejam;
    }
  }
  return paths;
}

/// Steps of one trajectory beyond which a run is refused as a typo (1e8 steps of the
/// N = 6 system take days; the step count must also fit the int64 step counters).
constexpr double kMaxShearSteps = 1e8;

nlohmann::json run_params(const ShearArgs& a, const sim::ShearOptions& opt, const std::vector<int>& starts) {
  nlohmann::json j = {{"input", a.input},       {"starts", starts}, {"gamma_max", a.gamma_max},
                      {"dgamma", a.dgamma},     {"protocol", a.protocol}, {"noise", a.noise},
                      {"seed", a.seed},         {"frame_stride", a.frame_stride}};
  j.update(io::shear_parameters(opt));
  return j;
}

void run_shear(const ShearArgs& a) {
  if (a.input.empty()) throw UsageError("--in CATALOG.h5 is required");
  if (a.output.empty()) throw UsageError("-o FILE.h5 is required");
  if (a.all == !a.index.empty()) throw UsageError("give exactly one of --index I (repeatable) or --all");
  cli::check_strain("--gamma-max", a.gamma_max);
  if (!(a.dgamma > 0 && a.dgamma <= 0.1)) throw UsageError("--dgamma must be in (0, 0.1]");
  if (!(a.noise >= 0) || !std::isfinite(a.noise)) throw UsageError("--noise must be >= 0");
  if (a.frame_stride < 0) throw UsageError("--frame-stride must be >= 0");
  if (a.checkpoint < 1) throw UsageError("--checkpoint must be >= 1");
  sim::ShearOptions opt;
  try {
    opt = sim::ShearOptions::for_protocol(a.protocol);
    if (!a.minimizer.empty()) opt.protocol.set_minimizer(a.minimizer);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  opt.dgamma = a.dgamma;
  opt.noise = a.noise;
  opt.seed = a.seed;
  opt.continuation = !a.no_continuation;
  opt.refine_events = !a.no_refine;
  opt.rattler_replacement = !a.no_rattler_replacement;
  if (const std::string why = opt.validate(); !why.empty()) throw UsageError(why);
  cli::check_output_path(a.output, {a.input});
  io::CatalogRun cat;
  try {
    cat = io::read_catalog(a.input);
  } catch (const std::exception& e) {
    throw UsageError(std::string("cannot read catalog: ") + e.what());
  }
  const auto& states = cat.result.catalog.states();
  const int K = static_cast<int>(states.size());
  if (K == 0) throw UsageError("catalog has no states");
  std::vector<int> starts;
  if (a.all)
    for (int k = 0; k < K; ++k) starts.push_back(k);
  else
    for (int i : a.index) {
      if (i < 0 || i >= K) throw UsageError(fmt::format("--index {} is out of range [0, {})", i, K));
      starts.push_back(i);
    }
  for (int s : starts)
    if (!(a.gamma_max > states[static_cast<std::size_t>(s)].packing.cell.gamma))
      throw UsageError("--gamma-max must exceed the catalog's strain");
  for (int s : starts)
    if ((a.gamma_max - states[static_cast<std::size_t>(s)].packing.cell.gamma) / a.dgamma > kMaxShearSteps)
      throw UsageError(fmt::format("--gamma-max / --dgamma would take more than {:g} steps per trajectory", kMaxShearSteps));
  const std::vector<double> diameter = states.front().packing.diameter;
  const sim::Potential pot(sim::Disks{diameter}, sim::PairLaw{cat.alpha});
  const nlohmann::json params = run_params(a, opt, starts);
  const int threads = cli::resolve_threads(a.threads);

  std::vector<sim::ShearPath> paths;
  bool resumed = false;
  if (a.resume && !std::filesystem::exists(a.output))
    std::fprintf(stderr, "msfam: warning: --resume: %s does not exist yet; starting from the catalog\n", a.output.c_str());
  if (a.resume && std::filesystem::exists(a.output)) {
    io::allow_rewrite(a.output);  // continued in place
    try {
      const io::H5Reader in(a.output);
      const auto stored = nlohmann::json::parse(in.attr_string("/", "parameters"));
      if (stored != params) throw UsageError("--resume: " + a.output + " was made with other parameters");
    } catch (const UsageError&) {
      throw;
    } catch (const std::exception& e) {
      throw UsageError("--resume: cannot read " + a.output + ": " + e.what());
    }
    paths = read_paths(a.output, pot, opt, a.frame_stride);
    resumed = true;
  } else {
    for (int s : starts) {
      const auto& p = states[static_cast<std::size_t>(s)].packing;
      paths.push_back(sim::start_path(sim::initial_state(pot, p.cell, p.x, opt), a.gamma_max,
                                      a.frame_stride, opt));
    }
  }
  const double t0 = cli::now_seconds();
  std::int64_t remaining = 0;
  for (const auto& p : paths) remaining += p.total_steps - p.current.step;
  cli::Progress progress("shear", remaining);
  const auto T = static_cast<std::int64_t>(paths.size());
  auto all_done = [&] {
    for (const auto& p : paths)
      if (!p.done()) return false;
    return true;
  };
  while (!all_done()) {
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (std::int64_t t = 0; t < T; ++t) {
      auto& p = paths[static_cast<std::size_t>(t)];
      sim::ShearOptions po = opt;
      po.stream = static_cast<std::uint64_t>(starts[static_cast<std::size_t>(t)]) << 32;
      const std::int64_t before = p.current.step;
      sim::advance_path(pot, p, a.checkpoint, po);
      progress.tick(p.current.step - before);
    }
    write_file(a.output, params, cat.n, starts, paths, diameter, all_done());
  }
  if (paths.empty() || resumed) write_file(a.output, params, cat.n, starts, paths, diameter, true);
  progress.finish();
  const double seconds = cli::now_seconds() - t0;
  std::int64_t jumps = 0, kinks = 0, cont = 0, viol = 0, notms = 0, steps = 0;
  for (const auto& p : paths) {
    for (const auto& e : p.events) {
      jumps += e.type == sim::EventType::Jump;
      kinks += e.type == sim::EventType::Kink;
      cont += e.type == sim::EventType::Continuous;
      viol += e.phi_violation;
    }
    for (const auto& r : p.records) notms += !r.ms;
    steps += p.current.step;
  }
  if (a.json) {
    cli::print_json({{"n", cat.n},
                     {"trajectories", paths.size()},
                     {"steps", steps},
                     {"jumps", jumps},
                     {"kinks", kinks},
                     {"continuous", cont},
                     {"jump_phi_violations", viol},
                     {"not_ms_steps", notms},
                     {"resumed", resumed},
                     {"seconds", seconds},
                     {"protocol", a.protocol},
                     {"dgamma", a.dgamma},
                     {"gamma_max", a.gamma_max},
                     {"noise", a.noise},
                     {"seed", a.seed}});
  } else {
    std::cout << fmt::format("N = {}  {} trajectories  {} steps  {} jumps  {} kinks  {} other  "
                             "{} jumps lowering phi_J  {} non-MS steps  {:.2f} s{}\n",
                             cat.n, paths.size(), steps, jumps, kinks, cont, viol, notms, seconds,
                             resumed ? "  (resumed)" : "");
  }
}

void setup_shear(CLI::App& app) {
  auto a = std::make_shared<ShearArgs>();
  app.add_option("--in", a->input, "catalog of MS packings (enumerate)")->required();
  app.add_option("--index", a->index, "catalog state to shear (repeatable)");
  app.add_flag("--all", a->all, "shear every catalog state");
  app.add_option("--gamma-max", a->gamma_max, "final strain")->default_val(1.0);
  app.add_option("--dgamma", a->dgamma, "strain step")->default_val(1e-3);
  app.add_option("--protocol", a->protocol, "re-jam protocol: reference | fast | fast-adaptive | fast-coarse (sim::ProtocolOptions::named)")->default_val("reference");
  app.add_option("--minimizer", a->minimizer, "minimizer of the re-jams: cg | fire | lm | gn (cg = the published reference protocol; gn = lm on the Gauss-Newton matrix)")->default_val("lm");
  app.add_option("--noise", a->noise, "Gaussian displacement width after each step (small diameters)")->default_val(0.0);
  app.add_option("--seed", a->seed, "noise seed")->default_val(1)->check(cli::seed_validator());
  app.add_option("--frame-stride", a->frame_stride, "store positions every K steps (0: never)")->default_val(10);
  app.add_option("--checkpoint", a->checkpoint, "rewrite the output every K steps")->default_val(200);
  app.add_flag("--resume", a->resume, "continue the run stored in the output file");
  app.add_flag("--no-continuation", a->no_continuation, "re-jam with the protocol at every step");
  app.add_flag("--no-refine", a->no_refine, "do not bisect event strains");
  app.add_flag("--no-rattler-replacement", a->no_rattler_replacement,
               "do not re-place rattlers that overlap their cage when a continued network fails to be placed");
  cli::add_threads_option(app, a->threads);
  app.add_option("-o,--output", a->output, "trajectory file (HDF5, data/schema/trajectory.md)")->required();
  app.add_flag("--json", a->json, "print a JSON summary on stdout");
  app.callback([a] { run_shear(*a); });
}

const bool registered = cli::register_command(
    {"shear", "quasistatic shear of catalog packings: phi_J(gamma), events", setup_shear});

}  // namespace
}  // namespace msfam
