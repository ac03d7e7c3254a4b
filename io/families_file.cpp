#include "io/families_file.hpp"

#include <cmath>
#include <cstring>

#include "io/cli.hpp"
#include "io/h5.hpp"
#include "io/schema_checks.hpp"

namespace msfam::io {

namespace {

template <class Row>
void ignore(Row&, std::int64_t) {}

// --- /families and /families/samples: read and written -----------------------------------
const Table<FamilyRecord>& family_table() {
  using R = FamilyRecord;
  static const Table<R> t = {
      float_column<R>("/families/gamma_begin", [](const R& r) { return r.gamma_begin; }, [](R& r, double v) { r.gamma_begin = v; }),
      float_column<R>("/families/gamma_end", [](const R& r) { return r.gamma_end; }, [](R& r, double v) { r.gamma_end = v; }),
      float_column<R>("/families/length", [](const R& r) { return r.length; }, [](R& r, double v) { r.length = v; }),
      float_column<R>("/families/mean_phi_j", [](const R& r) { return r.mean_phi_j; }, [](R& r, double v) { r.mean_phi_j = v; }),
      float_column<R>("/families/mean_curvature", [](const R& r) { return r.mean_curvature; },
                      [](R& r, double v) { r.mean_curvature = v; }),
      float_column<R>("/families/min_curvature", [](const R& r) { return r.min_curvature; },
                      [](R& r, double v) { r.min_curvature = v; }),
      float_column<R>("/families/seed_gamma", [](const R& r) { return r.seed_gamma; }, [](R& r, double v) { r.seed_gamma = v; }),
      int_column<R>("/families/key_hash", [](const R& r) { return r.key_hash; }, [](R& r, std::int64_t v) { r.key_hash = v; }),
      int_column<R>("/families/n_contacts", [](const R& r) { return r.n_contacts; }, [](R& r, std::int64_t v) { r.n_contacts = v; }),
      int_column<R>("/families/backbone_size", [](const R& r) { return r.backbone_size; },
                    [](R& r, std::int64_t v) { r.backbone_size = v; }),
      flag_column<R>("/families/valid", [](const R& r) { return r.valid ? 1 : 0; }, [](R& r, std::int64_t v) { r.valid = v != 0; }),
  };
  return t;
}

const Table<FamilySample>& sample_table() {
  using R = FamilySample;
  static const Table<R> t = {
      float_column<R>("/families/samples/gamma", [](const R& r) { return r.gamma; }, [](R& r, double v) { r.gamma = v; }),
      float_column<R>("/families/samples/phi_j", [](const R& r) { return r.phi_j; }, [](R& r, double v) { r.phi_j = v; }),
      float_column<R>("/families/samples/dphi_dgamma", [](const R& r) { return r.dphi_dgamma; },
                      [](R& r, double v) { r.dphi_dgamma = v; }),
      float_column<R>("/families/samples/min_force", [](const R& r) { return r.min_force; }, [](R& r, double v) { r.min_force = v; }),
      float_column<R>("/families/samples/min_gap", [](const R& r) { return r.min_gap; }, [](R& r, double v) { r.min_gap = v; }),
      float_column<R>("/families/samples/L", [](const R& r) { return r.L; }, [](R& r, double v) { r.L = v; }),
  };
  return t;
}

// --- the other groups: written here, read by the Python readers (python/msfam) ------------
/// One int64 value per row (offset tables, certificates, counts).
Table<std::int64_t> int_list(const std::string& dataset) {
  return {int_column<std::int64_t>(dataset, [](std::int64_t v) { return v; }, ignore<std::int64_t>)};
}

struct ContactRow {
  std::int64_t i, j, m, n;
};
const Table<ContactRow>& contact_table() {
  static const Table<ContactRow> t = {int_block<ContactRow>(
      "/families/contacts", {4},
      [](const ContactRow& c, std::int64_t* out) {
        out[0] = c.i;
        out[1] = c.j;
        out[2] = c.m;
        out[3] = c.n;
      },
      [](ContactRow&, const std::int64_t*) {})};
  return t;
}

/// One end of a family (/families/lower, /families/upper); phi_next is NaN without a neighbour.
Table<sim::FamilyEnd> end_table(const std::string& g) {
  using R = sim::FamilyEnd;
  auto none = [](R&, auto) {};
  return {
      int_column<R>(g + "/type", [](const R& e) { return static_cast<std::int64_t>(e.type); }, none),
      int_column<R>(g + "/cause", [](const R& e) { return static_cast<std::int64_t>(e.cause); }, none),
      int_column<R>(g + "/neighbour", [](const R& e) { return e.neighbour; }, none),
      int_column<R>(g + "/candidates_valid", [](const R& e) { return e.candidates_valid; }, none),
      int_column<R>(g + "/n_lost", [](const R& e) { return e.lost.size(); }, none),
      int_column<R>(g + "/n_gained", [](const R& e) { return e.gained.size(); }, none),
      float_column<R>(g + "/gamma", [](const R& e) { return e.gamma; }, none),
      float_column<R>(g + "/bracket", [](const R& e) { return e.bracket; }, none),
      float_column<R>(g + "/phi_end", [](const R& e) { return e.phi_end; }, none),
      float_column<R>(g + "/phi_next", [](const R& e) { return e.has_next ? e.phi_next : std::nan(""); }, none),
      float_column<R>(g + "/displacement", [](const R& e) { return e.displacement; }, none),
  };
}

/// Family switches for graph::FamilyGraph: one per family end with a known neighbour.
struct SwitchRow {
  std::int64_t from, to, type, direction;
  double strain, phi_before, phi_after;
};
const Table<SwitchRow>& switch_table() {
  using R = SwitchRow;
  auto none = [](R&, auto) {};
  static const Table<R> t = {
      int_column<R>("/events/from_family", [](const R& r) { return r.from; }, none),
      int_column<R>("/events/to_family", [](const R& r) { return r.to; }, none),
      int_column<R>("/events/type", [](const R& r) { return r.type; }, none),
      int_column<R>("/events/direction", [](const R& r) { return r.direction; }, none),
      float_column<R>("/events/strain", [](const R& r) { return r.strain; }, none),
      float_column<R>("/events/phi_before", [](const R& r) { return r.phi_before; }, none),
      float_column<R>("/events/phi_after", [](const R& r) { return r.phi_after; }, none),
  };
  return t;
}

/// An enumerated strain (/grid, /refine) and its states.
struct StrainRow {
  double gamma = 0;
  std::int64_t round = 0, n_states = 0, n_classes = 0, new_states = 0, new_families = 0;
};
struct StrainStateRow {
  double phi_j;
  std::int64_t family;
};
Table<StrainStateRow> strain_state_table(const std::string& g) {
  using R = StrainStateRow;
  auto none = [](R&, auto) {};
  return {float_column<R>(g + "/state_phi_j", [](const R& r) { return r.phi_j; }, none),
          int_column<R>(g + "/state_family", [](const R& r) { return r.family; }, none)};
}
const Table<StrainRow>& grid_table() {
  using R = StrainRow;
  auto none = [](R&, auto) {};
  static const Table<R> t = {float_column<R>("/grid/gamma", [](const R& r) { return r.gamma; }, none),
                             int_column<R>("/grid/n_states", [](const R& r) { return r.n_states; }, none),
                             int_column<R>("/grid/n_classes", [](const R& r) { return r.n_classes; }, none)};
  return t;
}
const Table<StrainRow>& refine_table() {
  using R = StrainRow;
  auto none = [](R&, auto) {};
  static const Table<R> t = {float_column<R>("/refine/gamma", [](const R& r) { return r.gamma; }, none),
                             int_column<R>("/refine/round", [](const R& r) { return r.round; }, none),
                             int_column<R>("/refine/n_states", [](const R& r) { return r.n_states; }, none),
                             int_column<R>("/refine/new_states", [](const R& r) { return r.new_states; }, none),
                             int_column<R>("/refine/new_families", [](const R& r) { return r.new_families; }, none)};
  return t;
}

struct CurveRow {
  double gamma;
  std::int64_t n_states;
  double mean_phi_j;
};
const Table<CurveRow>& curve_table() {
  using R = CurveRow;
  auto none = [](R&, auto) {};
  static const Table<R> t = {float_column<R>("/curve/gamma", [](const R& r) { return r.gamma; }, none),
                             int_column<R>("/curve/n_states", [](const R& r) { return r.n_states; }, none),
                             float_column<R>("/curve/mean_phi_j", [](const R& r) { return r.mean_phi_j; }, none)};
  return t;
}

struct CheckRow {
  double gamma;
  std::int64_t enumerated_states, on_family, map_states;
};
const Table<CheckRow>& check_table() {
  using R = CheckRow;
  auto none = [](R&, auto) {};
  static const Table<R> t = {float_column<R>("/check/gamma", [](const R& r) { return r.gamma; }, none),
                             int_column<R>("/check/enumerated_states", [](const R& r) { return r.enumerated_states; }, none),
                             int_column<R>("/check/on_family", [](const R& r) { return r.on_family; }, none),
                             int_column<R>("/check/map_states", [](const R& r) { return r.map_states; }, none)};
  return t;
}

Table<sim::GridFamily> grid_family_table(const std::string& g) {
  using R = sim::GridFamily;
  auto none = [](R&, auto) {};
  return {float_column<R>(g + "/gamma_begin", [](const R& f) { return f.gamma_begin; }, none),
          float_column<R>(g + "/gamma_end", [](const R& f) { return f.gamma_end; }, none),
          float_column<R>(g + "/mean_phi_j", [](const R& f) { return f.mean_phi_j; }, none),
          int_column<R>(g + "/exact_family", [](const R& f) { return f.exact_family; }, none),
          int_column<R>(g + "/exact_families_spanned", [](const R& f) { return f.exact_families_spanned; }, none),
          int_column<R>(g + "/n_members", [](const R& f) { return f.members.size(); }, none)};
}

FamilyRecord record_of(const sim::Family& f) {
  FamilyRecord r;
  r.gamma_begin = f.gamma_begin();
  r.gamma_end = f.gamma_end();
  r.length = f.length();
  r.mean_phi_j = f.mean_phi();
  r.mean_curvature = f.mean_curvature();
  r.min_curvature = f.min_curvature();
  r.seed_gamma = f.seed_gamma;
  std::memcpy(&r.key_hash, &f.key.hash, sizeof r.key_hash);
  r.n_contacts = static_cast<std::int64_t>(f.backbone.contacts.size());
  r.backbone_size = f.backbone.size;
  r.valid = f.valid_seed;
  return r;
}

void write_families_group(H5Writer& out, const std::vector<sim::Family>& fam) {
  std::vector<FamilyRecord> records;
  std::vector<std::int64_t> certificates;
  std::vector<ContactRow> contacts;
  std::vector<FamilySample> samples;
  std::vector<std::size_t> n_cert, n_contacts, n_samples;
  std::vector<sim::FamilyEnd> lower, upper;
  for (const auto& f : fam) {
    records.push_back(record_of(f));
    certificates.insert(certificates.end(), f.key.certificate.begin(), f.key.certificate.end());
    n_cert.push_back(f.key.certificate.size());
    for (const auto& c : f.backbone.contacts) contacts.push_back({c.i, c.j, c.m, c.n});
    n_contacts.push_back(f.backbone.contacts.size());
    for (const auto& p : f.points) samples.push_back({p.gamma, p.phi, p.dphi, p.min_force, p.min_gap, p.L});
    n_samples.push_back(f.points.size());
    lower.push_back(f.lower);
    upper.push_back(f.upper);
  }
  write_table(out, family_table(), records);
  write_table(out, int_list("/families/key_certificate"), certificates);
  write_table(out, int_list("/families/key_offset"), offsets_of(n_cert));
  write_table(out, contact_table(), contacts);
  write_table(out, int_list("/families/contact_offset"), offsets_of(n_contacts));
  write_table(out, int_list("/families/sample_offset"), offsets_of(n_samples));
  write_table(out, sample_table(), samples);
  write_table(out, end_table("/families/lower"), lower);
  write_table(out, end_table("/families/upper"), upper);
  for (const char* g : {"/families/lower", "/families/upper"}) {
    out.attr(std::string(g) + "/type", "codes", std::string("0 range, 1 kink, 2 jump, 3 continuous, 4 failed"));
    out.attr(std::string(g) + "/cause", "codes", std::string("0 range, 1 force, 2 contact, 3 unstable, 4 no_solution"));
  }
  std::vector<SwitchRow> switches;
  for (std::size_t k = 0; k < fam.size(); ++k)
    for (int side = 0; side < 2; ++side) {
      const auto& e = side ? fam[k].upper : fam[k].lower;
      if (e.neighbour < 0) continue;
      switches.push_back({static_cast<std::int64_t>(k), e.neighbour, e.type == sim::EndType::Jump ? 0 : 1, side ? 1 : -1,
                          e.gamma, e.phi_end, e.phi_next});
    }
  write_table(out, switch_table(), switches);
  out.attr("/events/type", "codes", std::string("0 jump, 1 kink (continuous ends included)"));
}

/// /grid or /refine: one row per strain, its states' φ_J and family in a CSR table.
void write_strains(H5Writer& out, const std::string& g, const Table<StrainRow>& table, const std::vector<StrainRow>& rows,
                   const std::vector<const sim::GridStrain*>& strains) {
  std::vector<StrainStateRow> states;
  std::vector<std::size_t> counts;
  for (const auto* s : strains) {
    for (std::size_t k = 0; k < s->states.size(); ++k) states.push_back({s->phi[k], s->family[k]});
    counts.push_back(s->states.size());
  }
  write_table(out, table, rows);
  write_table(out, int_list(g + "/state_offset"), offsets_of(counts));
  write_table(out, strain_state_table(g), states);
}

}  // namespace

void write_families_file(const std::string& path, const nlohmann::json& params, const sim::FamilyMap& map,
                         const sim::FamilyStatistics& st, const FamilyChecks& checks,
                         const std::vector<sim::GridFamily>& spectrum, const std::vector<sim::GridFamily>& canonical,
                         const nlohmann::json& summary) {
  H5Writer out(path);
  cli::write_provenance(out, "families", params);
  write_families_group(out, map.families);

  std::vector<StrainRow> grid_rows;
  std::vector<const sim::GridStrain*> grid;
  for (const auto& g : map.grid) {
    StrainRow r;
    r.gamma = g.gamma;
    r.n_states = static_cast<std::int64_t>(g.states.size());
    r.n_classes = g.classes;
    grid_rows.push_back(r);
    grid.push_back(&g);
  }
  write_strains(out, "/grid", grid_table(), grid_rows, grid);

  // refinement strains (step 5 of sim/family_map.hpp), in round order
  std::vector<StrainRow> refine_rows;
  std::vector<const sim::GridStrain*> refined;
  std::size_t k = 0;
  for (std::size_t ri = 0; ri < map.rounds.size(); ++ri)
    for (std::size_t j = 0; j < map.rounds[ri].gamma.size(); ++j, ++k) {
      const auto& g = map.refined[k];
      StrainRow r;
      r.gamma = g.gamma;
      r.round = map.refined_round[k];
      r.n_states = static_cast<std::int64_t>(g.states.size());
      r.new_states = map.rounds[ri].new_states[j];
      r.new_families = map.rounds[ri].new_families[j];
      refine_rows.push_back(r);
      refined.push_back(&g);
    }
  write_strains(out, "/refine", refine_table(), refine_rows, refined);
  std::vector<std::int64_t> added;
  for (const auto& r : map.rounds) added.push_back(r.families_added);
  write_table(out, int_list("/refine/families_added"), added);
  out.attr("/refine/gamma", "converged", static_cast<std::int64_t>(map.refine_converged ? 1 : 0));

  std::vector<CurveRow> curve;
  for (std::size_t q = 0; q < st.curve_gamma.size(); ++q) curve.push_back({st.curve_gamma[q], st.curve_count[q], st.curve_phi[q]});
  write_table(out, curve_table(), curve);
  if (!checks.gamma.empty()) {
    std::vector<CheckRow> rows;
    for (std::size_t q = 0; q < checks.gamma.size(); ++q)
      rows.push_back({checks.gamma[q], checks.enumerated_states[q], checks.on_family[q], checks.map_states[q]});
    write_table(out, check_table(), rows);
  }
  if (!spectrum.empty()) {
    write_table(out, grid_family_table("/grid_method/spectrum"), spectrum);
    write_table(out, grid_family_table("/grid_method/canonical"), canonical);
  }
  for (auto it = summary.begin(); it != summary.end(); ++it)
    if (it->is_number()) {
      if (it->is_number_float()) out.attr("/", "stat_" + it.key(), it->get<double>());
      else out.attr("/", "stat_" + it.key(), it->get<std::int64_t>());
    }
  out.commit();
}

FamiliesFile read_families_file(const std::string& path) {
  const H5Reader in(path);
  if (in.attr_string("/", "stage") != "families") throw InputError(path + " is not a families file");
  validate_families_file(in);
  FamiliesFile f;
  f.parameters = nlohmann::json::parse(in.attr_string("/", "parameters"));
  read_table(in, family_table(), f.families);
  read_table(in, sample_table(), f.samples);
  f.sample_offset = in.read_int("/families/sample_offset").data;
  f.stat_gamma_min = in.attr_double("/", "stat_gamma_min");
  f.stat_gamma_max = in.attr_double("/", "stat_gamma_max");
  return f;
}

std::vector<DatasetLayout> families_layout() {
  std::vector<DatasetLayout> out;
  auto add = [&](const std::vector<DatasetLayout>& part) { out.insert(out.end(), part.begin(), part.end()); };
  add(table_layout(family_table()));
  for (const char* d : {"/families/key_certificate", "/families/key_offset", "/families/contact_offset",
                        "/families/sample_offset", "/grid/state_offset", "/refine/state_offset", "/refine/families_added"})
    add(table_layout(int_list(d)));
  add(table_layout(contact_table()));
  add(table_layout(sample_table()));
  add(table_layout(end_table("/families/lower")));
  add(table_layout(end_table("/families/upper")));
  add(table_layout(switch_table()));
  add(table_layout(grid_table()));
  add(table_layout(strain_state_table("/grid")));
  add(table_layout(refine_table()));
  add(table_layout(strain_state_table("/refine")));
  add(table_layout(curve_table()));
  add(table_layout(check_table()));
  add(table_layout(grid_family_table("/grid_method/spectrum")));
  add(table_layout(grid_family_table("/grid_method/canonical")));
  return out;
}

}  // namespace msfam::io
