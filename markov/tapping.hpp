#pragma once
// The phenomenological master-equation ("tapping") model of docs/methods.md §8.
//
// A large system is N̄ = `subdomains` independent subdomains j, each with m microstates
// k = 0…m−1 (k − 1 in a 1-based numbering), x_k = k/(m−1) ∈ [0, 1].
//
// Subvolumes (units of V0's unit; only ratios matter):
//     V1(j,k) = r_jk · (V0 + A·exp(−κ_v x_k)),   r_jk ~ Uniform[1 − r_width, 1 + r_width]
// drawn once per (subdomain, state). Higher k → smaller volume (denser). r is kept narrow by
// default (±0.5 %, about the volume step between neighbouring states at x = 1): a wide r
// buries the volume trend across states in noise (docs/methods.md §8).
//
// Transition probabilities from state k' to state k (k ≠ k') at forcing λ > 0:
//     W_kk'(λ) = C · b(x_kk') · r_w(j,k,k') · exp(−[x_kk'/(σ0 λ)]²),   x_kk' = x_k − x_k'
// Sign convention: x_kk' > 0 is a *compacting* move (towards smaller volume); only those
// get the bias
//     b(x) = b_min + b0 (1 − 2λ)  for x > 0,    b(x) = 1  for x < 0.
// At small λ, b > 1 favours compaction; b falls with λ, so the stationary state loosens as λ
// rises (φ falls with λ on the reversible branch). b0 ≥ 0 and b_min ≥ 0 are required, and
// b(λ_max) = b_min + b0(1 − 2λ_max) < 0 is *rejected* (InvalidParameter): a negative W is
// not a probability, and clipping it to 0 would silently change the model.
// r_w ~ Uniform[1 − rw_width, 1 + rw_width] (mean 1), one per ordered pair (k, k'); by
// default every subdomain draws its own (`shared_w = false`: subdomains are different
// local regions of the pack); `shared_w = true` gives all subdomains the r_w of subdomain 0.
//
// Normalisation C: one constant for the whole run, independent of λ. Normalising at each λ
// would rescale the time unit with λ and remove the low-λ freezing (exp(−[x/σ0λ]²) → 0)
// that makes the irreversible branch. `C = "auto"` (default) takes
//     C = 1 / max_{j,k'} Σ_{k≠k'} r_w(j,k,k') · B(x_kk'),   B(x>0) = b_min + b0, B(x<0) = 1,
// the supremum over all λ > 0 of the outgoing probability (b ≤ b_min + b0 and the Gaussian
// ≤ 1), so every column sum Σ_{k≠k'} W_kk' is < 1 at every λ. An explicit C > 0 is checked:
// a column sum above 1 at any λ of the protocol is an InvalidParameter naming where.
//
// Master equation per subdomain, discrete time t (one "tap" per step):
//     P(k; t+1) = P(k; t) + Σ_k' [W_kk' P(k'; t) − W_k'k P(k; t)]  =  Σ_k' M_kk' P(k'; t),
//     M = I + W − diag(Σ_k W_kk'),
// M is column-stochastic with non-negative entries (diagonal 1 − column sum ≥ 0), so P stays
// a probability vector exactly up to rounding. The joint distribution is the product over
// subdomains; its entropy is the sum of the subdomain entropies.
//
// Observables per step: mean total volume ⟨V⟩ = Σ_j Σ_k P_j(k) V1(j,k);
// φ = v_solid · N̄ / ⟨V⟩ (φ ∝ 1/volume; v_solid is the solid volume per subdomain, chosen so
// that φ spans roughly random-loose 0.56 … random-close 0.64 with the default volumes);
// entropy S = −Σ_j Σ_k P_j(k) ln P_j(k) in nats.
//
// Protocol: λ on a grid of `lambda_values` points from lambda_min to lambda_max; each cycle
// is an up ramp (λ_0 … λ_{n−1}) then a down ramp (λ_{n−1} … λ_0), `steps_per_lambda` steps
// at each grid value (so the turning points are held for two plateaus). Start: `init`
// = "loose" (every subdomain in k = 0, the largest volume), "dense" (k = m−1) or "uniform".
//
// Branches and metrics (from φ at the end of each plateau):
//  - branch I: the first up ramp; branch R: the last cycle (needs cycles ≥ 2).
//  - gap = mean over the λ grid of φ_R,up(λ) − φ_I(λ)  (> 0: the first ramp is looser).
//  - hysteresis_area = ∫ |φ_R,up(λ) − φ_R,down(λ)| dλ (trapezoid rule), unsigned.
//  - reversible_slope = least-squares dφ/dλ over the 2n plateau points of the last cycle.
//  - steps_to_reversible = end step of the first plateau from which on every plateau is
//    within reach_tol of the last cycle's φ at the same λ and direction.
//
// Defaults and why: see markov/README.md (they reproduce the two branches with m = 20,
// N̄ = 300 and a few hundred steps per λ value).
//
// Performance: W is dense (the Gaussian has full support; at λ_max = 0.65 even a jump
// across all 20 states has weight e^−26), so each subdomain's step is a small dense m×m
// matrix-vector product, not an Eigen sparse one (sparse matrices and UMFPACK are used for
// the chains of chain.hpp, which are genuinely sparse). Subdomains are processed in blocks
// of 8 in structure-of-arrays layout (entry [k][k'][lane]), so the product is vectorised
// across the 8 subdomains of a block with no horizontal sums, 8 rows at a time with the
// accumulators in registers; a block's M (m²·8 doubles, 25 KiB at m = 20) stays in L1 for
// all steps of a plateau. Blocks are independent; OpenMP runs
// them in parallel and per-step sums are reduced over blocks in block order, so the
// output does not depend on the thread count.
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace msfam::markov {

/// Bad model parameters: one-line message (the CLI maps it to exit code 2).
struct InvalidParameter : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

struct TapParams {
  // Model
  int m = 20;                   ///< microstates per subdomain (≥ 2)
  int subdomains = 300;         ///< N̄ (≥ 1)
  double V0 = 1.0;              ///< volume floor (> 0)
  double A = 0.25;              ///< volume amplitude (≥ 0): V(x=0)/V(x=1) = (V0+A)/(V0+A e^−κv)
  double kappa_v = 1.0;         ///< decay of the volume with x (≥ 0)
  double r_width = 0.005;       ///< r ~ U[1−r_width, 1+r_width], 0 ≤ r_width < 1
  double rw_width = 0.5;        ///< r_w ~ U[1−rw_width, 1+rw_width], 0 ≤ rw_width ≤ 1
  bool shared_w = false;        ///< all subdomains share subdomain 0's r_w
  double sigma0 = 0.3;          ///< Gaussian width per unit λ (> 0)
  double b_min = 0.9;           ///< bias at λ = 1/2 (≥ 0)
  double b0 = 0.6;              ///< bias slope: b = b_min + b0 (1 − 2λ) (≥ 0)
  double C = 0.0;               ///< normalisation; 0 = "auto" (see header comment)
  double v_solid = 0.7;         ///< φ = v_solid · N̄ / ⟨V⟩
  // Protocol
  double lambda_min = 0.05;     ///< > 0
  double lambda_max = 0.65;     ///< ≥ lambda_min
  int lambda_values = 25;       ///< grid points per ramp (≥ 2)
  int steps_per_lambda = 500;   ///< master-equation steps per grid value (≥ 1)
  int cycles = 4;               ///< up+down cycles (≥ 2)
  std::string init = "loose";   ///< "loose" | "dense" | "uniform"
  double reach_tol = 1e-3;      ///< |Δφ| tolerance for steps_to_reversible (> 0)
  std::uint64_t seed = 1;       ///< disorder seed (r and r_w)

  /// Every key with a one-line description (the CLI offers --KEY VALUE for each).
  struct Key {
    const char* name;
    const char* help;
  };
  static const std::vector<Key>& keys();

  /// All parameters as a JSON object ("C": "auto" when C = 0).
  [[nodiscard]] nlohmann::json to_json() const;
  /// Set one key from a JSON value; unknown key or wrong type → InvalidParameter.
  void set(const std::string& key, const nlohmann::json& value);
  /// Set one key from command-line text (parsed as JSON if it is valid JSON, else taken as
  /// a string), e.g. set_text("m", "20"), set_text("init", "dense").
  void set_text(const std::string& key, const std::string& text);
  /// Apply every key of a JSON object (must be an object).
  void apply(const nlohmann::json& object);
  /// Throw InvalidParameter (one line) unless the parameters define a valid model and run.
  void validate() const;

  [[nodiscard]] std::int64_t total_steps() const {
    return static_cast<std::int64_t>(cycles) * 2 * lambda_values * steps_per_lambda;
  }
  /// λ of grid point i.
  [[nodiscard]] double lambda_at(int i) const {
    return lambda_values == 1 ? lambda_min
                              : lambda_min + (lambda_max - lambda_min) * i / (lambda_values - 1);
  }
};

struct TapMetrics {
  double gap = 0;                 ///< mean_λ φ_R,up − φ_I
  double hysteresis_area = 0;     ///< ∫ |φ_R,up − φ_R,down| dλ
  double reversible_slope = 0;    ///< dφ/dλ on R (least squares)
  std::int64_t steps_to_reversible = 0;
  std::int64_t steps = 0;         ///< master-equation steps in the run
  [[nodiscard]] nlohmann::json to_json() const;
};

struct TapResult {
  // Per master-equation step t = 1 … steps (state after the step).
  std::vector<double> lambda, volume, phi, entropy;
  // Per plateau p (ramp r = p / lambda_values; even r = up, odd r = down), at its last step.
  std::vector<double> plateau_lambda, plateau_phi, plateau_volume, plateau_entropy;
  std::vector<std::int64_t> plateau_ramp, plateau_end_step;
  int ramps = 0, lambda_values = 0;
  TapMetrics metrics;
  // Checks accumulated over every step and subdomain.
  double max_step_mass_change = 0;  ///< max |Σ_k P(t+1) − Σ_k P(t)|
  double max_mass_error = 0;        ///< max |Σ_k P(t) − 1|
  double min_probability = 0;       ///< min P_j(k; t)
  double C = 0;                     ///< normalisation used
  double seconds = 0;               ///< wall time of the run
  std::vector<double> final_p;      ///< [subdomains][m]
};

/// The drawn disorder (subvolumes and r_w) plus the kinetics, for one parameter set.
class TapModel {
 public:
  /// Validates `p` (InvalidParameter) and draws r, r_w from streams (seed, subdomain).
  explicit TapModel(TapParams p);

  [[nodiscard]] const TapParams& params() const { return p_; }
  [[nodiscard]] double C() const { return C_; }
  [[nodiscard]] int m() const { return p_.m; }
  [[nodiscard]] int subdomains() const { return p_.subdomains; }

  /// V1(j, k).
  [[nodiscard]] double volume(int j, int k) const;
  /// r_w(j, k, k') (k ≠ k').
  [[nodiscard]] double rw(int j, int k, int kp) const;
  /// Bias b(x) at forcing λ (x = x_k − x_k').
  [[nodiscard]] double bias(double x, double lambda) const;
  /// W_kk'(λ) of subdomain j (0 on the diagonal), column-major m×m: w[k + m·k'].
  [[nodiscard]] std::vector<double> transition_matrix(int j, double lambda) const;
  /// M = I + W − diag(column sums) of subdomain j, same layout.
  [[nodiscard]] std::vector<double> step_matrix(int j, double lambda) const;

  /// Run the protocol. threads ≥ 1; on_plateau (if set) is called after each plateau
  /// with the number of steps done so far (from the calling thread).
  [[nodiscard]] TapResult run(int threads,
                              const std::function<void(std::int64_t)>& on_plateau = {}) const;

 private:
  static constexpr int kLanes = 8;  // subdomains per SoA block
  void check_column_sums() const;
  TapParams p_;
  double C_ = 0;
  int blocks_ = 0;
  std::vector<double> vol_;  // [block][k][lane]; 0 in padding lanes
  std::vector<double> rw_;   // [block][k][k'][lane]; 0 on the diagonal and in padding
};

/// Metrics from plateau-end φ (layout of TapResult::plateau_*); exposed for tests.
[[nodiscard]] TapMetrics tap_metrics(const TapParams& p, const std::vector<double>& plateau_phi,
                                     const std::vector<std::int64_t>& plateau_end_step);

}  // namespace msfam::markov
