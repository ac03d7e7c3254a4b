// Trajectory files (io/trajectory_file.hpp, data/schema/trajectory.md): what is written is
// read back field by field, and the file's datasets are the ones the schema documents,
// with the documented types.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "io/h5.hpp"
#include "io/trajectory_file.hpp"
#include "io_test_files.hpp"
#include "schema_doc.hpp"

namespace msfam::io {
namespace {

using testing::TempDir;
using TrajectoryFile = TempDir;

constexpr int kDisks = 4;

/// Two paths with distinct values in every field (events with lost and gained contacts, a
/// NaN reference, frames, wrap counters, a key above 2^63).
std::vector<sim::ShearPath> sample_paths() {
  std::vector<sim::ShearPath> paths(2);
  for (int t = 0; t < 2; ++t) {
    auto& p = paths[static_cast<std::size_t>(t)];
    p.gamma0 = 0.1 * t;
    p.total_steps = 10 + t;
    p.gamma_end = 0.5 + t;
    for (int k = 0; k < 3 + t; ++k) {
      sim::ShearRecord r;
      r.step = k;
      r.gamma = 0.01 * k + t;
      r.phi_j = 0.8 + 1e-3 * k;
      r.phi_protocol = 0.8 + 2e-3 * k;
      r.ms = (k % 2) == 0;
      r.recoveries = k + t;
      r.rejam = static_cast<sim::Rejam>(k % 4);
      r.backbone_size = 3 + (k % 2);
      r.n_contacts = 5 + k;
      r.network_key = 0xF000000000000000ull + static_cast<std::uint64_t>(17 * k + t);
      r.max_nonaffine = 1e-4 * (k + 1);
      p.records.push_back(r);
    }
    for (int k = 0; k < 2; ++k) {
      sim::ShearEvent e;
      e.step = k + 1;
      e.gamma_lo = 0.1 * k + t;
      e.gamma_hi = 0.1 * k + t + 1e-7;
      e.type = static_cast<sim::EventType>((k + t) % 3);
      e.phi_before = 0.81 + 0.01 * k;
      e.phi_after = 0.82 + 0.01 * k;
      e.displacement = 0.5 * k;
      e.lost = {{0, 1, k, -1}};
      e.gained = {{1, 2, 0, 1}, {2, 3, -1, k}};
      e.phi_violation = k == 1;
      e.phi_old_branch = k == 0 ? std::numeric_limits<double>::quiet_NaN() : 0.79;
      e.ms_before = k == 0;
      e.ms_after = true;
      e.probes = 7 + k;
      e.refined = k == 1;
      p.events.push_back(e);
    }
    for (int f = 0; f < 2; ++f) {
      sim::Vec x(2 * kDisks);
      for (int i = 0; i < 2 * kDisks; ++i) x[i] = 0.1 * i + f + t;
      p.frames.push_back({5 * f, sim::Cell{2.5 + t, 0.01 * f}, x});
    }
    p.current.step = 4 + t;
    p.current.cell = sim::Cell{2.4 + t, 0.03 * t};
    p.current.x = sim::Vec::LinSpaced(2 * kDisks, 0.0, 1.0 + t);
    p.current.wrap.resize(2 * kDisks);
    for (int i = 0; i < 2 * kDisks; ++i) p.current.wrap[static_cast<std::size_t>(i)] = i - 3 + t;
  }
  return paths;
}

nlohmann::json sample_parameters() {
  return {{"dgamma", 1e-3}, {"gamma_max", 1.5}, {"noise", 0.0}, {"protocol", "reference"}, {"seed", 3}};
}

bool same_double(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

TEST_F(TrajectoryFile, WhatIsWrittenIsReadBack) {
  const auto paths = sample_paths();
  const std::vector<double> diameters{1, 1, 1.4, 1.4};
  write_trajectory_file(path("t.h5"), sample_parameters(), kDisks, {3, 1}, paths, diameters, false);
  const Trajectories back = read_trajectory_file(path("t.h5"));
  EXPECT_EQ(back.n, kDisks);
  EXPECT_FALSE(back.complete);
  EXPECT_EQ(back.parameters, sample_parameters());
  EXPECT_EQ(back.starts, (std::vector<std::int64_t>{3, 1}));
  EXPECT_EQ(back.diameters, diameters);
  ASSERT_EQ(back.paths.size(), paths.size());
  for (std::size_t t = 0; t < paths.size(); ++t) {
    const auto &a = paths[t], &b = back.paths[t];
    EXPECT_EQ(a.gamma0, b.gamma0);
    EXPECT_EQ(a.total_steps, b.total_steps);
    EXPECT_EQ(a.gamma_end, b.gamma_end);
    ASSERT_EQ(a.records.size(), b.records.size());
    for (std::size_t k = 0; k < a.records.size(); ++k) {
      const auto &r = a.records[k], &s = b.records[k];
      EXPECT_EQ(r.step, s.step);
      EXPECT_EQ(r.gamma, s.gamma);
      EXPECT_EQ(r.phi_j, s.phi_j);
      EXPECT_EQ(r.phi_protocol, s.phi_protocol);
      EXPECT_EQ(r.ms, s.ms);
      EXPECT_EQ(r.recoveries, s.recoveries);
      EXPECT_EQ(r.rejam, s.rejam);
      EXPECT_EQ(r.backbone_size, s.backbone_size);
      EXPECT_EQ(r.n_contacts, s.n_contacts);
      EXPECT_EQ(r.network_key, s.network_key);
      EXPECT_EQ(r.max_nonaffine, s.max_nonaffine);
    }
    ASSERT_EQ(a.events.size(), b.events.size());
    for (std::size_t k = 0; k < a.events.size(); ++k) {
      const auto &e = a.events[k], &f = b.events[k];
      EXPECT_EQ(e.step, f.step);
      EXPECT_EQ(e.gamma_lo, f.gamma_lo);
      EXPECT_EQ(e.gamma_hi, f.gamma_hi);
      EXPECT_EQ(e.type, f.type);
      EXPECT_EQ(e.phi_before, f.phi_before);
      EXPECT_EQ(e.phi_after, f.phi_after);
      EXPECT_EQ(e.displacement, f.displacement);
      EXPECT_EQ(e.lost, f.lost);
      EXPECT_EQ(e.gained, f.gained);
      EXPECT_EQ(e.phi_violation, f.phi_violation);
      EXPECT_TRUE(same_double(e.phi_old_branch, f.phi_old_branch)) << e.phi_old_branch << " " << f.phi_old_branch;
      EXPECT_EQ(e.ms_before, f.ms_before);
      EXPECT_EQ(e.ms_after, f.ms_after);
      EXPECT_EQ(e.probes, f.probes);
      EXPECT_EQ(e.refined, f.refined);
    }
    ASSERT_EQ(a.frames.size(), b.frames.size());
    for (std::size_t k = 0; k < a.frames.size(); ++k) {
      EXPECT_EQ(a.frames[k].step, b.frames[k].step);
      EXPECT_EQ(a.frames[k].cell.L, b.frames[k].cell.L);
      EXPECT_EQ(a.frames[k].cell.gamma, b.frames[k].cell.gamma);
      EXPECT_EQ(a.frames[k].x, b.frames[k].x);
    }
    EXPECT_EQ(a.current.step, b.current.step);
    EXPECT_EQ(a.current.cell.L, b.current.cell.L);
    EXPECT_EQ(a.current.cell.gamma, b.current.cell.gamma);
    EXPECT_EQ(a.current.x, b.current.x);
    EXPECT_EQ(a.current.wrap, b.current.wrap);
  }
}

TEST_F(TrajectoryFile, DatasetsAreTheDocumentedOnesWithTheirTypes) {
  write_trajectory_file(path("t.h5"), sample_parameters(), kDisks, {3, 1}, sample_paths(), {1, 1, 1.4, 1.4}, true);
  const H5Reader in(path("t.h5"));
  const testing::SchemaDoc doc("trajectory.md");
  const auto stored = in.datasets();
  const auto layout = trajectory_layout(kDisks);
  EXPECT_EQ(stored.size(), layout.size()) << "the file holds exactly the datasets of the format's tables";
  for (const auto& [name, type] : stored) {
    EXPECT_EQ(doc.type_of(name).value_or("(not documented)"), type) << name;
    bool declared = false;
    for (const auto& d : layout)
      declared = declared || (d.dataset == name && type_word(d.type) == type);
    EXPECT_TRUE(declared) << name << " (" << type << ") is not declared by trajectory_layout";
  }
}

TEST_F(TrajectoryFile, AFileWithAnotherStageIsRefused) {
  {
    H5Writer out(path("x.h5"));
    out.attr("/", "stage", std::string("families"));
    out.commit();
  }
  EXPECT_THROW((void)read_trajectory_file(path("x.h5")), InputError);
}

}  // namespace
}  // namespace msfam::io
