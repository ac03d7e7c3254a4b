// msfam master — master-equation models (markov/): the tapping model of docs/methods.md §8
// (`master tap`), sweeps over its parameters (`master sweep`) and Markov chains estimated
// from the transition counts of `msfam transitions` (`master chain`).
// File schemas: data/schema/tapping.md. Parameters, defaults and their reasons:
// markov/tapping.hpp and markov/README.md.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <fmt/core.h>

#include "io/cli.hpp"
#include "io/h5.hpp"
#include "markov/chain.hpp"
#include "markov/sweep.hpp"
#include "markov/tapping.hpp"

namespace {

using msfam::cli::UsageError;
namespace mk = msfam::markov;

nlohmann::json read_json_file(const std::string& path, const char* what) {
  std::ifstream in(path);
  if (!in) throw UsageError(fmt::format("cannot read {} file {}", what, path));
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) throw UsageError(fmt::format("{} file {} is not valid JSON", what, path));
  return j;
}

// The model options shared by `tap` and `sweep`: --params FILE and --KEY VALUE per key.
struct ModelOptions {
  std::string params_file;
  std::map<std::string, std::string> values;  // key -> text given on the command line

  void add(CLI::App& app) {
    app.add_option("--params", params_file, "JSON object of model/protocol parameters")
        ->check(CLI::ExistingFile);
    const mk::TapParams defaults;
    const auto dj = defaults.to_json();
    for (const auto& key : mk::TapParams::keys()) {
      std::string name = key.name;
      std::string names = "--" + name;
      std::string dashed = name;
      for (auto& ch : dashed)
        if (ch == '_') ch = '-';
      if (dashed != name) names += ",--" + dashed;
      app.add_option_function<std::string>(
             names, [this, name](const std::string& v) { values[name] = v; },
             fmt::format("{} [default {}]", key.help, dj.at(name).dump()))
          ->type_name("VALUE");
    }
  }

  [[nodiscard]] mk::TapParams resolve() const {
    mk::TapParams p;
    try {
      if (!params_file.empty()) p.apply(read_json_file(params_file, "parameter"));
      for (const auto& [k, v] : values) p.set_text(k, v);
      p.validate();
    } catch (const mk::InvalidParameter& e) {
      throw UsageError(e.what());
    }
    return p;
  }
};

