// msfam export --catalog CAT.h5 --index I --format extxyz|gsd|lammps -o FILE [--json]
// msfam export --map MAP.h5 | --family-graph FG.h5 --format graphml|edges -o FILE
//   (the graph: tools/graph_export.hpp)
//
// One catalog state (data/schema/catalog.md, row I of /packings) at its exact jamming
// point (`positions_jamming`, `box_length_jamming`, `diameters`, `gamma`) in a format
// the tools of the field read:
//   extxyz  extended XYZ (ASE, OVITO): Lattice= of the sheared cell a1 = (L,0,0),
//           a2 = (γL, L, 0), a3 = (0,0,1), pbc="T T F"; columns species (H = the smaller
//           diameter, He = the larger: ASE wants element symbols), pos (z = 0), radius
//           and rattler (1 for rattlers). Positions wrapped into the cell [0,1)².
//   lammps  LAMMPS data file, atom_style sphere (id type diameter density x y z),
//           triclinic box 0..L × 0..L × −0.5..0.5 with tilt xy = γL − kL reduced to
//           |xy| ≤ L/2 (k integer: the same lattice), positions wrapped into that box.
//   gsd     HOOMD-blue GSD (hoomd schema, frame 0): box [L, L, 0, γ, 0, 0] (2D: Lz = 0),
//           dimensions 2, types small/large, positions wrapped into the centred box.
//           The hoomd schema stores float32; the float64 values are also written as
//           log chunks log/msfam/{position,diameter,box} for exact round trips. Written
//           by tools/export_gsd.py with Debian's python3-gsd (C has no Debian package).
// Positions are the catalog's up to lattice vectors (no translation, no rotation).
// Output goes to a temporary file renamed onto FILE.
#include <cmath>
#include <cstdio>
#include <array>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>
#include <unistd.h>

#include <fmt/core.h>

#include "io/cli.hpp"
#include "io/h5.hpp"
#include "script.hpp"
#include "graph_export.hpp"
#include "msfam_version.hpp"

