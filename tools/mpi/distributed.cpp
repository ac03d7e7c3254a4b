#include "mpi/distributed.hpp"

#include <algorithm>
#include <exception>
#include <mutex>

#include <fmt/core.h>

#include "io/cli.hpp"
#include "io/h5.hpp"
#include "io/map_file.hpp"
#include "mpi/mpi.hpp"

namespace msfam::mpi {
namespace {

nlohmann::json report;  // last_report()

/// Collective: the root's `value` must be every rank's (the same command line and inputs
/// on every rank; an MPMD launch or a node-local input could differ).
void expect_same_on_every_rank(const std::string& what, const std::string& value) {
  Bytes root_value;
  collective([&] { root_value.assign(value.begin(), value.end()); });
  root_value = broadcast(root_value);
  collective([&] {
    if (std::string(root_value.begin(), root_value.end()) != value)
      throw cli::UsageError(what + " differ from rank 0's: every rank must run the same command on the same inputs");
  });
}

/// Collective: every rank's communication volume into `report` at the root.
void finish_report(std::int64_t rounds) {
  const std::vector<Traffic> all = gather_traffic();
  report = nullptr;
  if (!root()) return;
  nlohmann::json ranks = nlohmann::json::array();
  for (std::size_t r = 0; r < all.size(); ++r)
    ranks.push_back({{"rank", r}, {"bytes_sent", all[r].sent}, {"bytes_received", all[r].received},
                     {"collectives", all[r].messages}, {"cpu_seconds", all[r].cpu_seconds}});
  report = {{"ranks", size()}, {"rounds", rounds}, {"traffic", ranks}};
}

// --- tasks of a transitions round: (state, repeat, start configuration) ----------------

struct Task {
  int state = 0, repeat = 0;
  sim::Cell cell;
  sim::Vec x;
};

Bytes tasks_image(const std::vector<Task>& tasks, int n) {
  std::vector<std::int64_t> state, repeat;
  std::vector<double> box, gamma, x;
  for (const Task& t : tasks) {
    state.push_back(t.state);
    repeat.push_back(t.repeat);
    box.push_back(t.cell.L);
    gamma.push_back(t.cell.gamma);
    x.insert(x.end(), t.x.data(), t.x.data() + t.x.size());
  }
  io::H5Writer out(io::InMemory{}, "transitions tasks");
  const auto K = static_cast<hsize_t>(tasks.size()), N = static_cast<hsize_t>(n);
  out.attr("/", "n", static_cast<std::int64_t>(n));
  out.write("/tasks/state", state, {K});
  out.write("/tasks/repeat", repeat, {K});
  out.write("/tasks/box_length", box, {K});
  out.write("/tasks/gamma", gamma, {K});
  out.write("/tasks/positions", x, {K, N, 2});
  return out.image();
}

std::vector<Task> read_tasks(const Bytes& image) {
  const io::H5Reader in(io::InMemory{}, image, "transitions tasks from rank 0");
  const auto n = static_cast<std::size_t>(in.attr_int("/", "n"));
  const auto state = in.read_int("/tasks/state").data, repeat = in.read_int("/tasks/repeat").data;
  const auto box = in.read_double("/tasks/box_length").data, gamma = in.read_double("/tasks/gamma").data,
             x = in.read_double("/tasks/positions").data;
  std::vector<Task> tasks(state.size());
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    tasks[k].state = static_cast<int>(state[k]);
    tasks[k].repeat = static_cast<int>(repeat[k]);
    tasks[k].cell.L = box[k];
    tasks[k].cell.gamma = gamma[k];
    tasks[k].x = Eigen::Map<const sim::Vec>(x.data() + k * 2 * n, static_cast<Eigen::Index>(2 * n));
  }
  return tasks;
}

/// The tasks of the earliest round among `requested` (the unfinished tasks a replay met):
/// round 0 is the first catalog states, a new state's round is its finder's plus one
/// (sim::transition_map appends a round's new states and shears them as the next round).
std::vector<Task> first_round(std::vector<Task> requested, const sim::TransitionResult& replay) {
  std::vector<int> round(replay.states.size(), 0);
  for (std::size_t s = static_cast<std::size_t>(replay.catalog_states); s < replay.states.size(); ++s)
    round[s] = round[static_cast<std::size_t>(replay.states[s].found_from)] + 1;
  int earliest = -1;
  for (const Task& t : requested) {
    const int r = round[static_cast<std::size_t>(t.state)];
    earliest = earliest < 0 ? r : std::min(earliest, r);
  }
  std::erase_if(requested, [&](const Task& t) { return round[static_cast<std::size_t>(t.state)] != earliest; });
  std::sort(requested.begin(), requested.end(),
            [](const Task& a, const Task& b) { return a.state != b.state ? a.state < b.state : a.repeat < b.repeat; });
  return requested;
}

/// Shear this rank's tasks (OpenMP over opt.threads), each exactly as sim::transition_map
/// shears a task: noise stream (state·2^32 + repeat), outcome numbered (state, repeat).
std::vector<io::StoredPath> shear_tasks(const sim::Potential& pot, const std::vector<Task>& tasks,
                                        const std::vector<std::int64_t>& mine, const sim::TransitionOptions& opt) {
  std::vector<io::StoredPath> paths(mine.size());
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const auto count = static_cast<std::int64_t>(mine.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(std::max(1, opt.threads))
  for (std::int64_t k = 0; k < count; ++k) {
    try {
      const Task& t = tasks[static_cast<std::size_t>(mine[static_cast<std::size_t>(k)])];
      sim::Packing start;
      start.cell = t.cell;
      start.x = t.x;
      sim::ShearOptions so = opt.shear;
      so.stream = (static_cast<std::uint64_t>(t.state) << 32) | static_cast<std::uint64_t>(t.repeat);
      sim::PathOutcome o = sim::shear_to_one(pot, start, so);
      o.start = t.state;
      o.repeat = t.repeat;
      o.dest = -1;
      paths[static_cast<std::size_t>(k)] = {std::move(o), t.cell, t.x};
      if (opt.progress) opt.progress(1);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
  return paths;
}

}  // namespace

nlohmann::json last_report() { return report; }

bool distributes(const std::string& command) { return command == "enumerate" || command == "transitions"; }
std::string distributed_commands() { return "enumerate and transitions"; }

sim::EnumerationResult enumerate(const sim::EnumerationOptions& opt, const io::CatalogRun& header) {
  if (!distributed()) return sim::enumerate(opt);
  const double t0 = cli::now_seconds();
  expect_same_on_every_rank("the enumeration parameters", header.parameters.dump());
  Bytes slice_image;
  collective([&] {
    if (opt.until_complete > 0)
      throw cli::UsageError("--until-complete stops on the whole run's counts and is not distributed over MPI ranks: "
                            "run it without mpirun, or give --trials");
    // Zero tolerances: every MS trial stays a state of its own (only a bit-identical
    // repeat joins one), so the root receives every trial's packing and inserts them in
    // trial order as the serial run does — a merge of slice catalogs would lose the
    // fingerprint spread of the packings each slice merged (data/schema/catalog.md).
    const Range mine = block({opt.trial_begin, opt.trial_end}, rank(), size());
    sim::EnumerationOptions o = opt;
    o.trial_begin = mine.begin;
    o.trial_end = mine.end;
    o.catalog.phi_tolerance = o.catalog.fingerprint_tolerance = o.catalog.position_tolerance = 0;
    io::CatalogRun slice = header;
    slice.result = sim::enumerate(o);
    slice.parameters["trial_begin"] = mine.begin;
    slice.parameters["trial_end"] = mine.end;
    for (const char* key : {"phi_tolerance", "fingerprint_tolerance", "position_tolerance"}) slice.parameters[key] = 0.0;
    io::H5Writer out(io::InMemory{}, fmt::format("trials {}:{} of rank {}", mine.begin, mine.end, rank()));
    io::write_catalog(out, "enumerate", slice);
    slice_image = out.image();
  });
  const std::vector<Bytes> images = gather(slice_image);
  sim::EnumerationResult whole;
  collective([&] {
    if (!root()) return;
    std::vector<io::CatalogRun> slices;
    for (std::size_t r = 0; r < images.size(); ++r)
      slices.push_back(io::read_catalog(io::H5Reader(io::InMemory{}, images[r], fmt::format("the trials of rank {}", r))));
    // The assembly of sim::enumerate (sim/enumerate.cpp): packings inserted in trial
    // order, then finalize() and the trials renumbered.
    sim::CatalogOptions catalog_options = opt.catalog;
    catalog_options.ms_threshold = opt.analysis.ms_threshold;
    whole = {sim::Catalog(catalog_options), {}, 0, 0, false};
    for (const io::CatalogRun& slice : slices)  // rank order = trial order (block partition)
      for (sim::TrialRecord rec : slice.result.trials) {
        if (rec.state >= 0) {
          rec.state = whole.catalog.add(slice.result.catalog.states()[static_cast<std::size_t>(rec.state)].packing, rec.trial);
          ++whole.ms_packings;
        }
        whole.trials.push_back(rec);
      }
    const std::vector<int> remap = whole.catalog.finalize();
    for (auto& r : whole.trials)
      if (r.state >= 0) r.state = remap[static_cast<std::size_t>(r.state)];
    whole.seconds = cli::now_seconds() - t0;  // wall time, as the serial run's
  });
  finish_report(1);
  return whole;
}

sim::TransitionResult transition_map(const sim::Potential& pot, const sim::Catalog& catalog,
                                     const sim::TransitionOptions& opt, const nlohmann::json& parameters) {
  if (!distributed()) return sim::transition_map(pot, catalog, opt);
  const double t0 = cli::now_seconds();
  expect_same_on_every_rank("the transitions parameters", parameters.dump());
  const int n = catalog.states().empty() ? 0 : static_cast<int>(catalog.states().front().packing.x.size() / 2);
  // What an unfinished task stands for in a replay: not mechanically stable at γ = 1, so it
  // reaches no state and appends none (its round's followers are listed in a later replay).
  static const sim::PathOutcome not_sheared{};
  io::FinishedPaths gathered(opt.shear.noise > 0);  // at the root: every path sheared by the ranks
  sim::TransitionResult result;
  std::int64_t rounds = 0;
  for (;;) {
    Bytes round_image;
    collective([&] {
      if (!root()) return;
      std::mutex requested_mutex;
      std::vector<Task> requested;
      sim::TransitionOptions replay = opt;
      replay.progress = nullptr;
      replay.path_done = nullptr;
      replay.finished = [&](const sim::Packing& start, int state, int repeat) -> const sim::PathOutcome* {
        if (const sim::PathOutcome* p = gathered.find(start, state, repeat)) return p;
        if (opt.finished)
          if (const sim::PathOutcome* p = opt.finished(start, state, repeat)) return p;
        const std::lock_guard<std::mutex> lock(requested_mutex);
        requested.push_back({state, repeat, start.cell, start.x});
        return &not_sheared;
      };
      result = sim::transition_map(pot, catalog, replay);
      round_image = tasks_image(requested.empty() ? requested : first_round(std::move(requested), result), n);
    });
    round_image = broadcast(round_image);
    std::vector<Task> tasks;
    Bytes paths_image;
    collective([&] {
      tasks = read_tasks(round_image);
      if (tasks.empty()) return;
      const auto mine = round_robin({0, static_cast<std::int64_t>(tasks.size())}, rank(), size());
      const std::vector<io::StoredPath> paths = shear_tasks(pot, tasks, mine, opt);
      io::H5Writer out(io::InMemory{}, fmt::format("paths of rank {}", rank()));
      out.attr("/", "n", static_cast<std::int64_t>(n));
      io::write_path_table(out, n, paths);
      paths_image = out.image();
    });
    if (tasks.empty()) break;  // the last replay had every path: it is the map
    ++rounds;
    const std::vector<Bytes> images = gather(paths_image);
    collective([&] {
      for (std::size_t r = 0; r < images.size(); ++r) {
        const io::H5Reader in(io::InMemory{}, images[r], fmt::format("the paths of rank {}", r));
        for (io::StoredPath& p : io::read_path_table(in, n)) {
          if (opt.path_done) {
            sim::Packing start;
            start.cell = p.start_cell;
            start.x = p.start_x;
            opt.path_done(start, p.outcome);
          }
          gathered.add(std::move(p));
        }
      }
    });
  }
  finish_report(rounds);
  if (!root()) return {};
  result.seconds = cli::now_seconds() - t0;  // the whole run's wall time, not the last replay's
  return result;
}

}  // namespace msfam::mpi
