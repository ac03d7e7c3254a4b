#include "io/trajectory_file.hpp"

#include <cstring>

#include "io/cli.hpp"
#include "io/h5.hpp"
#include "io/schema_checks.hpp"

namespace msfam::io {

namespace {

/// The uint64 network key stored bit for bit in an int64 dataset (/steps/network_key).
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

// One row of each table. `trajectory` is the row of /trajectories a step, event or frame
// belongs to; contacts point at their event's row.
struct PathRow {
  std::int64_t start = 0;
  std::int64_t total_steps = 0;
  double gamma_start = 0, gamma_end = 0;
};
struct StepRow {
  std::int64_t trajectory = 0;
  sim::ShearRecord record;
};
struct EventRow {
  std::int64_t trajectory = 0;
  sim::ShearEvent event;
};
struct ContactRow {
  std::int64_t event = 0;
  std::int64_t change = 0;  ///< −1 lost, +1 gained
  sim::LabeledContact contact;
};
struct FrameRow {
  std::int64_t trajectory = 0;
  sim::ShearPath::Frame frame;
};
struct StateRow {
  std::int64_t step = 0;
  sim::Cell cell;
  sim::Vec x;
  std::vector<std::int64_t> wrap;
};

// Setters of values that are derived from other columns on reading (the event strain is
// the bracket middle; n_lost, n_gained are the lengths of the contact lists).
template <class Row, class T>
void derived(Row&, T) {}

const Table<PathRow>& path_table() {
  static const Table<PathRow> t = {
      int_column<PathRow>("/trajectories/start", [](const PathRow& r) { return r.start; },
                          [](PathRow& r, std::int64_t v) { r.start = v; }),
      int_column<PathRow>("/trajectories/total_steps", [](const PathRow& r) { return r.total_steps; },
                          [](PathRow& r, std::int64_t v) { r.total_steps = v; }),
      float_column<PathRow>("/trajectories/gamma_start", [](const PathRow& r) { return r.gamma_start; },
                            [](PathRow& r, double v) { r.gamma_start = v; }),
      float_column<PathRow>("/trajectories/gamma_end", [](const PathRow& r) { return r.gamma_end; },
                            [](PathRow& r, double v) { r.gamma_end = v; }),
  };
  return t;
}

const Table<StepRow>& step_table() {
  using R = StepRow;
  static const Table<R> t = {
      int_column<R>("/steps/trajectory", [](const R& r) { return r.trajectory; }, [](R& r, std::int64_t v) { r.trajectory = v; }),
      int_column<R>("/steps/step", [](const R& r) { return r.record.step; }, [](R& r, std::int64_t v) { r.record.step = v; }),
      float_column<R>("/steps/gamma", [](const R& r) { return r.record.gamma; }, [](R& r, double v) { r.record.gamma = v; }),
      float_column<R>("/steps/phi_j", [](const R& r) { return r.record.phi_j; }, [](R& r, double v) { r.record.phi_j = v; }),
      float_column<R>("/steps/phi_protocol", [](const R& r) { return r.record.phi_protocol; },
                      [](R& r, double v) { r.record.phi_protocol = v; }),
      int_column<R>("/steps/ms", [](const R& r) { return r.record.ms; }, [](R& r, std::int64_t v) { r.record.ms = v != 0; }),
      int_column<R>("/steps/recoveries", [](const R& r) { return r.record.recoveries; },
                    [](R& r, std::int64_t v) { r.record.recoveries = static_cast<int>(v); }),
      int_column<R>("/steps/rejam", [](const R& r) { return static_cast<std::int64_t>(r.record.rejam); },
                    [](R& r, std::int64_t v) { r.record.rejam = static_cast<sim::Rejam>(v); }),
      int_column<R>("/steps/backbone_size", [](const R& r) { return r.record.backbone_size; },
                    [](R& r, std::int64_t v) { r.record.backbone_size = static_cast<int>(v); }),
      int_column<R>("/steps/n_contacts", [](const R& r) { return r.record.n_contacts; },
                    [](R& r, std::int64_t v) { r.record.n_contacts = static_cast<int>(v); }),
      int_column<R>("/steps/network_key", [](const R& r) { return key_bits(r.record.network_key); },
                    [](R& r, std::int64_t v) { r.record.network_key = key_from_bits(v); }),
      float_column<R>("/steps/max_nonaffine", [](const R& r) { return r.record.max_nonaffine; },
                      [](R& r, double v) { r.record.max_nonaffine = v; }),
  };
  return t;
}

const Table<EventRow>& event_table() {
  using R = EventRow;
  static const Table<R> t = {
      int_column<R>("/events/trajectory", [](const R& r) { return r.trajectory; }, [](R& r, std::int64_t v) { r.trajectory = v; }),
      int_column<R>("/events/step", [](const R& r) { return r.event.step; }, [](R& r, std::int64_t v) { r.event.step = v; }),
      int_column<R>("/events/type", [](const R& r) { return static_cast<std::int64_t>(r.event.type); },
                    [](R& r, std::int64_t v) { r.event.type = static_cast<sim::EventType>(v); }),
      float_column<R>("/events/gamma", [](const R& r) { return r.event.gamma(); }, derived<R, double>),
      float_column<R>("/events/gamma_lo", [](const R& r) { return r.event.gamma_lo; }, [](R& r, double v) { r.event.gamma_lo = v; }),
      float_column<R>("/events/gamma_hi", [](const R& r) { return r.event.gamma_hi; }, [](R& r, double v) { r.event.gamma_hi = v; }),
      float_column<R>("/events/phi_before", [](const R& r) { return r.event.phi_before; },
                      [](R& r, double v) { r.event.phi_before = v; }),
      float_column<R>("/events/phi_after", [](const R& r) { return r.event.phi_after; }, [](R& r, double v) { r.event.phi_after = v; }),
      // absent in files written before 2026-12-13 22:00 UTC: NaN, i.e. no reference recorded
      float_column<R>("/events/phi_old_branch", [](const R& r) { return r.event.phi_old_branch; },
                      [](R& r, double v) { r.event.phi_old_branch = v; }, /*optional=*/true),
      float_column<R>("/events/displacement", [](const R& r) { return r.event.displacement; },
                      [](R& r, double v) { r.event.displacement = v; }),
      int_column<R>("/events/n_lost", [](const R& r) { return r.event.lost.size(); }, derived<R, std::int64_t>),
      int_column<R>("/events/n_gained", [](const R& r) { return r.event.gained.size(); }, derived<R, std::int64_t>),
      int_column<R>("/events/phi_violation", [](const R& r) { return r.event.phi_violation; },
                    [](R& r, std::int64_t v) { r.event.phi_violation = v != 0; }),
      int_column<R>("/events/probes", [](const R& r) { return r.event.probes; },
                    [](R& r, std::int64_t v) { r.event.probes = static_cast<int>(v); }),
      int_column<R>("/events/refined", [](const R& r) { return r.event.refined; }, [](R& r, std::int64_t v) { r.event.refined = v != 0; }),
      int_column<R>("/events/ms_before", [](const R& r) { return r.event.ms_before; },
                    [](R& r, std::int64_t v) { r.event.ms_before = v != 0; }),
      int_column<R>("/events/ms_after", [](const R& r) { return r.event.ms_after; }, [](R& r, std::int64_t v) { r.event.ms_after = v != 0; }),
  };
  return t;
}

const Table<ContactRow>& contact_table() {
  using R = ContactRow;
  static const Table<R> t = {
      int_column<R>("/events/contacts/event", [](const R& r) { return r.event; }, [](R& r, std::int64_t v) { r.event = v; }),
      int_column<R>("/events/contacts/change", [](const R& r) { return r.change; }, [](R& r, std::int64_t v) { r.change = v; }),
      int_column<R>("/events/contacts/i", [](const R& r) { return r.contact.i; }, [](R& r, std::int64_t v) { r.contact.i = static_cast<int>(v); }),
      int_column<R>("/events/contacts/j", [](const R& r) { return r.contact.j; }, [](R& r, std::int64_t v) { r.contact.j = static_cast<int>(v); }),
      int_column<R>("/events/contacts/m", [](const R& r) { return r.contact.m; }, [](R& r, std::int64_t v) { r.contact.m = static_cast<int>(v); }),
      int_column<R>("/events/contacts/n", [](const R& r) { return r.contact.n; }, [](R& r, std::int64_t v) { r.contact.n = static_cast<int>(v); }),
  };
  return t;
}

/// Positions of n disks: a block [N, 2] per row, row-major (x0, y0, x1, ...).
Dims positions_shape(int n) { return {static_cast<hsize_t>(n), 2}; }

Table<FrameRow> frame_table(int n) {
  using R = FrameRow;
  return {
      int_column<R>("/frames/trajectory", [](const R& r) { return r.trajectory; }, [](R& r, std::int64_t v) { r.trajectory = v; }),
      int_column<R>("/frames/step", [](const R& r) { return r.frame.step; }, [](R& r, std::int64_t v) { r.frame.step = v; }),
      float_column<R>("/frames/gamma", [](const R& r) { return r.frame.cell.gamma; }, [](R& r, double v) { r.frame.cell.gamma = v; }),
      float_column<R>("/frames/box_length", [](const R& r) { return r.frame.cell.L; }, [](R& r, double v) { r.frame.cell.L = v; }),
      float_block<R>("/frames/positions", positions_shape(n),
                     [](const R& r, double* out) { std::copy(r.frame.x.data(), r.frame.x.data() + r.frame.x.size(), out); },
                     [n](R& r, const double* in) { r.frame.x = Eigen::Map<const sim::Vec>(in, 2 * n); }),
  };
}

Table<StateRow> state_table(int n) {
  using R = StateRow;
  return {
      float_block<R>("/state/positions", positions_shape(n),
                     [](const R& r, double* out) { std::copy(r.x.data(), r.x.data() + r.x.size(), out); },
                     [n](R& r, const double* in) { r.x = Eigen::Map<const sim::Vec>(in, 2 * n); }),
      int_block<R>("/state/wrap", positions_shape(n), [](const R& r, std::int64_t* out) { std::copy(r.wrap.begin(), r.wrap.end(), out); },
                   [n](R& r, const std::int64_t* in) { r.wrap.assign(in, in + 2 * n); }),
      float_column<R>("/state/box_length", [](const R& r) { return r.cell.L; }, [](R& r, double v) { r.cell.L = v; }),
      float_column<R>("/state/gamma", [](const R& r) { return r.cell.gamma; }, [](R& r, double v) { r.cell.gamma = v; }),
      int_column<R>("/state/step", [](const R& r) { return r.step; }, [](R& r, std::int64_t v) { r.step = v; }),
  };
}

}  // namespace

void write_trajectory_file(const std::string& path, const nlohmann::json& params, int n,
                           const std::vector<int>& starts, const std::vector<sim::ShearPath>& paths,
                           const std::vector<double>& diameters, bool complete) {
  H5Writer out(path);
  cli::write_provenance(out, "shear", params);
  out.attr("/", "n", static_cast<std::int64_t>(n));
  out.attr("/", "trajectories", static_cast<std::int64_t>(paths.size()));
  out.attr("/", "complete", static_cast<std::int64_t>(complete));
  out.attr("/", "dgamma", params.at("dgamma").get<double>());
  out.attr("/", "gamma_max", params.at("gamma_max").get<double>());
  out.attr("/", "noise", params.at("noise").get<double>());
  out.attr("/", "protocol", params.at("protocol").get<std::string>());

  std::vector<PathRow> path_rows;
  std::vector<StepRow> steps;
  std::vector<EventRow> events;
  std::vector<ContactRow> contacts;
  std::vector<FrameRow> frames;
  std::vector<StateRow> states;
  for (std::size_t t = 0; t < paths.size(); ++t) {
    const auto& p = paths[t];
    const auto tr = static_cast<std::int64_t>(t);
    path_rows.push_back({starts[t], p.total_steps, p.gamma0, p.gamma_end});
    for (const auto& r : p.records) steps.push_back({tr, r});
    for (const auto& e : p.events) {
      const auto id = static_cast<std::int64_t>(events.size());
      for (int sign : {-1, 1})
        for (const auto& c : sign < 0 ? e.lost : e.gained) contacts.push_back({id, sign, c});
      events.push_back({tr, e});
    }
    for (const auto& f : p.frames) frames.push_back({tr, f});
    states.push_back({p.current.step, p.current.cell, p.current.x, p.current.wrap});
  }
  write_table(out, path_table(), path_rows);
  out.write("/diameters", diameters);
  write_table(out, step_table(), steps);
  write_table(out, event_table(), events);
  write_table(out, contact_table(), contacts);
  write_table(out, frame_table(n), frames);
  write_table(out, state_table(n), states);
  out.commit();
}

Trajectories read_trajectory_file(const std::string& path) {
  const H5Reader in(path);
  if (in.attr_string("/", "stage") != "shear") throw InputError(path + " is not a shear trajectory file");
  Trajectories t;
  t.n = static_cast<int>(in.attr_int_in("/", "n", 2, cli::kMaxDisks));
  validate_trajectory_file(in, t.n);
  t.parameters = nlohmann::json::parse(in.attr_string("/", "parameters"));
  t.complete = in.attr_int("/", "complete") != 0;
  t.diameters = in.read_double("/diameters").data;

  std::vector<PathRow> path_rows;
  read_table(in, path_table(), path_rows);
  t.paths.resize(path_rows.size());
  for (std::size_t k = 0; k < path_rows.size(); ++k) {
    t.starts.push_back(path_rows[k].start);
    t.paths[k].total_steps = path_rows[k].total_steps;
    t.paths[k].gamma0 = path_rows[k].gamma_start;
    t.paths[k].gamma_end = path_rows[k].gamma_end;
  }
  auto path_of = [&](std::int64_t trajectory) -> sim::ShearPath& { return t.paths[static_cast<std::size_t>(trajectory)]; };
  std::vector<StepRow> steps;
  read_table(in, step_table(), steps);
  for (const auto& r : steps) path_of(r.trajectory).records.push_back(r.record);

  std::vector<EventRow> events;
  std::vector<ContactRow> contacts;
  read_table(in, event_table(), events);
  read_table(in, contact_table(), contacts);
  for (const auto& c : contacts) {
    auto& e = events[static_cast<std::size_t>(c.event)].event;
    (c.change < 0 ? e.lost : e.gained).push_back(c.contact);
  }
  for (auto& r : events) path_of(r.trajectory).events.push_back(std::move(r.event));

  std::vector<FrameRow> frames;
  read_table(in, frame_table(t.n), frames);
  for (auto& r : frames) path_of(r.trajectory).frames.push_back(std::move(r.frame));

  std::vector<StateRow> states;
  read_table(in, state_table(t.n), states);
  for (std::size_t k = 0; k < states.size(); ++k) {
    sim::ShearState& s = t.paths[k].current;
    s.step = states[k].step;
    s.cell = states[k].cell;
    s.x = std::move(states[k].x);
    s.wrap = std::move(states[k].wrap);
  }
  return t;
}

std::vector<DatasetLayout> trajectory_layout(int n) {
  std::vector<DatasetLayout> out = table_layout(path_table());
  out.push_back({"/diameters", ColumnType::Float64});
  for (const auto& part : {table_layout(step_table()), table_layout(event_table()), table_layout(contact_table()),
                           table_layout(frame_table(n)), table_layout(state_table(n))})
    out.insert(out.end(), part.begin(), part.end());
  return out;
}

}  // namespace msfam::io