namespace {

namespace fs = std::filesystem;

struct Options {
  std::string catalog, map, family_graph;
  std::int64_t index = -1;
  std::string format;
  std::string output;
  bool json = false;
};

/// One state at its jamming point.
struct State {
  int n = 0;
  double L = 0, gamma = 0, phi_j = 0;
  std::vector<double> x, y, diameter;
  std::vector<int> rattler;
  std::vector<int> type;               // 0 … types-1, by ascending diameter
  std::vector<double> type_diameter;   // ascending
};

State read_state(const Options& opt) {
  if (!fs::is_regular_file(opt.catalog))
    throw msfam::cli::UsageError("catalog " + opt.catalog + " does not exist");
  std::unique_ptr<msfam::io::H5Reader> in;
  try {
    in = std::make_unique<msfam::io::H5Reader>(opt.catalog);
  } catch (const std::exception&) {
    throw msfam::cli::UsageError(opt.catalog + " is not an HDF5 file");
  }
  if (!in->exists("/packings/positions_jamming") || !in->exists("/packings/box_length_jamming"))
    throw msfam::cli::UsageError(opt.catalog + " is not a catalog file (no /packings/positions_jamming)");
  const auto pos = in->read_double("/packings/positions_jamming");
  const auto box = in->read_double("/packings/box_length_jamming");
  const auto gam = in->read_double("/packings/gamma");
  const auto dia = in->read_double("/packings/diameters");
  const auto phi = in->read_double("/packings/phi_j");
  const auto rat = in->read_uint8("/packings/rattler");
  if (pos.dims.size() != 3 || pos.dims[2] != 2)
    throw msfam::io::InputError(opt.catalog + ": /packings/positions_jamming is not [K, N, 2]");
  {
    // The one state exported must be complete and finite (data/SCHEMA.md, "What readers check").
    const hsize_t K = pos.dims[0], N = pos.dims[1];
    in->expect_dims("/packings/box_length_jamming", box, {K});
    in->expect_dims("/packings/gamma", gam, {K});
    in->expect_dims("/packings/phi_j", phi, {K});
    in->expect_dims("/packings/diameters", dia, {K, N});
    in->expect_dims("/packings/rattler", rat, {K, N});
    in->expect_finite("/packings/positions_jamming", pos.data);
    in->expect_finite("/packings/diameters", dia.data, true);
  }
  const auto K = static_cast<std::int64_t>(pos.dims[0]);
  if (opt.index < 0 || opt.index >= K)
    throw msfam::cli::UsageError(fmt::format("--index must be in 0 … {} (the catalog has {} states), got {}",
                                             K - 1, K, opt.index));
  State s;
  s.n = static_cast<int>(pos.dims[1]);
  const auto k = static_cast<std::size_t>(opt.index);
  const auto n = static_cast<std::size_t>(s.n);
  s.L = box.data.at(k);
  s.gamma = gam.data.at(k);
  s.phi_j = phi.data.at(k);
  std::set<double> sizes;
  for (std::size_t i = 0; i < n; ++i) {
    s.x.push_back(pos.data.at((k * n + i) * 2));
    s.y.push_back(pos.data.at((k * n + i) * 2 + 1));
    s.diameter.push_back(dia.data.at(k * n + i));
    s.rattler.push_back(rat.data.at(k * n + i));
    sizes.insert(s.diameter.back());
  }
  s.type_diameter.assign(sizes.begin(), sizes.end());
  for (double d : s.diameter)
    s.type.push_back(static_cast<int>(std::distance(sizes.begin(), sizes.find(d))));
  if (!(s.L > 0) || !std::isfinite(s.L) || !std::isfinite(s.gamma))
    throw msfam::io::InputError(fmt::format("{}: state {} has no valid cell (L = {}, gamma = {})",
                                         opt.catalog, opt.index, s.L, s.gamma));
  return s;
}

/// Wrap (x, y) into the cell spanned by a1 = (L, 0), a2 = (tilt·L, L) (tilt = xy / L):
/// fractional coordinates in [lo, lo + 1).
void wrap(double& x, double& y, double L, double tilt, double lo) {
  double t = y / L;
  double s = x / L - tilt * t;
  s -= std::floor(s - lo);
  t -= std::floor(t - lo);
  if (s >= lo + 1) s = lo;  // rounding of s − floor(s) onto the upper face
  if (t >= lo + 1) t = lo;
  x = L * (s + tilt * t);
  y = L * t;
}

// Shortest decimal that reads back as the same double.
std::string g17(double v) { return fmt::format("{}", v); }

std::string extxyz(const State& s, const Options& opt) {
  static const char* symbols[] = {"H", "He", "Li", "Be", "B", "C", "N", "O"};
  if (s.type_diameter.size() > 8) throw std::runtime_error("more than 8 disk sizes");
  std::ostringstream o;
  o << s.n << "\n";
  const double L = s.L;
  o << "Lattice=\"" << g17(L) << " 0 0 " << g17(s.gamma * L) << " " << g17(L) << " 0 0 0 1\" "
    << "Properties=species:S:1:pos:R:3:radius:R:1:rattler:I:1 pbc=\"T T F\" "
    << "gamma=" << g17(s.gamma) << " box_length=" << g17(L) << " phi_j=" << g17(s.phi_j)
    << " msfam_index=" << opt.index << " msfam_version=\"" << MSFAM_VERSION << "\""
    << " msfam_git_describe=\"" << MSFAM_GIT_DESCRIBE << "\"";
  for (std::size_t t = 0; t < s.type_diameter.size(); ++t)
    o << " species_" << symbols[t] << "_diameter=" << g17(s.type_diameter[t]);
  o << "\n";
  for (int i = 0; i < s.n; ++i) {
    double x = s.x[i], y = s.y[i];
    wrap(x, y, L, s.gamma, 0.0);
    o << symbols[s.type[i]] << " " << g17(x) << " " << g17(y) << " 0 " << g17(s.diameter[i] / 2)
      << " " << s.rattler[i] << "\n";
  }
  return o.str();
}

std::string lammps(const State& s, const Options& opt) {
  const double L = s.L;
  // Tilt reduced to |xy| <= L/2: a2' = a2 − k a1 spans the same lattice.
  const double k = std::ceil(s.gamma - 0.5);
  const double tilt = s.gamma - k;
  std::ostringstream o;
  o << "LAMMPS data file: msfam catalog " << opt.catalog << " state " << opt.index
    << " at its jamming point (gamma = " << g17(s.gamma) << ", phi_J = " << g17(s.phi_j)
    << ", msfam " << MSFAM_VERSION << " " << MSFAM_GIT_DESCRIBE << "); atom_style sphere, dimension 2\n\n";
  o << s.n << " atoms\n" << s.type_diameter.size() << " atom types\n\n";
  o << "0 " << g17(L) << " xlo xhi\n0 " << g17(L) << " ylo yhi\n-0.5 0.5 zlo zhi\n";
  o << g17(tilt * L) << " 0 0 xy xz yz\n\n";
  o << "Atoms # sphere\n\n";
  for (int i = 0; i < s.n; ++i) {
    double x = s.x[i], y = s.y[i];
    wrap(x, y, L, tilt, 0.0);
    o << (i + 1) << " " << (s.type[i] + 1) << " " << g17(s.diameter[i]) << " 1 " << g17(x) << " "
      << g17(y) << " 0\n";
  }
  return o.str();
}

/// Runs tools/export_gsd.py on a JSON description of the frame; it writes `tmp`.
void write_gsd(const State& s, const std::string& tmp) {
  nlohmann::json j;
  const double L = s.L;
  std::vector<std::array<double, 2>> p;
  for (int i = 0; i < s.n; ++i) {
    double x = s.x[i], y = s.y[i];
    wrap(x, y, L, s.gamma, -0.5);
    p.push_back({x, y});
  }
  j["box"] = {L, L, 0.0, s.gamma, 0.0, 0.0};
  j["positions"] = p;
  j["diameters"] = s.diameter;
  j["typeid"] = s.type;
  std::vector<std::string> types;
  for (std::size_t t = 0; t < s.type_diameter.size(); ++t)
    types.push_back(s.type_diameter.size() == 2 ? (t == 0 ? "small" : "large") : "T" + std::to_string(t));
  j["types"] = types;
  j["rattler"] = s.rattler;
  j["phi_j"] = s.phi_j;
  j["gamma"] = s.gamma;
  j["msfam_version"] = MSFAM_VERSION;
  j["msfam_git_describe"] = MSFAM_GIT_DESCRIBE;
  const std::string json_path = tmp + ".json";
  {
    std::ofstream f(json_path);
    f << j.dump();  // nlohmann dumps doubles in shortest round-trip form
    if (!f) throw std::runtime_error("cannot write " + json_path);
  }
  const auto script = msfam::cli::find_script("export_gsd.py", "MSFAM_EXPORT_GSD");
  msfam::cli::ScriptResult res;
  try {
    res = msfam::cli::run_script(script, {json_path, tmp});
  } catch (...) {
    fs::remove(json_path);
    throw;
  }
  fs::remove(json_path);
  if (res.exit_status != 0) {
    fs::remove(tmp);
    throw std::runtime_error("gsd export (" + script.string() + ") failed: " +
                             (res.last_error.empty() ? "no message" : res.last_error));
  }
}

/// --map / --family-graph: the graph as GraphML or an edge list (tools/graph_export.hpp).
void run_graph(const Options& opt) {
  if (!opt.catalog.empty() || opt.index != -1)
    throw msfam::cli::UsageError("--catalog/--index do not combine with --map or --family-graph");
  if (!opt.map.empty() && !opt.family_graph.empty())
    throw msfam::cli::UsageError("give one of --map, --family-graph");
  const std::string& in = opt.map.empty() ? opt.family_graph : opt.map;
  if (!fs::is_regular_file(in)) throw msfam::cli::UsageError(in + " does not exist");
  msfam::cli::check_output_path(opt.output);
  const double t0 = msfam::cli::now_seconds();
  const auto g = msfam::tools::export_graph(in, !opt.family_graph.empty(), opt.format);
  const std::string tmp = opt.output + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream f(tmp);
    f << g.text;
    f.close();
    if (!f) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error("cannot write " + tmp);
    }
  }
  fs::rename(tmp, opt.output);
  if (opt.json)
    msfam::cli::print_json({{"stage", "export"}, {"version", MSFAM_VERSION}, {"input", in}, {"graph", g.kind}, {"format", opt.format},
                            {"output", opt.output}, {"nodes", g.nodes}, {"edges", g.edges},
                            {"seconds", msfam::cli::now_seconds() - t0}});
}

