// Map files (written here with H5Writer, data/schema/map.md) -> read_transition_map ->
// orbit report: JSON, table and the REPORT.h5 layout (data/schema/orbits.md).
#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

#include "graph/orbit_report.hpp"
#include "graph/transition_map.hpp"
#include "io/cli.hpp"
#include "io/h5.hpp"
#include "io/map_file.hpp"
#include "io/orbits_file.hpp"

namespace msfam::graph {
namespace {

namespace fs = std::filesystem;

class MapFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("msfam-graph-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // 0 -> 1 -> 2 -> 2 (fixed point), 3 <-> 4 (period 2), 5 -> unknown; catalog = 0..4.
  static TransitionMap small_map() {
    TransitionMap m;
    m.n = 6;
    m.catalog_states = 5;
    m.repeats = 1;
    m.dest = {1, 2, 2, 4, 3, -1};
    m.phi_j = {0.80, 0.81, 0.84, 0.82, 0.83, 0.79};
    m.transitions = counts_from_functional(m.dest);
    return m;
  }
  std::string write(const std::string& name, const TransitionMap& m) {
    io::H5Writer out(path(name));
    cli::write_provenance(out, "transitions", {{"test", true}});
    msfam::io::write_transition_map(out, m);
    out.commit();
    return path(name);
  }
  fs::path dir_;
};

TEST_F(MapFiles, RoundTrip) {
  const auto m = small_map();
  const auto back = msfam::io::read_transition_map(write("map.h5", m));
  EXPECT_EQ(back.n, 6);
  EXPECT_EQ(back.catalog_states, 5);
  EXPECT_EQ(back.dest, m.dest);
  EXPECT_EQ(back.phi_j, m.phi_j);
  EXPECT_EQ(back.transitions.from, m.transitions.from);
  EXPECT_EQ(back.transitions.to, m.transitions.to);
  EXPECT_EQ(back.transitions.count, m.transitions.count);
}

// Each malformed file gives a runtime_error whose one-line message names the problem.
TEST_F(MapFiles, MalformedMapsAreRejectedWithOneLine) {
  auto expect_error = [](const std::string& file, const std::string& needle) {
    try {
      (void)msfam::io::read_transition_map(file);
      ADD_FAILURE() << "no error for " << file;
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(needle), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  };
  expect_error(path("does-not-exist.h5"), "does not exist");
  {
    auto m = small_map();
    m.dest[3] = 6;
    io::H5Writer out(path("range.h5"));
    msfam::io::write_transition_map(out, m);
    out.commit();
    expect_error(path("range.h5"), "/map/dest[3] = 6");
  }
  {
    io::H5Writer out(path("nophi.h5"));
    out.write("/map/dest", std::vector<std::int64_t>{0});
    out.attr("/", "n", std::int64_t{4});
    out.attr("/", "states", std::int64_t{1});
    out.commit();
    expect_error(path("nophi.h5"), "missing dataset /map/phi_j");
  }
  {
    auto m = small_map();
    m.transitions.to[0] = -3;
    io::H5Writer out(path("trans.h5"));
    msfam::io::write_transition_map(out, m);
    out.commit();
    expect_error(path("trans.h5"), "/map/transitions entry 0");
  }
  {
    auto m = small_map();
    io::H5Writer out(path("states.h5"));
    msfam::io::write_transition_map(out, m);
    out.attr("/", "states", std::int64_t{7});
    out.commit();
    expect_error(path("states.h5"), "attribute states = 7");
  }
  {
    auto m = small_map();
    m.phi_j.pop_back();
    io::H5Writer out(path("phi.h5"));
    msfam::io::write_transition_map(out, m);
    out.commit();
    expect_error(path("phi.h5"), "/map/phi_j has 5 entries");
  }
}

TEST_F(MapFiles, ReportOfTheSmallMap) {
  const auto m = msfam::io::read_transition_map(write("map.h5", small_map()));
  const auto r = make_orbit_report(m);
  EXPECT_FALSE(r.has_classes);  // deterministic, no splitting
  const auto j = msfam::io::orbit_report_json(r);
  EXPECT_EQ(j.at("n"), 6);
  EXPECT_EQ(j.at("states"), 6);
  EXPECT_EQ(j.at("undetermined"), 1);
  ASSERT_EQ(j.at("orbits").size(), 2u);
  const auto& o0 = j.at("orbits")[0];
  EXPECT_EQ(o0.at("period"), 1);
  EXPECT_EQ(o0.at("transient_max"), 2);
  EXPECT_EQ(o0.at("basin_size"), 3);
  EXPECT_EQ(o0.at("basin_starts"), 3);
  EXPECT_EQ(o0.at("states"), std::vector<std::int64_t>{2});
  EXPECT_DOUBLE_EQ(o0.at("mean_phi_j").get<double>(), 0.84);
  EXPECT_DOUBLE_EQ(o0.at("mean_transient").get<double>(), 1.0);
  const auto& o1 = j.at("orbits")[1];
  EXPECT_EQ(o1.at("period"), 2);
  EXPECT_EQ(o1.at("transient_max"), 0);
  EXPECT_EQ(o1.at("states"), (std::vector<std::int64_t>{3, 4}));
  EXPECT_DOUBLE_EQ(o1.at("mean_phi_j").get<double>(), (0.82 + 0.83) / 2);
  // starts 0..4: {0,1,2,3,4} -> {1,2,4,3} -> {2,3,4}, then all on orbits.
  EXPECT_EQ(j.at("contraction").at("distinct"), (std::vector<std::int64_t>{5, 4, 3}));
  const auto table = report_table(r);
  EXPECT_NE(table.find("2 periodic orbits"), std::string::npos) << table;
  EXPECT_NE(table.find("0.840000"), std::string::npos) << table;

  {
    io::H5Writer out(path("report.h5"));
    msfam::io::write_orbit_report(out, r);
    out.commit();
  }
  const io::H5Reader in(path("report.h5"));
  EXPECT_EQ(in.read_int("/orbits/period").data, (std::vector<std::int64_t>{1, 2}));
  EXPECT_EQ(in.read_int("/orbits/states").data, (std::vector<std::int64_t>{2, 3, 4}));
  EXPECT_EQ(in.read_int("/orbits/state_offsets").data, (std::vector<std::int64_t>{0, 1, 3}));
  EXPECT_EQ(in.read_int("/orbits/basin_states").data, (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(in.read_int("/states/transient").data, (std::vector<std::int64_t>{2, 1, 0, 0, 0, -1}));
  EXPECT_EQ(in.read_int("/states/orbit").data, (std::vector<std::int64_t>{0, 0, 0, 1, 1, -1}));
  EXPECT_EQ(in.read_double("/contraction/fraction").data, (std::vector<double>{1.0, 0.8, 0.6}));
  EXPECT_EQ(in.attr_int("/", "orbits"), 2);
  EXPECT_FALSE(in.exists("/classes"));
}

// Splitting in the observed transitions switches the stochastic analysis on.
TEST_F(MapFiles, SplittingMapReportsClosedClasses) {
  TransitionMap m;
  m.n = 8;
  m.catalog_states = 3;
  m.repeats = 4;
  m.dest = {1, 1, 2, -1};  // a noisy run's dest: most frequent destination (or -1)
  m.phi_j = {0.8, 0.85, 0.83, 0.81};
  m.transitions.states = 4;
  // 0 -> 1 (3x), 0 -> 2 (1x); 1 -> 1; 2 -> 2 (2x), 2 -> 3 (2x); 3 -> 3.
  m.transitions.from = {0, 0, 1, 2, 2, 3};
  m.transitions.to = {1, 2, 1, 2, 3, 3};
  m.transitions.count = {3, 1, 4, 2, 2, 4};
  const auto r = make_orbit_report(msfam::io::read_transition_map(write("noisy.h5", m)));
  ASSERT_TRUE(r.has_classes);
  const auto& s = r.stochastic;
  ASSERT_EQ(s.classes.size(), 2u);  // {1}, {3}
  ASSERT_TRUE(s.absorption_solved);
  // From 2: P(stay) = 1/2 each step -> ends in {3} w.p. 1. From 0: 3/4 -> {1}, 1/4 -> {3}.
  EXPECT_NEAR(s.absorption_at(0, 0), 0.75, 1e-12);
  EXPECT_NEAR(s.absorption_at(0, 1), 0.25, 1e-12);
  EXPECT_NEAR(s.absorption_at(2, 1), 1.0, 1e-12);
  // Starts 0, 1, 2 uniformly: P({1}) = (0.75 + 1 + 0) / 3.
  EXPECT_NEAR(r.class_start_probability[0], 1.75 / 3, 1e-12);
  const auto j = msfam::io::orbit_report_json(r);
  EXPECT_EQ(j.at("classes").at("closed").size(), 2u);
  EXPECT_TRUE(j.at("classes").at("splitting").get<bool>());
  io::H5Writer out(path("noisy-report.h5"));
  msfam::io::write_orbit_report(out, r);
  out.commit();
  const io::H5Reader in(path("noisy-report.h5"));
  const auto abs = in.read_double("/classes/absorption");
  EXPECT_EQ(abs.dims, (io::Dims{4, 2}));
  EXPECT_NEAR(abs.data[1], 0.25, 1e-12);
}

}  // namespace
}  // namespace msfam::graph