std::vector<double> to_vec(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

// ---------------------------------------------------------------------------------------
// master tap
// ---------------------------------------------------------------------------------------
struct TapOptions {
  ModelOptions model;
  std::string output;
  bool json = false;
  int threads = 0;
};

void run_tap(const TapOptions& o) {
  const mk::TapParams p = o.model.resolve();
  const int threads = msfam::cli::resolve_threads(o.threads);
  std::unique_ptr<mk::TapModel> model;
  try {
    model = std::make_unique<mk::TapModel>(p);
  } catch (const mk::InvalidParameter& e) {
    throw UsageError(e.what());
  }
  msfam::cli::check_output_path(o.output);
  msfam::io::H5Writer out(o.output);  // fails early if the output cannot be created
  mk::TapResult r;
  {
    msfam::cli::Progress bar("master tap", p.total_steps());
    std::int64_t last = 0;
    r = model->run(threads, [&](std::int64_t done) {
      bar.tick(done - last);
      last = done;
    });
  }
  const int n = p.lambda_values, ramps = r.ramps, m = p.m;
  std::vector<double> grid(n), branch(static_cast<std::size_t>(ramps) * n);
  std::vector<std::int64_t> direction(ramps);
  for (int i = 0; i < n; ++i) grid[i] = p.lambda_at(i);
  for (int ramp = 0; ramp < ramps; ++ramp) {
    direction[ramp] = ramp % 2 == 0 ? 1 : -1;
    for (int i = 0; i < n; ++i) {
      const int in_time = ramp % 2 == 0 ? i : n - 1 - i;
      branch[static_cast<std::size_t>(ramp) * n + i] = r.plateau_phi[static_cast<std::size_t>(ramp) * n + in_time];
    }
  }
  std::vector<double> volumes(static_cast<std::size_t>(p.subdomains) * m);
  for (int j = 0; j < p.subdomains; ++j)
    for (int k = 0; k < m; ++k) volumes[static_cast<std::size_t>(j) * m + k] = model->volume(j, k);
  using Dims = msfam::io::Dims;
  const auto T = static_cast<hsize_t>(r.lambda.size());
  out.write("/tap/step/lambda", r.lambda, Dims{T});
  out.write("/tap/step/volume", r.volume, Dims{T});
  out.write("/tap/step/phi", r.phi, Dims{T});
  out.write("/tap/step/entropy", r.entropy, Dims{T});
  out.write("/tap/plateau/lambda", r.plateau_lambda);
  out.write("/tap/plateau/phi", r.plateau_phi);
  out.write("/tap/plateau/volume", r.plateau_volume);
  out.write("/tap/plateau/entropy", r.plateau_entropy);
  out.write("/tap/plateau/ramp", r.plateau_ramp);
  out.write("/tap/plateau/end_step", r.plateau_end_step);
  out.write("/tap/branch/lambda", grid);
  out.write("/tap/branch/phi", branch, Dims{static_cast<hsize_t>(ramps), static_cast<hsize_t>(n)});
  out.write("/tap/branch/direction", direction);
  out.write("/tap/subdomain/volume", volumes, Dims{static_cast<hsize_t>(p.subdomains), static_cast<hsize_t>(m)});
  out.write("/tap/subdomain/final_p", r.final_p, Dims{static_cast<hsize_t>(p.subdomains), static_cast<hsize_t>(m)});
  const auto mj = r.metrics.to_json();
  out.attr("/tap", "gap", r.metrics.gap);
  out.attr("/tap", "hysteresis_area", r.metrics.hysteresis_area);
  out.attr("/tap", "reversible_slope", r.metrics.reversible_slope);
  out.attr("/tap", "steps_to_reversible", r.metrics.steps_to_reversible);
  out.attr("/tap", "steps", r.metrics.steps);
  out.attr("/tap", "C", r.C);
  out.attr("/tap", "max_step_mass_change", r.max_step_mass_change);
  out.attr("/tap", "max_mass_error", r.max_mass_error);
  out.attr("/tap", "min_probability", r.min_probability);
  out.attr("/tap", "seconds", r.seconds);
  out.attr("/tap", "threads", static_cast<std::int64_t>(threads));
  msfam::cli::write_provenance(out, "master tap", p.to_json());
  out.commit();
  if (o.json) {
    nlohmann::json j = mj;
    j["output"] = o.output;
    j["C"] = r.C;
    j["phi_first"] = r.plateau_phi.front();
    j["phi_last"] = r.plateau_phi.back();
    j["max_step_mass_change"] = r.max_step_mass_change;
    j["max_mass_error"] = r.max_mass_error;
    j["min_probability"] = r.min_probability;
    j["seconds"] = r.seconds;
    j["threads"] = threads;
    j["parameters"] = p.to_json();
    msfam::cli::print_json(j);
  }
}

// ---------------------------------------------------------------------------------------
// master sweep
// ---------------------------------------------------------------------------------------
struct SweepOptions {
  ModelOptions model;
  std::vector<std::string> grid;
  std::string list_file;
  bool independent_seeds = false;
  std::string output;
  bool json = false;
  int threads = 0;
};

void run_sweep_cmd(const SweepOptions& o) {
  const mk::TapParams base = o.model.resolve();
  const int threads = msfam::cli::resolve_threads(o.threads);
  if (o.grid.empty() == o.list_file.empty())
    throw UsageError("master sweep needs either --grid KEY=... (repeatable) or --list FILE.json");
  mk::SweepSpec spec;
  try {
    if (!o.grid.empty()) {
      std::vector<mk::SweepAxis> axes;
      for (const auto& g : o.grid) axes.push_back(mk::parse_axis(g));
      spec = mk::sweep_grid(base, axes);
    } else {
      spec = mk::sweep_list(base, read_json_file(o.list_file, "sweep list"));
    }
    spec.independent_seeds = o.independent_seeds;
    for (std::size_t i = 0; i < spec.runs(); ++i) (void)spec.run_params(i);
  } catch (const mk::InvalidParameter& e) {
    throw UsageError(e.what());
  }
  msfam::cli::check_output_path(o.output, {o.list_file});
  msfam::io::H5Writer out(o.output);
  mk::SweepResult r;
  {
    msfam::cli::Progress bar("master sweep", static_cast<std::int64_t>(spec.runs()));
    try {
      r = mk::run_sweep(spec, threads, [&] { bar.tick(); });
    } catch (const mk::InvalidParameter& e) {
      throw UsageError(e.what());
    }
  }
  const std::size_t runs = spec.runs(), nk = spec.keys.size();
  std::vector<double> values(runs * nk, std::numeric_limits<double>::quiet_NaN());
  std::vector<std::string> values_json(runs);
  std::vector<double> gap(runs), area(runs), slope(runs), seconds(runs);
  std::vector<std::int64_t> reach(runs), steps(runs), seeds(runs);
  nlohmann::json runs_json = nlohmann::json::array();
  for (std::size_t i = 0; i < runs; ++i) {
    nlohmann::json pj;
    for (std::size_t k = 0; k < nk; ++k) {
      const auto& v = spec.points[i][k];
      if (v.is_number()) values[i * nk + k] = v.get<double>();
      else if (v.is_boolean()) values[i * nk + k] = v.get<bool>() ? 1 : 0;
      pj[spec.keys[k]] = v;
    }
    values_json[i] = pj.dump();
    const auto& mt = r.metrics[i];
    gap[i] = mt.gap;
    area[i] = mt.hysteresis_area;
    slope[i] = mt.reversible_slope;
    reach[i] = mt.steps_to_reversible;
    steps[i] = mt.steps;
    seconds[i] = r.seconds[i];
    seeds[i] = static_cast<std::int64_t>(spec.run_params(i).seed);
    runs_json.push_back({{"parameters", pj}, {"metrics", mt.to_json()}});
  }
  using Dims = msfam::io::Dims;
  out.write_strings("/sweep/keys", spec.keys);
  out.write("/sweep/values", values, Dims{static_cast<hsize_t>(runs), static_cast<hsize_t>(nk)});
  out.write_strings("/sweep/values_json", values_json);
  out.write("/sweep/grid_shape", spec.grid_shape);
  out.write("/sweep/gap", gap);
  out.write("/sweep/hysteresis_area", area);
  out.write("/sweep/reversible_slope", slope);
  out.write("/sweep/steps_to_reversible", reach);
  out.write("/sweep/steps", steps);
  out.write("/sweep/C", r.C);
  out.write("/sweep/seconds", seconds);
  out.write("/sweep/seed", seeds);
  bool same = true;
  for (const auto& v : r.plateau_phi) same = same && v.size() == r.plateau_phi[0].size();
  if (same && !r.plateau_phi.empty()) {
    std::vector<double> flat;
    for (const auto& v : r.plateau_phi) flat.insert(flat.end(), v.begin(), v.end());
    out.write("/sweep/plateau_phi", flat,
              Dims{static_cast<hsize_t>(runs), static_cast<hsize_t>(r.plateau_phi[0].size())});
  }
  out.attr("/sweep", "runs", static_cast<std::int64_t>(runs));
  out.attr("/sweep", "independent_seeds", static_cast<std::int64_t>(spec.independent_seeds));
  out.attr("/sweep", "seconds", r.seconds_total);
  out.attr("/sweep", "threads", static_cast<std::int64_t>(threads));
  nlohmann::json params = base.to_json();
  params["sweep_keys"] = spec.keys;
  params["sweep_grid"] = o.grid;
  params["sweep_list"] = o.list_file;
  params["independent_seeds"] = spec.independent_seeds;
  msfam::cli::write_provenance(out, "master sweep", params);
  out.commit();
  if (o.json) {
    msfam::cli::print_json({{"output", o.output},
                            {"runs", runs},
                            {"keys", spec.keys},
                            {"grid_shape", spec.grid_shape},
                            {"seconds", r.seconds_total},
                            {"threads", threads},
                            {"results", runs_json}});
  }
}

// ---------------------------------------------------------------------------------------
// master chain
// ---------------------------------------------------------------------------------------
struct ChainOptions {
  std::string input, output;
  double threshold = 1e-6;
  double tol = 1e-14;
  std::int64_t max_iter = 0;  // 0 = auto: a budget of ~5·10^8 multiply-adds
  double max_lu_gb = 2.0;
  bool json = false;
  int threads = 0;
};

void run_chain(const ChainOptions& o) {
  if (!(o.threshold >= 0)) throw UsageError(fmt::format("--threshold must be >= 0, got {}", o.threshold));
  if (!(o.tol > 0)) throw UsageError(fmt::format("--tol must be > 0, got {}", o.tol));
  if (o.max_iter < 0) throw UsageError(fmt::format("--max-iter must be >= 0, got {}", o.max_iter));
  if (!(o.max_lu_gb > 0)) throw UsageError(fmt::format("--max-lu-gb must be > 0, got {}", o.max_lu_gb));
  const int threads = msfam::cli::resolve_threads(o.threads);
  msfam::cli::check_output_path(o.output, {o.input});
  std::unique_ptr<msfam::io::H5Reader> in;
  try {
    in = std::make_unique<msfam::io::H5Reader>(o.input);
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
  for (const char* d : {"/map/transitions/from", "/map/transitions/to", "/map/transitions/count"})
    if (!in->exists(d)) throw UsageError(fmt::format("{} has no dataset {} (see data/schema/map.md)", o.input, d));
  const auto from = in->read_int("/map/transitions/from");
  const auto to = in->read_int("/map/transitions/to");
  const auto count = in->read_int("/map/transitions/count");
  std::int64_t K = in->has_attr("/", "states") ? in->attr_int("/", "states") : 0;
  // The states attribute must be the map's size (data/schema/map.md), not just an upper
  // bound on the transition indices: a larger value would add absorbing phantom states.
  if (in->exists("/map/dest")) {
    const auto dest = in->read_int("/map/dest");
    if (K != static_cast<std::int64_t>(dest.size()))
      throw msfam::io::InputError(fmt::format("{}: attribute states = {} but /map/dest has {} entries", o.input, K, dest.size()));
  }
  mk::Chain c;
  try {
    c = mk::chain_from_counts(K, from.data, to.data, count.data);
  } catch (const std::invalid_argument& e) {
    throw UsageError(fmt::format("{}: {}", o.input, e.what()));
  }
  K = c.states;
  msfam::cli::Progress bar("master chain", 2);
  std::string direct_skipped;
  mk::StationaryResult direct;
  try {
    direct = mk::stationary_direct(c, {}, o.max_lu_gb * 1e9);
  } catch (const mk::DirectSolveTooLarge& e) {
    direct_skipped = e.what();  // π then comes from power iteration alone
  }
  bar.tick();
  // Power iteration is the check, and it can be slow (a deterministic map with a
  // transient of 5·10^5 steps needs more than 5·10^5 iterations): by default it gets a
  // budget of about 5·10^8 multiply-adds (seconds; random access makes one iteration on a
  // 10^6-state random map cost ~10 ms); power_converged reports whether
  // it finished within it.
  const std::int64_t max_iter =
      o.max_iter > 0 ? o.max_iter
                     : std::max<std::int64_t>(1000, static_cast<std::int64_t>(5e8 / static_cast<double>(c.P.nonZeros())));
  const auto power = mk::stationary_power(c, o.tol, max_iter, {}, threads);
  bar.tick();
  bar.finish();
  if (!direct_skipped.empty()) {
    std::fprintf(stderr, "msfam: warning: %s; using power iteration%s\n", direct_skipped.c_str(),
                 power.converged ? "" : " (not converged: raise --max-iter)");
    direct.pi = power.pi;
    direct.residual = power.residual;
    direct.method = "power";
  }
  const double diff = direct_skipped.empty() ? (direct.pi - power.pi).lpNorm<1>()
                                             : std::numeric_limits<double>::quiet_NaN();
  const auto cl = mk::chain_classes(c);
  const std::int64_t significant = mk::significant_states(direct.pi, o.threshold);
  std::int64_t unobserved = 0;
  for (auto b : c.observed) unobserved += b == 0;

  msfam::io::H5Writer out(o.output);
  out.write("/chain/pi", to_vec(direct.pi));
  if (direct_skipped.empty()) out.write("/chain/pi_direct", to_vec(direct.pi));
  out.write("/chain/pi_power", to_vec(power.pi));
  out.write("/chain/observed", c.observed);
  std::vector<std::int64_t> closed(cl.closed_id.begin(), cl.closed_id.end());
  std::vector<std::int64_t> comp(cl.component.begin(), cl.component.end());
  out.write("/chain/closed_class", closed);
  out.write("/chain/component", comp);
  std::vector<std::int64_t> row, col;
  std::vector<double> val;
  for (int i = 0; i < c.P.outerSize(); ++i)
    for (mk::SparseRM::InnerIterator it(c.P, i); it; ++it) {
      row.push_back(it.row());
      col.push_back(it.col());
      val.push_back(it.value());
    }
  out.write("/chain/P/row", row);
  out.write("/chain/P/col", col);
  out.write("/chain/P/value", val);
  double mean_phi = std::numeric_limits<double>::quiet_NaN();
  if (in->exists("/map/phi_j")) {
    const auto phi = in->read_double("/map/phi_j");
    if (static_cast<std::int64_t>(phi.size()) == K) {
      mean_phi = 0;
      for (std::int64_t i = 0; i < K; ++i) mean_phi += direct.pi[i] * phi.data[static_cast<std::size_t>(i)];
    }
  }
  out.attr("/chain", "states", K);
  out.attr("/chain", "observations", c.observations);
  out.attr("/chain", "unobserved_states", unobserved);
  out.attr("/chain", "closed_classes", static_cast<std::int64_t>(cl.closed_classes));
  out.attr("/chain", "transient_states", cl.transient);
  out.attr("/chain", "significant_states", significant);
  out.attr("/chain", "significant_fraction", static_cast<double>(significant) / static_cast<double>(K));
  out.attr("/chain", "threshold", o.threshold);
  out.attr("/chain", "residual_direct", direct.residual);
  out.attr("/chain", "residual_power", power.residual);
  out.attr("/chain", "power_iterations", power.iterations);
  out.attr("/chain", "power_converged", static_cast<std::int64_t>(power.converged));
  out.attr("/chain", "l1_direct_vs_power", diff);
  out.attr("/chain", "method", direct.method);
  out.attr("/chain", "power_lazy", static_cast<std::int64_t>(power.lazy));
  out.attr("/chain", "mean_phi_j", mean_phi);
  out.attr("/chain", "seconds_direct", direct.seconds);
  out.attr("/chain", "seconds_power", power.seconds);
  nlohmann::json params = {{"input", o.input},       {"threshold", o.threshold}, {"tol", o.tol},
                           {"max_iter", max_iter},     {"max_lu_gb", o.max_lu_gb}};
  if (in->has_attr("/", "parameters")) params["input_parameters"] = in->attr_string("/", "parameters");
  msfam::cli::write_provenance(out, "master chain", params);
  out.commit();
  if (o.json) {
    msfam::cli::print_json({{"output", o.output},
                            {"states", K},
                            {"nonzeros", c.P.nonZeros()},
                            {"observations", c.observations},
                            {"unobserved_states", unobserved},
                            {"closed_classes", cl.closed_classes},
                            {"transient_states", cl.transient},
                            {"significant_states", significant},
                            {"significant_fraction", static_cast<double>(significant) / static_cast<double>(K)},
                            {"threshold", o.threshold},
                            {"residual_direct", direct.residual},
                            {"residual_power", power.residual},
                            {"power_iterations", power.iterations},
                            {"power_converged", power.converged},
                            {"l1_direct_vs_power", std::isnan(diff) ? nlohmann::json(nullptr) : nlohmann::json(diff)},
                            {"method", direct.method},
                            {"power_lazy", power.lazy},
                            {"mean_phi_j", std::isnan(mean_phi) ? nlohmann::json(nullptr) : nlohmann::json(mean_phi)},
                            {"seconds_direct", direct.seconds},
                            {"seconds_power", power.seconds}});
  }
}

void setup(CLI::App& app) {
  app.require_subcommand(1);

  auto tap_o = std::make_shared<TapOptions>();
  auto* tap = app.add_subcommand("tap", "run the tapping model (docs/methods.md §8): lambda ramps, branches, hysteresis");
  tap_o->model.add(*tap);
  tap->add_option("-o,--output", tap_o->output, "output HDF5 file")->required();
  tap->add_flag("--json", tap_o->json, "print a JSON summary on stdout");
  msfam::cli::add_threads_option(*tap, tap_o->threads);
  tap->callback([tap_o] { run_tap(*tap_o); });

  auto sw_o = std::make_shared<SweepOptions>();
  auto* sw = app.add_subcommand("sweep", "sweep tapping-model parameters over a grid or a list");
  sw_o->model.add(*sw);
  sw->add_option("--grid", sw_o->grid, "axis KEY=v1,v2,... or KEY=lo:hi:n (repeat for a grid)");
  sw->add_option("--list", sw_o->list_file, "JSON array of parameter objects, one per run")
      ->check(CLI::ExistingFile);
  sw->add_flag("--independent-seeds", sw_o->independent_seeds,
               "derive each run's seed from (seed, run) instead of sharing the disorder");
  sw->add_option("-o,--output", sw_o->output, "output HDF5 file")->required();
  sw->add_flag("--json", sw_o->json, "print a JSON summary on stdout");
  msfam::cli::add_threads_option(*sw, sw_o->threads);
  sw->callback([sw_o] { run_sweep_cmd(*sw_o); });

  auto ch_o = std::make_shared<ChainOptions>();
  auto* ch = app.add_subcommand("chain", "Markov chain from a transition map: stationary distribution");
  ch->add_option("map", ch_o->input, "transition-map HDF5 file (data/schema/map.md)")->required();
  ch->add_option("-o,--output", ch_o->output, "output HDF5 file")->required();
  ch->add_option("--threshold", ch_o->threshold, "stationary weight counted as non-negligible [1e-6]");
  ch->add_option("--tol", ch_o->tol, "power iteration: stop when ||p_{n+1} - p_n||_1 < tol [1e-14]");
  ch->add_option("--max-iter", ch_o->max_iter,
                 "power iteration: maximum iterations [0 = auto, about 5e8 / non-zeros]");
  ch->add_option("--max-lu-gb", ch_o->max_lu_gb,
                 "skip the direct solve if UMFPACK estimates larger LU factors (GB) [2]");
  ch->add_flag("--json", ch_o->json, "print a JSON summary on stdout");
  msfam::cli::add_threads_option(*ch, ch_o->threads);
  ch->callback([ch_o] { run_chain(*ch_o); });
}

const bool registered = msfam::cli::register_command(
    {"master", "master-equation models: tapping model, parameter sweeps, Markov chains", setup});

}  // namespace
