// msfam._core — Python bindings (pybind11) to the core of msfam::sim: a packing of disks
// in the shear-periodic cell (docs/methods.md §1), its energy, gradient and Hessian, the
// jamming protocols (§2) and the analysis of a jammed state (§3: contacts, rattlers, MS
// test; §2: exact jamming point φ_J and contact forces; §4: fingerprint).
//
// Conventions (those of sim/): lengths in small-disk diameters σ_s = 1; positions as
// an [N, 2] array, flattened internally to (x0, y0, x1, y1, …); the cell has side L
// and strain γ with lattice vectors a1 = (L, 0), a2 = (γL, L); pair law
// V2 = (ε/α)(1 − r/σ_ij)^α, ε = 1 (sim/pair_law.hpp). Everything runs on the calling
// thread; the GIL is released while a protocol runs.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/jamming.hpp"
#include "sim/packing.hpp"
#include "sim/potential.hpp"

namespace py = pybind11;
using namespace msfam::sim;

namespace {

using Positions = py::array_t<double, py::array::c_style | py::array::forcecast>;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

Vec flatten(const Positions& pos, std::size_t n) {
  if (pos.ndim() != 2 || pos.shape(1) != 2 || static_cast<std::size_t>(pos.shape(0)) != n)
    throw py::value_error("positions must be an [N, 2] array with N = len(diameters) = " + std::to_string(n));
  Vec x(2 * static_cast<Eigen::Index>(n));
  const double* p = pos.data();
  for (Eigen::Index k = 0; k < x.size(); ++k) x[k] = p[k];
  return x;
}

RowMat as_rows(const Vec& x) {
  return Eigen::Map<const RowMat>(x.data(), x.size() / 2, 2);
}

Disks make_disks(const std::vector<double>& diameters) {
  if (diameters.size() < 2) throw py::value_error("need at least 2 disks");
  for (double d : diameters)
    if (!(d > 0)) throw py::value_error("diameters must be positive");
  return Disks{diameters};
}

Cell make_cell(double L, double gamma) {
  if (!(L > 0) || !std::isfinite(L)) throw py::value_error("L must be positive and finite");
  if (!std::isfinite(gamma)) throw py::value_error("gamma must be finite");
  return Cell{L, gamma};
}

/// A configuration: disks, cell and positions, with the pair law of the potential.
struct Configuration {
  Potential pot;
  Cell cell;
  Vec x;
  Configuration(const Positions& pos, const std::vector<double>& diameters, double L, double gamma, double alpha)
      : pot(make_disks(diameters), PairLaw{alpha}), cell(make_cell(L, gamma)), x(flatten(pos, diameters.size())) {
    if (!(alpha > 1)) throw py::value_error("alpha must be > 1");
  }
};

py::dict contacts_dict(const std::vector<Contact>& cs, const std::vector<double>* forces) {
  const auto C = static_cast<py::ssize_t>(cs.size());
  py::array_t<std::int64_t> i(C), j(C), m(C), n(C);
  py::array_t<double> r(C), sigma(C);
  auto pi = i.mutable_unchecked<1>(), pj = j.mutable_unchecked<1>(), pm = m.mutable_unchecked<1>(),
       pn = n.mutable_unchecked<1>();
  auto pr = r.mutable_unchecked<1>(), ps = sigma.mutable_unchecked<1>();
  for (py::ssize_t c = 0; c < C; ++c) {
    const Contact& k = cs[static_cast<std::size_t>(c)];
    pi(c) = k.i, pj(c) = k.j, pm(c) = k.m, pn(c) = k.n, pr(c) = k.r, ps(c) = k.sigma;
  }
  py::dict d;
  d["i"] = i, d["j"] = j, d["m"] = m, d["n"] = n, d["r"] = r, d["sigma"] = sigma;
  if (forces) d["force"] = py::array_t<double>(static_cast<py::ssize_t>(forces->size()), forces->data());
  return d;
}

/// The analysed packing as a dict (the fields of sim::Packing, docs/methods.md §2–§4).
py::dict packing_dict(const Packing& p) {
  py::dict d;
  d["mechanically_stable"] = p.mechanically_stable;
  d["failure"] = p.failure;
  d["L"] = p.cell.L;
  d["gamma"] = p.cell.gamma;
  d["positions"] = as_rows(p.x);
  d["phi_protocol"] = p.phi_protocol;
  d["energy_per_particle"] = p.energy_per_particle;
  d["rattler"] = py::array_t<std::uint8_t>(static_cast<py::ssize_t>(p.rattler.size()), p.rattler.data());
  d["backbone_size"] = p.backbone_size;
  d["positive_modes"] = p.stability.positive_modes;
  d["expected_modes"] = p.stability.expected_modes;
  d["lambda_max"] = p.stability.lambda_max;
  d["eigenvalues"] = p.stability.eigenvalues;
  d["phi_j"] = p.phi_j;
  d["L_jamming"] = p.jam_cell.L;
  d["positions_jamming"] = p.x_jam.size() ? py::object(py::cast(as_rows(p.x_jam))) : py::object(py::none());
  d["jamming_residual"] = p.jam_residual;
  d["fingerprint"] = p.fingerprint;
  const bool have_forces = p.forces.size() == p.contacts.size() && !p.forces.empty();
  d["contacts"] = contacts_dict(p.contacts, have_forces ? &p.forces : nullptr);
  d["minimizations"] = p.minimizations;
  d["evaluations"] = p.evaluations;
  return d;
}

AnalysisOptions analysis_options(double ms_threshold) {
  AnalysisOptions o;
  o.ms_threshold = ms_threshold;
  return o;
}

ProtocolOptions protocol_options(const std::string& spec) {
  try {
    ProtocolOptions o = ProtocolOptions::from_spec(spec);
    if (const std::string err = o.validate(); !err.empty()) throw py::value_error(err);
    return o;
  } catch (const std::invalid_argument& e) {
    throw py::value_error(e.what());
  }
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "Bindings to msfam::sim: energy, gradient, Hessian, jamming protocols, analysis "
            "(lengths in small diameters; positions [N, 2]; cell a1 = (L, 0), a2 = (gamma L, L)).";

  py::class_<Configuration>(m, "Configuration",
                            "Disks (diameters, small = 1) at positions [N, 2] in the cell (L, gamma); "
                            "pair law V2 = (1/alpha)(1 - r/sigma_ij)^alpha for r < sigma_ij.")
      .def(py::init<const Positions&, const std::vector<double>&, double, double, double>(), py::arg("positions"),
           py::arg("diameters"), py::arg("L"), py::arg("gamma") = 0.0, py::arg("alpha") = 2.0)
      .def_property_readonly("n", [](const Configuration& c) { return c.pot.n(); })
      .def_property_readonly("L", [](const Configuration& c) { return c.cell.L; })
      .def_property_readonly("gamma", [](const Configuration& c) { return c.cell.gamma; })
      .def_property_readonly("positions", [](const Configuration& c) { return as_rows(c.x); })
      .def_property_readonly("phi", [](const Configuration& c) { return c.pot.disks().phi(c.cell.L); },
                             "packing fraction sum(pi d^2/4) / L^2")
      .def("energy", [](const Configuration& c) { return c.pot.energy(c.cell, c.x); },
           "total energy V = sum over overlapping pair images of V2 (units of epsilon)")
      .def("gradient",
           [](const Configuration& c) {
             Vec g;
             c.pot.energy_gradient(c.cell, c.x, g);
             return as_rows(g);
           },
           "dV/dx as [N, 2]")
      .def("hessian",
           [](const Configuration& c) {
             Vec g;
             Mat H;
             c.pot.hessian(c.cell, c.x, g, H);
             return H;
           },
           "the 2N x 2N Hessian d2V/dx dx in the order (x0, y0, x1, y1, ...)")
      .def("contacts", [](const Configuration& c) { return contacts_dict(c.pot.contacts(c.cell, c.x), nullptr); },
           "every overlapping pair image: i < j, the image m a1 + n a2 of j, r, sigma_ij")
      .def("analyze",
           [](const Configuration& c, double ms_threshold) {
             JamResult jr;
             jr.success = true;
             jr.cell = c.cell;
             jr.x = c.x;
             jr.phi = c.pot.disks().phi(c.cell.L);
             jr.energy_per_particle = c.pot.energy(c.cell, c.x) / c.pot.n();
             return packing_dict(analyze(c.pot, jr, analysis_options(ms_threshold)));
           },
           py::arg("ms_threshold") = 1e-10,
           "analyse this state as a protocol's stop (docs/methods.md §2-§4): backbone, MS test, exact "
           "jamming point phi_j, contact forces, fingerprint; a dict")
      .def("jam",
           [](const Configuration& c, const std::string& protocol, bool from_start, double ms_threshold) {
             const ProtocolOptions opt = protocol_options(protocol);
             JamResult jr;
             {
               py::gil_scoped_release release;
               jr = from_start ? jam_from_start(c.pot, c.cell, c.x, opt) : jam_from(c.pot, c.cell, c.x, opt);
             }
             py::dict d = packing_dict(analyze(c.pot, jr, analysis_options(ms_threshold)));
             d["protocol_success"] = jr.success;
             return d;
           },
           py::arg("protocol") = "fast", py::arg("from_start") = true, py::arg("ms_threshold") = 1e-10,
           "run a jamming protocol ('reference', 'fast', 'fast-adaptive', 'fast-coarse', optionally "
           "':cg|fire|lm|gn') from these positions at the cell's phi and analyse the result. "
           "from_start=True: the protocol's random-start schedule (jam_from_start); False: a re-jam "
           "from a nearby state (jam_from)");

  m.def("protocol_names", &protocol_names, "names of the jamming protocols");
}