void run(const Options& opt) {
  if (!opt.map.empty() || !opt.family_graph.empty()) return run_graph(opt);
  if (opt.catalog.empty() || opt.index == -1)
    throw msfam::cli::UsageError("give --catalog CAT.h5 --index I (a state), or --map / --family-graph (a graph)");
  if (opt.format != "extxyz" && opt.format != "gsd" && opt.format != "lammps")
    throw msfam::cli::UsageError("--format must be extxyz, gsd or lammps, got '" + opt.format + "'");
  msfam::cli::check_output_path(opt.output, {opt.catalog});
  const double t0 = msfam::cli::now_seconds();
  const State s = read_state(opt);
  msfam::io::TempOutput out(opt.output);  // removed on every error path and on SIGTERM
  const std::string& tmp = out.path();
  if (opt.format == "gsd") {
    write_gsd(s, tmp);
  } else {
    std::ofstream f(tmp);
    f << (opt.format == "extxyz" ? extxyz(s, opt) : lammps(s, opt));
    f.close();
    if (!f) throw std::runtime_error("cannot write " + tmp);
  }
  out.commit();
  if (opt.json)
    msfam::cli::print_json({{"stage", "export"},
                            {"catalog", opt.catalog},
                            {"index", opt.index},
                            {"format", opt.format},
                            {"output", opt.output},
                            {"n", s.n},
                            {"gamma", s.gamma},
                            {"box_length", s.L},
                            {"phi_j", s.phi_j},
                            {"seconds", msfam::cli::now_seconds() - t0}});
}

void setup(CLI::App& sub) {
  auto opt = std::make_shared<Options>();
  sub.add_option("--catalog", opt->catalog, "catalog file (msfam enumerate / merge / explore)");
  sub.add_option("--index", opt->index, "state (row of /packings, 0-based)");
  sub.add_option("--map", opt->map, "transition map (msfam transitions): export its graph");
  sub.add_option("--family-graph", opt->family_graph, "family graph (msfam family-graph): export it");
  sub.add_option("--format", opt->format, "extxyz, gsd or lammps for a state; graphml or edges for a graph")
      ->required();
  sub.add_option("-o,--output", opt->output, "output file")->required();
  sub.add_flag("--json", opt->json, "print a JSON summary");
  sub.callback([opt] { run(*opt); });
}

const bool registered = msfam::cli::register_command(
    {"export", "a catalog state as extended XYZ, GSD (HOOMD) or a LAMMPS data file; a map or family graph as GraphML or an edge list", setup});

}  // namespace
