#include "io/schema_checks.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "io/cli.hpp"

namespace msfam::io {

namespace {
constexpr std::int64_t kMaxIndex = std::numeric_limits<std::int64_t>::max();

/// Strains: finite with |γ| <= cli::kMaxAbsStrain (beyond, the cell's image arithmetic
/// fails and a continued shear run never ends: found by tests/fuzz).
void expect_strains(const H5Reader& in, const char* dataset) {
  in.expect_open_interval(dataset, in.read_double(dataset).data, -cli::kMaxAbsStrain, cli::kMaxAbsStrain);
}
/// Box lengths: finite, > 0 and at most cli::kMaxBoxLength.
void expect_box_lengths(const H5Reader& in, const char* dataset) {
  in.expect_open_interval(dataset, in.read_double(dataset).data, 0, cli::kMaxBoxLength);
}

/// 1-D datasets that must all have `rows` entries.
void same_length(const H5Reader& in, std::initializer_list<const char*> ints, std::initializer_list<const char*> doubles,
                 std::size_t rows) {
  for (const char* d : ints) in.expect_dims(d, in.read_int(d), {static_cast<hsize_t>(rows)});
  for (const char* d : doubles) in.expect_dims(d, in.read_double(d), {static_cast<hsize_t>(rows)});
}
}  // namespace

std::size_t validate_trajectory_file(const H5Reader& in, std::int64_t n) {
  const auto start = in.read_int("/trajectories/start");
  if (start.dims.size() != 1) in.reject("/trajectories/start", "must be one-dimensional");
  const std::size_t T = start.size();
  const auto Td = static_cast<hsize_t>(T), Nd = static_cast<hsize_t>(n);
  same_length(in, {"/trajectories/total_steps"}, {"/trajectories/gamma_start", "/trajectories/gamma_end"}, T);
  in.expect_index("/trajectories/total_steps", in.read_int("/trajectories/total_steps").data, 0, kMaxIndex);
  expect_strains(in, "/trajectories/gamma_start");
  expect_strains(in, "/trajectories/gamma_end");

  const auto s_tr = in.read_int("/steps/trajectory");
  const std::size_t S = s_tr.size();
  same_length(in, {"/steps/step", "/steps/ms", "/steps/recoveries", "/steps/rejam", "/steps/backbone_size",
                   "/steps/n_contacts", "/steps/network_key"},
              {"/steps/gamma", "/steps/phi_j", "/steps/phi_protocol", "/steps/max_nonaffine"}, S);
  in.expect_dims("/steps/trajectory", s_tr, {static_cast<hsize_t>(S)});
  in.expect_index("/steps/trajectory", s_tr.data, 0, static_cast<std::int64_t>(T));
  in.expect_index("/steps/step", in.read_int("/steps/step").data, 0, kMaxIndex);
  in.expect_index("/steps/rejam", in.read_int("/steps/rejam").data, 0, 4);
  in.expect_index("/steps/backbone_size", in.read_int("/steps/backbone_size").data, 0, n + 1);
  expect_strains(in, "/steps/gamma");

  const auto e_tr = in.read_int("/events/trajectory");
  const std::size_t E = e_tr.size();
  same_length(in, {"/events/step", "/events/type", "/events/phi_violation", "/events/probes", "/events/refined",
                   "/events/ms_before", "/events/ms_after"},
              {"/events/gamma_lo", "/events/gamma_hi", "/events/phi_before", "/events/phi_after", "/events/displacement"},
              E);
  if (in.exists("/events/phi_old_branch")) same_length(in, {}, {"/events/phi_old_branch"}, E);
  in.expect_dims("/events/trajectory", e_tr, {static_cast<hsize_t>(E)});
  in.expect_index("/events/trajectory", e_tr.data, 0, static_cast<std::int64_t>(T));
  in.expect_index("/events/step", in.read_int("/events/step").data, 0, kMaxIndex);
  in.expect_index("/events/type", in.read_int("/events/type").data, 0, 3);
  in.expect_index("/events/ms_before", in.read_int("/events/ms_before").data, 0, 2);
  in.expect_index("/events/ms_after", in.read_int("/events/ms_after").data, 0, 2);
  const auto lo = in.read_double("/events/gamma_lo"), hi = in.read_double("/events/gamma_hi");
  expect_strains(in, "/events/gamma_lo");
  expect_strains(in, "/events/gamma_hi");
  for (std::size_t e = 0; e < E; ++e)
    if (!(lo.data[e] <= hi.data[e]))
      in.reject("/events/gamma_lo", "event " + std::to_string(e) + ": gamma_lo > gamma_hi");
  {
    // φ_J on both sides of an MS event is a jamming density (NaN only where not MS).
    const auto msb = in.read_int("/events/ms_before"), msa = in.read_int("/events/ms_after");
    const auto pb = in.read_double("/events/phi_before"), pa = in.read_double("/events/phi_after");
    for (std::size_t e = 0; e < E; ++e) {
      if (msb.data[e] && !(pb.data[e] > 0 && pb.data[e] < 1))
        in.reject("/events/phi_before", "event " + std::to_string(e) + ": " + std::to_string(pb.data[e]) + " is not in (0, 1)");
      if (msa.data[e] && !(pa.data[e] > 0 && pa.data[e] < 1))
        in.reject("/events/phi_after", "event " + std::to_string(e) + ": " + std::to_string(pa.data[e]) + " is not in (0, 1)");
    }
  }
  const auto c_ev = in.read_int("/events/contacts/event");
  const std::size_t C = c_ev.size();
  same_length(in, {"/events/contacts/change", "/events/contacts/i", "/events/contacts/j", "/events/contacts/m",
                   "/events/contacts/n"},
              {}, C);
  in.expect_dims("/events/contacts/event", c_ev, {static_cast<hsize_t>(C)});
  in.expect_index("/events/contacts/event", c_ev.data, 0, static_cast<std::int64_t>(E));
  in.expect_index("/events/contacts/i", in.read_int("/events/contacts/i").data, 0, n);
  in.expect_index("/events/contacts/j", in.read_int("/events/contacts/j").data, 0, n);
  for (const std::int64_t c : in.read_int("/events/contacts/change").data)
    if (c != -1 && c != 1) in.reject("/events/contacts/change", "value " + std::to_string(c) + " is not -1 or +1");

  const auto f_tr = in.read_int("/frames/trajectory");
  const std::size_t F = f_tr.size();
  same_length(in, {"/frames/step"}, {"/frames/gamma", "/frames/box_length"}, F);
  in.expect_dims("/frames/trajectory", f_tr, {static_cast<hsize_t>(F)});
  in.expect_index("/frames/trajectory", f_tr.data, 0, static_cast<std::int64_t>(T));
  const auto f_x = in.read_double("/frames/positions");
  in.expect_dims("/frames/positions", f_x, {static_cast<hsize_t>(F), Nd, 2});
  in.expect_finite("/frames/positions", f_x.data);
  expect_box_lengths(in, "/frames/box_length");
  expect_strains(in, "/frames/gamma");

  const auto x = in.read_double("/state/positions");
  in.expect_dims("/state/positions", x, {Td, Nd, 2});
  in.expect_dims("/state/wrap", in.read_int("/state/wrap"), {Td, Nd, 2});
  same_length(in, {"/state/step"}, {"/state/box_length", "/state/gamma"}, T);
  expect_box_lengths(in, "/state/box_length");
  expect_strains(in, "/state/gamma");
  {
    // The state a resumed run continues from: coordinates within a few cell lengths.
    const auto L = in.read_double("/state/box_length").data, g = in.read_double("/state/gamma").data;
    for (std::size_t t = 0; t < T; ++t)
      for (std::size_t i = 0; i < 2 * static_cast<std::size_t>(n); ++i)
        if (!(std::abs(x.data[t * 2 * static_cast<std::size_t>(n) + i]) <= (3 + std::abs(g[t])) * L[t]))
          in.reject("/state/positions", "trajectory " + std::to_string(t) + ": a coordinate is not finite or far outside the cell");
  }
  {
    const auto w = in.read_int("/state/wrap").data;
    in.expect_index("/state/wrap", w, -(std::int64_t{1} << 40), std::int64_t{1} << 40);
  }
  in.expect_index("/state/step", in.read_int("/state/step").data, 0, kMaxIndex);
  return T;
}

std::size_t validate_families_file(const H5Reader& in) {
  const auto begin = in.read_double("/families/gamma_begin");
  if (begin.dims.size() != 1) in.reject("/families/gamma_begin", "must be one-dimensional");
  const std::size_t F = begin.size();
  same_length(in, {"/families/key_hash"}, {"/families/gamma_end", "/families/mean_phi_j"}, F);
  const auto end = in.read_double("/families/gamma_end");
  expect_strains(in, "/families/gamma_begin");
  expect_strains(in, "/families/gamma_end");
  for (std::size_t f = 0; f < F; ++f)
    if (!(begin.data[f] <= end.data[f]))
      in.reject("/families/gamma_begin", "family " + std::to_string(f) + ": gamma_begin > gamma_end");
  in.expect_open_interval("/families/mean_phi_j", in.read_double("/families/mean_phi_j").data, 0, 1);
  const auto g = in.read_double("/families/samples/gamma");
  const std::size_t S = g.size();
  same_length(in, {}, {"/families/samples/gamma", "/families/samples/phi_j", "/families/samples/dphi_dgamma"}, S);
  const auto offset = in.read_int("/families/sample_offset");
  in.expect_dims("/families/sample_offset", offset, {static_cast<hsize_t>(F + 1)});
  in.expect_offsets("/families/sample_offset", offset.data, F, S);
  expect_strains(in, "/families/samples/gamma");
  in.expect_open_interval("/families/samples/phi_j", in.read_double("/families/samples/phi_j").data, 0, 1);
  in.expect_finite("/families/samples/dphi_dgamma", in.read_double("/families/samples/dphi_dgamma").data);
  for (std::size_t f = 0; f < F; ++f)
    for (auto i = offset.data[f] + 1; i < offset.data[f + 1]; ++i)
      if (!(g.data[static_cast<std::size_t>(i)] >= g.data[static_cast<std::size_t>(i - 1)]))
        in.reject("/families/samples/gamma", "family " + std::to_string(f) + ": strains decrease at sample " + std::to_string(i));
  const double lo = in.attr_finite("/", "stat_gamma_min"), hi = in.attr_finite("/", "stat_gamma_max");
  if (!(lo <= hi)) in.reject("attribute stat_gamma_min", "exceeds stat_gamma_max");
  return F;
}

}  // namespace msfam::io
