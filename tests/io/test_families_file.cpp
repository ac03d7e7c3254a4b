// Family-map and family-graph files (io/families_file.hpp, io/family_graph_file.hpp;
// data/schema/families.md, family_graph.md): written and read back, datasets and types
// as documented.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "io/families_file.hpp"
#include "io/family_graph_file.hpp"
#include "io/h5.hpp"
#include "io_test_files.hpp"
#include "schema_doc.hpp"

namespace msfam::io {
namespace {

using FamiliesFileTest = testing::TempDir;

/// Two families with samples, ends (one with a neighbour), contacts and a key; a grid of
/// one strain, a refinement round, a check and grid-method families.
struct SampleMap {
  sim::FamilyMap map;
  sim::FamilyStatistics statistics;
  FamilyChecks checks;
  std::vector<sim::GridFamily> spectrum{1}, canonical{1};
  SampleMap() {
    for (int f = 0; f < 2; ++f) {
      sim::Family fam;
      fam.key.hash = 0xF00000000000000Full + static_cast<std::uint64_t>(f);
      fam.key.certificate = {4, 2, f, 7};
      fam.backbone.size = 4 - f;
      fam.backbone.contacts.resize(static_cast<std::size_t>(3 + f));
      for (int s = 0; s < 3; ++s) {
        sim::FamilyPoint p;
        p.gamma = 0.1 * f + 0.01 * s;
        p.phi = 0.84 + 0.001 * s + 0.01 * f;
        p.dphi = 0.1 * s;
        p.min_force = 0.2 + s;
        p.min_gap = 0.3;
        p.L = 2.5 + 0.001 * s;
        fam.points.push_back(p);
      }
      fam.seed_gamma = 0.1 * f;
      fam.valid_seed = f == 0;
      fam.upper.neighbour = f == 0 ? 1 : -1;
      fam.upper.type = sim::EndType::Jump;
      fam.upper.has_next = f == 0;
      fam.upper.phi_next = 0.85;
      map.families.push_back(fam);
    }
    sim::GridStrain g;
    g.gamma = 0;
    g.classes = 1;
    g.phi = {0.84, 0.85};
    g.family = {0, 1};
    g.states.resize(2);
    map.grid.push_back(g);
    map.refined.push_back(g);
    map.refined_round = {1};
    map.rounds.push_back({{0.05}, {1}, {0}, 0});
    statistics.curve_gamma = {0, 0.1};
    statistics.curve_count = {2, 1};
    statistics.curve_phi = {0.845, 0.86};
    checks.gamma = {0.07};
    checks.enumerated_states = {3};
    checks.on_family = {3};
    checks.map_states = {3};
  }
};

const nlohmann::json kSummary = {{"gamma_min", 0.0}, {"gamma_max", 0.2}, {"n_families", 2}, {"label", "not a number"}};

TEST_F(FamiliesFileTest, FamiliesAndSamplesAreReadBack) {
  const SampleMap s;
  write_families_file(path("f.h5"), {{"n", 4}}, s.map, s.statistics, s.checks, s.spectrum, s.canonical, kSummary);
  const FamiliesFile back = read_families_file(path("f.h5"));
  EXPECT_EQ(back.parameters, (nlohmann::json{{"n", 4}}));
  EXPECT_EQ(back.stat_gamma_min, 0.0);
  EXPECT_EQ(back.stat_gamma_max, 0.2);
  ASSERT_EQ(back.families.size(), 2u);
  EXPECT_EQ(back.sample_offset, (std::vector<std::int64_t>{0, 3, 6}));
  ASSERT_EQ(back.samples.size(), 6u);
  for (std::size_t f = 0; f < 2; ++f) {
    const auto& fam = s.map.families[f];
    const FamilyRecord& r = back.families[f];
    EXPECT_EQ(r.gamma_begin, fam.gamma_begin());
    EXPECT_EQ(r.gamma_end, fam.gamma_end());
    EXPECT_EQ(r.length, fam.length());
    EXPECT_EQ(r.mean_phi_j, fam.mean_phi());
    EXPECT_EQ(r.mean_curvature, fam.mean_curvature());
    EXPECT_EQ(r.min_curvature, fam.min_curvature());
    EXPECT_EQ(r.seed_gamma, fam.seed_gamma);
    std::uint64_t hash;
    std::memcpy(&hash, &r.key_hash, sizeof hash);
    EXPECT_EQ(hash, fam.key.hash);
    EXPECT_EQ(r.n_contacts, static_cast<std::int64_t>(fam.backbone.contacts.size()));
    EXPECT_EQ(r.backbone_size, fam.backbone.size);
    EXPECT_EQ(r.valid, fam.valid_seed);
    for (std::size_t k = 0; k < 3; ++k) {
      const auto& p = fam.points[k];
      const FamilySample& q = back.samples[3 * f + k];
      EXPECT_EQ(q.gamma, p.gamma);
      EXPECT_EQ(q.phi_j, p.phi);
      EXPECT_EQ(q.dphi_dgamma, p.dphi);
      EXPECT_EQ(q.min_force, p.min_force);
      EXPECT_EQ(q.min_gap, p.min_gap);
      EXPECT_EQ(q.L, p.L);
    }
  }
  // the written-only groups hold what the map says
  const H5Reader in(path("f.h5"));
  EXPECT_EQ(in.read_int("/families/key_certificate").data, (std::vector<std::int64_t>{4, 2, 0, 7, 4, 2, 1, 7}));
  EXPECT_EQ(in.read_int("/families/contacts").dims, (Dims{7, 4}));
  EXPECT_EQ(in.read_int("/events/from_family").data, (std::vector<std::int64_t>{0}));
  EXPECT_EQ(in.read_int("/events/type").data, (std::vector<std::int64_t>{0}));
  EXPECT_EQ(in.read_double("/families/upper/phi_next").data[0], 0.85);
  EXPECT_TRUE(std::isnan(in.read_double("/families/upper/phi_next").data[1]));
  EXPECT_EQ(in.read_int("/grid/state_offset").data, (std::vector<std::int64_t>{0, 2}));
  EXPECT_EQ(in.read_int("/refine/round").data, (std::vector<std::int64_t>{1}));
  EXPECT_EQ(in.attr_int("/", "stat_n_families"), 2);
  EXPECT_FALSE(in.has_attr("/", "stat_label"));
}

TEST_F(FamiliesFileTest, DatasetsAreTheDocumentedOnesWithTheirTypes) {
  const SampleMap s;
  write_families_file(path("f.h5"), {{"n", 4}}, s.map, s.statistics, s.checks, s.spectrum, s.canonical, kSummary);
  const H5Reader in(path("f.h5"));
  const testing::SchemaDoc doc("families.md");
  const auto stored = in.datasets();
  const auto layout = families_layout();
  EXPECT_EQ(stored.size(), layout.size()) << "with /check and /grid_method every declared dataset is written";
  for (const auto& [name, type] : stored) {
    EXPECT_EQ(doc.type_of(name).value_or("(not documented)"), type) << name;
    bool declared = false;
    for (const auto& d : layout) declared = declared || (d.dataset == name && type_word(d.type) == type);
    EXPECT_TRUE(declared) << name << " (" << type << ") is not declared by families_layout";
  }
}

TEST_F(FamiliesFileTest, AFamilyGraphIsReadBack) {
  FamilyGraphFile f;
  f.families = {{0.1, 0.84, 2, 1, 1, 10.0}, {0.0, 0.85, 0, 3, 0, std::nan("")}};
  f.edges = {{0, 1, 2, 0}, {1, 0, 0, 3}};
  f.pearson_inflow_phi = -0.5;
  write_family_graph_file(path("g.h5"), {{"tolerance", 1e-8}}, f);
  const FamilyGraphFile back = read_family_graph_file(path("g.h5"));
  EXPECT_EQ(back.parameters, (nlohmann::json{{"tolerance", 1e-8}}));
  EXPECT_EQ(back.pearson_inflow_phi, -0.5);
  ASSERT_EQ(back.families.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(back.families[k].length, f.families[k].length);
    EXPECT_EQ(back.families[k].mean_phi_j, f.families[k].mean_phi_j);
    EXPECT_EQ(back.families[k].jump_events, f.families[k].jump_events);
    EXPECT_EQ(back.families[k].kink_events, f.families[k].kink_events);
    EXPECT_EQ(back.families[k].trajectories, f.families[k].trajectories);
  }
  EXPECT_EQ(back.families[0].per_unit_length, 10.0);
  EXPECT_TRUE(std::isnan(back.families[1].per_unit_length));
  ASSERT_EQ(back.edges.size(), 2u);
  EXPECT_EQ(back.edges[1].from, 1);
  EXPECT_EQ(back.edges[1].to, 0);
  EXPECT_EQ(back.edges[1].kinks, 3);
  EXPECT_EQ(back.edges[0].jumps, 2);

  const H5Reader in(path("g.h5"));
  const testing::SchemaDoc doc("family_graph.md");
  const auto stored = in.datasets();
  EXPECT_EQ(stored.size(), family_graph_layout().size());
  for (const auto& [name, type] : stored) EXPECT_EQ(doc.type_of(name).value_or("(not documented)"), type) << name;
}

TEST_F(FamiliesFileTest, AnEdgeOutsideTheFamiliesIsRefused) {
  FamilyGraphFile f;
  f.families = {{0.1, 0.84, 2, 1, 1, 10.0}};
  f.edges = {{0, 1, 2, 0}};
  write_family_graph_file(path("g.h5"), {}, f);
  EXPECT_THROW((void)read_family_graph_file(path("g.h5")), InputError);
}

}  // namespace
}  // namespace msfam::io
