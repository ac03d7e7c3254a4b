#include "markov/tapping.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include <fmt/core.h>
#include <omp.h>

#include "markov/fast_log.hpp"
#include "markov/rng.hpp"

namespace msfam::markov {

// ---------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------

const std::vector<TapParams::Key>& TapParams::keys() {
  static const std::vector<Key> k = {
      {"m", "microstates per subdomain (>= 2)"},
      {"subdomains", "number of independent subdomains N-bar (>= 1)"},
      {"V0", "subvolume floor V0 (> 0)"},
      {"A", "subvolume amplitude A (>= 0)"},
      {"kappa_v", "decay kappa_v of the subvolume with x (>= 0)"},
      {"r_width", "r ~ U[1-w, 1+w], 0 <= w < 1"},
      {"rw_width", "r_w ~ U[1-w, 1+w], 0 <= w <= 1"},
      {"shared_w", "all subdomains share one r_w matrix (true/false)"},
      {"sigma0", "Gaussian width per unit lambda (> 0)"},
      {"b_min", "bias at lambda = 1/2 (>= 0)"},
      {"b0", "bias slope, b = b_min + b0 (1 - 2 lambda) (>= 0)"},
      {"C", "normalisation of W: \"auto\" or a number > 0"},
      {"v_solid", "phi = v_solid * subdomains / <V> (> 0)"},
      {"lambda_min", "smallest forcing (> 0)"},
      {"lambda_max", "largest forcing (>= lambda_min)"},
      {"lambda_values", "lambda grid points per ramp (>= 2)"},
      {"steps_per_lambda", "master-equation steps per lambda value (>= 1)"},
      {"cycles", "up+down ramp cycles (>= 2)"},
      {"init", "initial state: loose | dense | uniform"},
      {"reach_tol", "phi tolerance for steps_to_reversible (> 0)"},
      {"seed", "seed of the disorder r, r_w (>= 0)"},
  };
  return k;
}

nlohmann::json TapParams::to_json() const {
  nlohmann::json j;
  j["m"] = m;
  j["subdomains"] = subdomains;
  j["V0"] = V0;
  j["A"] = A;
  j["kappa_v"] = kappa_v;
  j["r_width"] = r_width;
  j["rw_width"] = rw_width;
  j["shared_w"] = shared_w;
  j["sigma0"] = sigma0;
  j["b_min"] = b_min;
  j["b0"] = b0;
  if (C > 0)
    j["C"] = C;
  else
    j["C"] = "auto";
  j["v_solid"] = v_solid;
  j["lambda_min"] = lambda_min;
  j["lambda_max"] = lambda_max;
  j["lambda_values"] = lambda_values;
  j["steps_per_lambda"] = steps_per_lambda;
  j["cycles"] = cycles;
  j["init"] = init;
  j["reach_tol"] = reach_tol;
  j["seed"] = seed;
  return j;
}

namespace {

double as_number(const std::string& key, const nlohmann::json& v) {
  if (!v.is_number()) throw InvalidParameter("parameter '" + key + "' must be a number, got " + v.dump());
  return v.get<double>();
}

int as_int(const std::string& key, const nlohmann::json& v) {
  double d = as_number(key, v);
  if (d != std::floor(d) || std::abs(d) > 2e9)
    throw InvalidParameter("parameter '" + key + "' must be an integer, got " + v.dump());
  return static_cast<int>(d);
}

}  // namespace

void TapParams::set(const std::string& key, const nlohmann::json& v) {
  if (key == "m") m = as_int(key, v);
  else if (key == "subdomains") subdomains = as_int(key, v);
  else if (key == "V0") V0 = as_number(key, v);
  else if (key == "A") A = as_number(key, v);
  else if (key == "kappa_v") kappa_v = as_number(key, v);
  else if (key == "r_width") r_width = as_number(key, v);
  else if (key == "rw_width") rw_width = as_number(key, v);
  else if (key == "shared_w") {
    if (!v.is_boolean()) throw InvalidParameter("parameter 'shared_w' must be true or false, got " + v.dump());
    shared_w = v.get<bool>();
  } else if (key == "sigma0") sigma0 = as_number(key, v);
  else if (key == "b_min") b_min = as_number(key, v);
  else if (key == "b0") b0 = as_number(key, v);
  else if (key == "C") {
    if (v.is_string() && v.get<std::string>() == "auto") {
      C = 0;
    } else {
      double c = v.is_number() ? v.get<double>() : -1;
      if (!(c > 0)) throw InvalidParameter("parameter 'C' must be \"auto\" or a number > 0, got " + v.dump());
      C = c;
    }
  } else if (key == "v_solid") v_solid = as_number(key, v);
  else if (key == "lambda_min") lambda_min = as_number(key, v);
  else if (key == "lambda_max") lambda_max = as_number(key, v);
  else if (key == "lambda_values") lambda_values = as_int(key, v);
  else if (key == "steps_per_lambda") steps_per_lambda = as_int(key, v);
  else if (key == "cycles") cycles = as_int(key, v);
  else if (key == "init") {
    if (!v.is_string()) throw InvalidParameter("parameter 'init' must be a string, got " + v.dump());
    init = v.get<std::string>();
  } else if (key == "reach_tol") reach_tol = as_number(key, v);
  else if (key == "seed") {
    double d = as_number(key, v);
    if (d < 0 || d != std::floor(d) || d > 9.007199254740992e15)
      throw InvalidParameter("parameter 'seed' must be an integer in [0, 2^53], got " + v.dump());
    seed = static_cast<std::uint64_t>(d);
  } else {
    std::string known;
    for (const auto& k : keys()) known += std::string(known.empty() ? "" : ", ") + k.name;
    throw InvalidParameter("unknown parameter '" + key + "' (known: " + known + ")");
  }
}

void TapParams::set_text(const std::string& key, const std::string& text) {
  nlohmann::json v = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (v.is_discarded()) v = text;  // bare word such as `dense` or `auto`
  set(key, v);
}

void TapParams::apply(const nlohmann::json& object) {
  if (!object.is_object()) throw InvalidParameter("parameters must be a JSON object, got " + object.dump());
  for (const auto& [key, value] : object.items()) set(key, value);
}

void TapParams::validate() const {
  auto fail = [](const std::string& s) { throw InvalidParameter(s); };
  auto finite = [&](const char* name, double v) {
    if (!std::isfinite(v)) fail(fmt::format("{} must be finite, got {}", name, v));
  };
  for (auto [name, v] : {std::pair{"V0", V0}, {"A", A}, {"kappa_v", kappa_v}, {"r_width", r_width},
                         {"rw_width", rw_width}, {"sigma0", sigma0}, {"b_min", b_min}, {"b0", b0},
                         {"C", C}, {"v_solid", v_solid}, {"lambda_min", lambda_min},
                         {"lambda_max", lambda_max}, {"reach_tol", reach_tol}})
    finite(name, v);
  if (m < 2) fail(fmt::format("m must be >= 2, got {}", m));
  if (subdomains < 1) fail(fmt::format("subdomains must be >= 1, got {}", subdomains));
  if (!(V0 > 0)) fail(fmt::format("V0 must be > 0, got {}", V0));
  if (A < 0) fail(fmt::format("A must be >= 0, got {}", A));
  if (kappa_v < 0) fail(fmt::format("kappa_v must be >= 0, got {}", kappa_v));
  if (r_width < 0 || r_width >= 1) fail(fmt::format("r_width must be in [0, 1), got {}", r_width));
  if (rw_width < 0 || rw_width > 1) fail(fmt::format("rw_width must be in [0, 1], got {}", rw_width));
  if (!(sigma0 > 0)) fail(fmt::format("sigma0 must be > 0, got {}", sigma0));
  if (b_min < 0) fail(fmt::format("b_min must be >= 0, got {}", b_min));
  if (b0 < 0) fail(fmt::format("b0 must be >= 0, got {}", b0));
  if (C < 0) fail(fmt::format("C must be \"auto\" or > 0, got {}", C));
  if (!(v_solid > 0)) fail(fmt::format("v_solid must be > 0, got {}", v_solid));
  if (!(lambda_min > 0)) fail(fmt::format("lambda_min must be > 0, got {}", lambda_min));
  if (lambda_max < lambda_min)
    fail(fmt::format("lambda_max must be >= lambda_min = {}, got {}", lambda_min, lambda_max));
  if (lambda_values < 2) fail(fmt::format("lambda_values must be >= 2, got {}", lambda_values));
  if (steps_per_lambda < 1) fail(fmt::format("steps_per_lambda must be >= 1, got {}", steps_per_lambda));
  if (cycles < 2) fail(fmt::format("cycles must be >= 2 (branch R is the last cycle), got {}", cycles));
  if (init != "loose" && init != "dense" && init != "uniform")
    fail("init must be loose, dense or uniform, got '" + init + "'");
  if (!(reach_tol > 0)) fail(fmt::format("reach_tol must be > 0, got {}", reach_tol));
  const double b_top = b_min + b0 * (1 - 2 * lambda_max);
  if (b_top < 0)
    fail(fmt::format("bias b(lambda_max={}) = b_min + b0(1-2 lambda) = {:.6g} < 0 makes W negative; "
                     "need lambda_max <= {:.6g} or a larger b_min",
                     lambda_max, b_top, 0.5 * (1 + b_min / b0)));
  const double m_sub = static_cast<double>(m) * m * subdomains;
  if (m_sub > 4e9) fail(fmt::format("m^2 * subdomains = {:.3g} is too large", m_sub));
  if (static_cast<double>(cycles) * 2 * lambda_values * steps_per_lambda > 2e9)
    fail("total number of steps (cycles * 2 * lambda_values * steps_per_lambda) must be <= 2e9");
}

nlohmann::json TapMetrics::to_json() const {
  return {{"gap", gap},
          {"hysteresis_area", hysteresis_area},
          {"reversible_slope", reversible_slope},
          {"steps_to_reversible", steps_to_reversible},
          {"steps", steps}};
}

// ---------------------------------------------------------------------------------------
// Model
// ---------------------------------------------------------------------------------------

namespace {
constexpr int kL = 8;  // == TapModel::kLanes
inline std::size_t vol_index(int m, int blk, int k, int lane) {
  return (static_cast<std::size_t>(blk) * m + k) * kL + lane;
}
inline std::size_t mat_index(int m, int blk, int k, int kp, int lane) {
  return ((static_cast<std::size_t>(blk) * m + k) * m + kp) * kL + lane;
}
}  // namespace

TapModel::TapModel(TapParams p) : p_(std::move(p)) {
  p_.validate();
  const int m = p_.m;
  blocks_ = (p_.subdomains + kLanes - 1) / kLanes;
  vol_.assign(static_cast<std::size_t>(blocks_) * m * kLanes, 0.0);
  rw_.assign(static_cast<std::size_t>(blocks_) * m * m * kLanes, 0.0);
  // r_w of one subdomain from stream (seed, 1, j); subvolumes from stream (seed, 0, j).
  // Draw order inside a stream is fixed (k, then k'), so the disorder of subdomain j does
  // not depend on N̄ either: a run with more subdomains extends, not reshuffles, the sample.
  std::vector<double> rw_j(static_cast<std::size_t>(m) * m);
  for (int j = 0; j < p_.subdomains; ++j) {
    const int blk = j / kLanes, lane = j % kLanes;
    auto gv = make_rng(p_.seed, {0, static_cast<std::uint64_t>(j)});
    for (int k = 0; k < m; ++k) {
      const double x = static_cast<double>(k) / (m - 1);
      const double r = 1 - p_.r_width + 2 * p_.r_width * uniform01(gv);
      vol_[vol_index(m, blk, k, lane)] = r * (p_.V0 + p_.A * std::exp(-p_.kappa_v * x));
    }
    if (j == 0 || !p_.shared_w) {
      auto gw = make_rng(p_.seed, {1, static_cast<std::uint64_t>(j)});
      for (int k = 0; k < m; ++k)
        for (int kp = 0; kp < m; ++kp)
          rw_j[static_cast<std::size_t>(k) * m + kp] =
              k == kp ? 0.0 : 1 - p_.rw_width + 2 * p_.rw_width * uniform01(gw);
    }
    for (int k = 0; k < m; ++k)
      for (int kp = 0; kp < m; ++kp)
        rw_[mat_index(m, blk, k, kp, lane)] = rw_j[static_cast<std::size_t>(k) * m + kp];
  }
  if (p_.C > 0) {
    C_ = p_.C;
  } else {
    // Supremum over λ > 0 of every column sum, with C = 1 (see header).
    double worst = 0;
    const double b_sup = p_.b_min + p_.b0;
    for (int j = 0; j < p_.subdomains; ++j)
      for (int kp = 0; kp < m; ++kp) {
        double s = 0;
        for (int k = 0; k < m; ++k)
          if (k != kp) s += rw(j, k, kp) * (k > kp ? b_sup : 1.0);
        worst = std::max(worst, s);
      }
    C_ = worst > 0 ? 1.0 / worst : 1.0;
  }
  check_column_sums();
}

double TapModel::volume(int j, int k) const { return vol_[vol_index(p_.m, j / kLanes, k, j % kLanes)]; }

double TapModel::rw(int j, int k, int kp) const {
  return rw_[mat_index(p_.m, j / kLanes, k, kp, j % kLanes)];
}

double TapModel::bias(double x, double lambda) const {
  return x > 0 ? p_.b_min + p_.b0 * (1 - 2 * lambda) : 1.0;
}

namespace {
// C · b(x_kk') · exp(−[x_kk'/(σ0 λ)]²) for all (k, k'), row-major k·m + k'; the part of W
// shared by all subdomains (W_kk' = kernel_kk' · r_w(j,k,k')).
std::vector<double> kernel(const TapParams& p, double C, double lambda) {
  const int m = p.m;
  std::vector<double> K(static_cast<std::size_t>(m) * m, 0.0);
  const double b_up = p.b_min + p.b0 * (1 - 2 * lambda);
  const double w = p.sigma0 * lambda;
  for (int k = 0; k < m; ++k)
    for (int kp = 0; kp < m; ++kp) {
      if (k == kp) continue;
      const double x = static_cast<double>(k - kp) / (m - 1);
      K[static_cast<std::size_t>(k) * m + kp] = C * (x > 0 ? b_up : 1.0) * std::exp(-(x / w) * (x / w));
    }
  return K;
}
}  // namespace

std::vector<double> TapModel::transition_matrix(int j, double lambda) const {
  const int m = p_.m;
  const auto K = kernel(p_, C_, lambda);
  std::vector<double> W(static_cast<std::size_t>(m) * m, 0.0);
  for (int k = 0; k < m; ++k)
    for (int kp = 0; kp < m; ++kp)
      if (k != kp) W[k + static_cast<std::size_t>(m) * kp] = K[static_cast<std::size_t>(k) * m + kp] * rw(j, k, kp);
  return W;
}

std::vector<double> TapModel::step_matrix(int j, double lambda) const {
  const int m = p_.m;
  auto M = transition_matrix(j, lambda);
  for (int kp = 0; kp < m; ++kp) {
    double s = 0;
    for (int k = 0; k < m; ++k) s += M[k + static_cast<std::size_t>(m) * kp];
    M[kp + static_cast<std::size_t>(m) * kp] = 1 - s;
  }
  return M;
}

void TapModel::check_column_sums() const {
  // Only an explicit C can violate the bound; check it on every λ the protocol visits.
  if (p_.C <= 0) return;
  const int m = p_.m;
  for (int i = 0; i < p_.lambda_values; ++i) {
    const double lambda = p_.lambda_at(i);
    const auto K = kernel(p_, C_, lambda);
    for (int j = 0; j < p_.subdomains; ++j)
      for (int kp = 0; kp < m; ++kp) {
        double s = 0;
        for (int k = 0; k < m; ++k)
          if (k != kp) s += K[static_cast<std::size_t>(k) * m + kp] * rw(j, k, kp);
        if (s > 1)
          throw InvalidParameter(fmt::format(
              "W column sum {:.6g} > 1 (state {} of subdomain {} at lambda = {:.6g}): C = {:.6g} is "
              "too large; use C = \"auto\" or a smaller C",
              s, kp, j, lambda, C_));
      }
  }
}

// ---------------------------------------------------------------------------------------
// The kernel: S steps of one block of kL subdomains at fixed λ.
// ---------------------------------------------------------------------------------------

namespace {

struct BlockStats {
  double max_step_mass_change = 0;
  double max_mass_error = 0;
  double min_probability = std::numeric_limits<double>::infinity();
};

// Multiversioned so the SIMD loops use AVX-512/AVX2 where the CPU has them while the
// binary still runs on any x86-64 (GCC target_clones dispatches once at load time).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define MSFAM_MARKOV_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define MSFAM_MARKOV_CLONES
#endif

// One SIMD vector = the kL lanes (subdomains) of a block. GCC vector extensions lower it
// to one zmm (AVX-512), two ymm (AVX2) or four xmm registers (SSE2) per clone, so the
// kernel is vectorised on every target without relying on the auto-vectoriser.
// The helpers below are always inlined into the clones, so the -Wpsabi note about passing
// 64-byte vectors by value (an ABI question for out-of-line calls only) does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"
typedef double v8d __attribute__((vector_size(8 * sizeof(double))));
typedef std::int64_t v8i __attribute__((vector_size(8 * sizeof(double))));
typedef std::uint64_t v8u __attribute__((vector_size(8 * sizeof(double))));
static_assert(kL == 8);

[[gnu::always_inline]] inline v8d load(const double* p) {
  v8d v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
[[gnu::always_inline]] inline void store(double* p, v8d v) { std::memcpy(p, &v, sizeof v); }

// fast_log (markov/fast_log.hpp) on 8 lanes at once; same steps and constants.
[[gnu::always_inline]] inline v8d fast_log8(v8d x) {
  const v8u kSqrtHalfBits = v8u{} + 0x3fe6a09e667f3bcdULL;
  const v8u u = (v8u)x - kSqrtHalfBits;
  const v8d e = __builtin_convertvector((v8i)u >> 52, v8d);
  const v8d f = (v8d)((u & 0x000fffffffffffffULL) + kSqrtHalfBits);
  const v8d s = (f - 1.0) / (f + 1.0);
  const v8d z = s * s;
  v8d p = v8d{} + 1.0 / 19.0;
  p = p * z + 1.0 / 17.0;
  p = p * z + 1.0 / 15.0;
  p = p * z + 1.0 / 13.0;
  p = p * z + 1.0 / 11.0;
  p = p * z + 1.0 / 9.0;
  p = p * z + 1.0 / 7.0;
  p = p * z + 1.0 / 5.0;
  p = p * z + 1.0 / 3.0;
  p = p * z + 1.0;
  return e * 0.6931471805599453094 + 2.0 * s * p;
}

// Rows k0 … k0+T−1 of Pn = M P for the kL lanes.
template <int T>
[[gnu::always_inline]] inline void mat_tile(int m, int k0, const double* __restrict M,
                                            const double* __restrict P, double* __restrict Pn) {
  v8d a[T];
#pragma GCC unroll 8
  for (int t = 0; t < T; ++t) a[t] = v8d{};
  for (int kp = 0; kp < m; ++kp) {
    const v8d p = load(P + kp * kL);
#pragma GCC unroll 8
    for (int t = 0; t < T; ++t) a[t] += load(M + (static_cast<std::size_t>(k0 + t) * m + kp) * kL) * p;
  }
#pragma GCC unroll 8
  for (int t = 0; t < T; ++t) store(Pn + (k0 + t) * kL, a[t]);
}

MSFAM_MARKOV_CLONES
void run_block(int m, int steps, const double* __restrict M, const double* __restrict vol,
               const double* __restrict valid, double* __restrict P, double* __restrict Pn,
               double* __restrict out /* [steps][2]: volume, entropy */, BlockStats& st) {
  const v8d zero{};
  v8d mass_old = zero;
  for (int k = 0; k < m; ++k) mass_old += load(P + k * kL);
  const v8d tiny = zero + 1e-300;
  for (int s = 0; s < steps; ++s) {
    // Pn = M P, one lane per subdomain, in tiles of up to 8 rows k whose accumulators stay
    // in registers while k' runs: each P(k') vector is loaded once per tile instead of once
    // per row, which halves the loads (the limiting resource: 2 × 512-bit loads per cycle
    // against 2 FMAs).
    int k0 = 0;
    for (; k0 + 8 <= m; k0 += 8) mat_tile<8>(m, k0, M, P, Pn);
    switch (m - k0) {
      case 7: mat_tile<7>(m, k0, M, P, Pn); break;
      case 6: mat_tile<6>(m, k0, M, P, Pn); break;
      case 5: mat_tile<5>(m, k0, M, P, Pn); break;
      case 4: mat_tile<4>(m, k0, M, P, Pn); break;
      case 3: mat_tile<3>(m, k0, M, P, Pn); break;
      case 2: mat_tile<2>(m, k0, M, P, Pn); break;
      case 1: mat_tile<1>(m, k0, M, P, Pn); break;
      default: break;
    }
    // The per-lane observables of the new state.
    v8d v = zero, e = zero, mass = zero, pmin = zero + 1.0;
    for (int k = 0; k < m; ++k) {
      const v8d q = load(Pn + k * kL);
      v += load(vol + k * kL) * q;
      e -= q * fast_log8(q > tiny ? q : tiny);
      mass += q;
      pmin = q < pmin ? q : pmin;
    }
    double vs = 0, es = 0;
    for (int b = 0; b < kL; ++b) {
      vs += v[b];
      es += e[b];
      if (valid[b] != 0) {
        st.max_step_mass_change = std::max(st.max_step_mass_change, std::abs(mass[b] - mass_old[b]));
        st.max_mass_error = std::max(st.max_mass_error, std::abs(mass[b] - 1));
        st.min_probability = std::min(st.min_probability, pmin[b]);
      }
    }
    mass_old = mass;
    out[2 * s] = vs;
    out[2 * s + 1] = es;
    std::swap(P, Pn);
  }
  // After an odd number of swaps the current state sits in the caller's Pn buffer (now
  // the local P); copy it back so the caller always finds it in its P.
  if (steps % 2 == 1)
    for (int i = 0; i < m * kL; ++i) Pn[i] = P[i];
}

}  // namespace

TapResult TapModel::run(int threads, const std::function<void(std::int64_t)>& on_plateau) const {
  const auto t0 = std::chrono::steady_clock::now();
  const int m = p_.m, n = p_.lambda_values, S = p_.steps_per_lambda;
  const int ramps = 2 * p_.cycles, plateaus = ramps * n;
  const std::size_t blk_m = static_cast<std::size_t>(m) * kLanes;
  const std::size_t blk_mm = static_cast<std::size_t>(m) * m * kLanes;

  // Initial distributions.
  std::vector<double> P(static_cast<std::size_t>(blocks_) * blk_m, 0.0);
  std::vector<double> valid(static_cast<std::size_t>(blocks_) * kLanes, 0.0);
  for (int j = 0; j < p_.subdomains; ++j) {
    const int blk = j / kLanes, lane = j % kLanes;
    valid[static_cast<std::size_t>(blk) * kLanes + lane] = 1;
    for (int k = 0; k < m; ++k) {
      double v = 0;
      if (p_.init == "loose") v = k == 0 ? 1 : 0;
      else if (p_.init == "dense") v = k == m - 1 ? 1 : 0;
      else v = 1.0 / m;
      P[vol_index(m, blk, k, lane)] = v;
    }
  }

  TapResult res;
  res.ramps = ramps;
  res.lambda_values = n;
  res.C = C_;
  const std::int64_t T = p_.total_steps();
  res.lambda.reserve(T);
  res.volume.reserve(T);
  res.phi.reserve(T);
  res.entropy.reserve(T);
  std::vector<double> partial;
  std::vector<BlockStats> stats(blocks_);
  const double phi_num = p_.v_solid * p_.subdomains;
  std::int64_t done = 0;

  // Plateaus are processed in chunks of up to 2^16 steps: inside a chunk every block runs
  // all its plateaus without synchronisation (one fork/join per chunk rather than per
  // plateau, which matters when the cores are shared and a barrier can cost a time slice);
  // blocks are handed out dynamically, which changes only who computes a block, not what.
  auto plateau_lambda = [&](int pl) {
    const int ramp = pl / n, i = pl % n;
    return p_.lambda_at(ramp % 2 == 0 ? i : n - 1 - i);
  };
  const int chunk = std::max(1, 65536 / S);
  partial.assign(static_cast<std::size_t>(blocks_) * chunk * S * 2, 0.0);
  for (int pl0 = 0; pl0 < plateaus; pl0 += chunk) {
    const int pl1 = std::min(plateaus, pl0 + chunk);
    const std::size_t chunk_steps = static_cast<std::size_t>(pl1 - pl0) * S;
    std::vector<std::vector<double>> K(pl1 - pl0);
    for (int pl = pl0; pl < pl1; ++pl) K[pl - pl0] = kernel(p_, C_, plateau_lambda(pl));
#pragma omp parallel num_threads(threads)
    {
      std::vector<double> M(blk_mm), Pn(blk_m);
#pragma omp for schedule(dynamic, 1)
      for (int blk = 0; blk < blocks_; ++blk) {
        const double* rwb = rw_.data() + blk * blk_mm;
        for (int pl = pl0; pl < pl1; ++pl) {
          // M = I + W − diag(column sums); padding lanes have r_w = 0, so M = I there.
          const auto& Kp = K[pl - pl0];
          for (int k = 0; k < m; ++k)
            for (int kp = 0; kp < m; ++kp) {
              const double kv = Kp[static_cast<std::size_t>(k) * m + kp];
              for (int b = 0; b < kLanes; ++b) {
                const std::size_t idx = (static_cast<std::size_t>(k) * m + kp) * kLanes + b;
                M[idx] = kv * rwb[idx];
              }
            }
          for (int kp = 0; kp < m; ++kp)
            for (int b = 0; b < kLanes; ++b) {
              double s = 0;
              for (int k = 0; k < m; ++k) s += M[(static_cast<std::size_t>(k) * m + kp) * kLanes + b];
              M[(static_cast<std::size_t>(kp) * m + kp) * kLanes + b] = 1 - s;
            }
          run_block(m, S, M.data(), vol_.data() + blk * blk_m, valid.data() + blk * kLanes,
                    P.data() + blk * blk_m, Pn.data(),
                    partial.data() + (blk * chunk_steps + static_cast<std::size_t>(pl - pl0) * S) * 2,
                    stats[blk]);
        }
      }
    }
    // Fixed-order reduction over blocks: independent of the thread count.
    for (int pl = pl0; pl < pl1; ++pl) {
      const double lambda = plateau_lambda(pl);
      for (int s = 0; s < S; ++s) {
        const std::size_t t = static_cast<std::size_t>(pl - pl0) * S + s;
        double V = 0, H = 0;
        for (int blk = 0; blk < blocks_; ++blk) {
          V += partial[(blk * chunk_steps + t) * 2];
          H += partial[(blk * chunk_steps + t) * 2 + 1];
        }
        res.lambda.push_back(lambda);
        res.volume.push_back(V);
        res.phi.push_back(phi_num / V);
        res.entropy.push_back(H);
      }
      done += S;
      res.plateau_lambda.push_back(lambda);
      res.plateau_phi.push_back(res.phi.back());
      res.plateau_volume.push_back(res.volume.back());
      res.plateau_entropy.push_back(res.entropy.back());
      res.plateau_ramp.push_back(pl / n);
      res.plateau_end_step.push_back(done);
      if (on_plateau) on_plateau(done);
    }
  }

  res.min_probability = std::numeric_limits<double>::infinity();
  for (const auto& st : stats) {
    res.max_step_mass_change = std::max(res.max_step_mass_change, st.max_step_mass_change);
    res.max_mass_error = std::max(res.max_mass_error, st.max_mass_error);
    res.min_probability = std::min(res.min_probability, st.min_probability);
  }
  res.final_p.resize(static_cast<std::size_t>(p_.subdomains) * m);
  for (int j = 0; j < p_.subdomains; ++j)
    for (int k = 0; k < m; ++k)
      res.final_p[static_cast<std::size_t>(j) * m + k] = P[vol_index(m, j / kLanes, k, j % kLanes)];
  res.metrics = tap_metrics(p_, res.plateau_phi, res.plateau_end_step);
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

// ---------------------------------------------------------------------------------------
// Metrics
// ---------------------------------------------------------------------------------------

TapMetrics tap_metrics(const TapParams& p, const std::vector<double>& phi,
                       const std::vector<std::int64_t>& end_step) {
  const int n = p.lambda_values, ramps = 2 * p.cycles;
  if (static_cast<int>(phi.size()) != ramps * n || end_step.size() != phi.size())
    throw std::invalid_argument("tap_metrics: plateau arrays do not match the protocol");
  // φ on ramp r at grid index gi (down ramps are stored in time order, λ descending).
  auto at = [&](int r, int gi) { return phi[static_cast<std::size_t>(r) * n + (r % 2 == 0 ? gi : n - 1 - gi)]; };
  const int up_last = ramps - 2, down_last = ramps - 1;
  TapMetrics mt;
  mt.steps = end_step.empty() ? 0 : end_step.back();
  double gap = 0;
  for (int gi = 0; gi < n; ++gi) gap += at(up_last, gi) - at(0, gi);
  mt.gap = gap / n;
  double area = 0;
  for (int gi = 0; gi + 1 < n; ++gi) {
    const double d0 = std::abs(at(up_last, gi) - at(down_last, gi));
    const double d1 = std::abs(at(up_last, gi + 1) - at(down_last, gi + 1));
    area += 0.5 * (d0 + d1) * (p.lambda_at(gi + 1) - p.lambda_at(gi));
  }
  mt.hysteresis_area = area;
  // Least-squares slope over the 2n points of the last cycle.
  double sl = 0, sp = 0, sll = 0, slp = 0;
  for (int r : {up_last, down_last})
    for (int gi = 0; gi < n; ++gi) {
      const double l = p.lambda_at(gi), f = at(r, gi);
      sl += l, sp += f, sll += l * l, slp += l * f;
    }
  const double N = 2.0 * n;
  const double den = N * sll - sl * sl;
  mt.reversible_slope = den > 0 ? (N * slp - sl * sp) / den : 0;
  // Last plateau (in time) that is off the reversible branch; reached at the next one.
  int last_off = -1;
  for (int r = 0; r < ramps; ++r)
    for (int gi = 0; gi < n; ++gi) {
      const int ref = r % 2 == 0 ? up_last : down_last;
      if (std::abs(at(r, gi) - at(ref, gi)) > p.reach_tol) {
        const int pl = r * n + (r % 2 == 0 ? gi : n - 1 - gi);
        last_off = std::max(last_off, pl);
      }
    }
  mt.steps_to_reversible = end_step[static_cast<std::size_t>(last_off + 1)];
  return mt;
}

}  // namespace msfam::markov
