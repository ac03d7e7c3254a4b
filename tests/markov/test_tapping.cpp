// Tests of the tapping model (markov/tapping.hpp) and its sweeps (markov/sweep.hpp).
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "markov/fast_log.hpp"
#include "markov/rng.hpp"
#include "markov/sweep.hpp"
#include "markov/tapping.hpp"

namespace mk = msfam::markov;

namespace {

// A small protocol that runs in milliseconds; m = 7 and 13 subdomains (not a multiple of
// the 8-lane block, so padding lanes are exercised).
mk::TapParams small_params() {
  mk::TapParams p;
  p.m = 7;
  p.subdomains = 13;
  p.lambda_values = 5;
  p.steps_per_lambda = 31;  // odd: exercises the buffer swap at the end of a plateau
  p.cycles = 2;
  p.seed = 42;
  return p;
}

// Reference implementation, written straight from docs/methods.md §8 with no blocking or SIMD:
// per subdomain, P(k; t+1) = P(k; t) + Σ_k' [W_kk' P(k') − W_k'k P(k)] with std::log.
struct Reference {
  std::vector<double> volume, entropy;
  std::vector<double> final_p;
};
Reference reference_run(const mk::TapModel& model) {
  const auto& p = model.params();
  const int m = p.m, n = p.lambda_values;
  Reference ref;
  std::vector<std::vector<double>> P(p.subdomains, std::vector<double>(m, 0.0));
  for (auto& v : P) v[0] = 1.0;  // init = loose
  for (int ramp = 0; ramp < 2 * p.cycles; ++ramp)
    for (int i = 0; i < n; ++i) {
      const double lambda = p.lambda_at(ramp % 2 == 0 ? i : n - 1 - i);
      std::vector<std::vector<double>> W(p.subdomains);
      for (int j = 0; j < p.subdomains; ++j) W[j] = model.transition_matrix(j, lambda);
      for (int s = 0; s < p.steps_per_lambda; ++s) {
        double V = 0, H = 0;
        for (int j = 0; j < p.subdomains; ++j) {
          std::vector<double> next(P[j]);
          for (int k = 0; k < m; ++k)
            for (int kp = 0; kp < m; ++kp)
              next[k] += W[j][k + m * kp] * P[j][kp] - W[j][kp + m * k] * P[j][k];
          P[j] = next;
          for (int k = 0; k < m; ++k) {
            V += P[j][k] * model.volume(j, k);
            if (P[j][k] > 0) H -= P[j][k] * std::log(P[j][k]);
          }
        }
        ref.volume.push_back(V);
        ref.entropy.push_back(H);
      }
    }
  for (const auto& v : P) ref.final_p.insert(ref.final_p.end(), v.begin(), v.end());
  return ref;
}

void expect_invalid(const mk::TapParams& p, const std::string& fragment) {
  try {
    mk::TapModel model(p);
    ADD_FAILURE() << "expected InvalidParameter containing '" << fragment << "'";
  } catch (const mk::InvalidParameter& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "message must be one line: " << msg;
  }
}

}  // namespace

TEST(FastLog, MatchesStdLogToAFewUlp) {
  std::mt19937_64 g(7);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double x = std::exp(-700.0 + 1400.0 * mk::uniform01(g));
    const double ref = std::log(x);
    worst = std::max(worst, std::abs(mk::fast_log(x) - ref) / std::max(1.0, std::abs(ref)));
  }
  for (double x : {1.0, 0.5, 2.0, std::sqrt(0.5), std::sqrt(2.0), 1e-300, 0.999999999, 1.0000001})
    worst = std::max(worst, std::abs(mk::fast_log(x) - std::log(x)) / std::max(1.0, std::abs(std::log(x))));
  EXPECT_LT(worst, 4e-16);
  EXPECT_EQ(mk::fast_log(1.0), 0.0);
}

TEST(Rng, StreamsDependOnEveryIndex) {
  EXPECT_NE(mk::stream_seed(1, {0, 5}), mk::stream_seed(1, {5, 0}));
  EXPECT_NE(mk::stream_seed(1, {0}), mk::stream_seed(2, {0}));
  EXPECT_EQ(mk::stream_seed(3, {1, 2}), mk::stream_seed(3, {1, 2}));
}

TEST(TapParams, BadParametersAreRejectedWithOneLine) {
  auto p = small_params();
  p.lambda_min = 0;
  expect_invalid(p, "lambda_min must be > 0");
  p = small_params();
  p.lambda_min = -0.1;
  expect_invalid(p, "lambda_min must be > 0");
  p = small_params();
  p.m = 1;
  expect_invalid(p, "m must be >= 2");
  p = small_params();
  p.r_width = -0.01;
  expect_invalid(p, "r_width");
  p = small_params();
  p.rw_width = -0.5;
  expect_invalid(p, "rw_width");
  p = small_params();
  p.sigma0 = -1;
  expect_invalid(p, "sigma0 must be > 0");
  p = small_params();
  p.rw_width = 1.5;  // would make r_w negative
  expect_invalid(p, "rw_width");
  p = small_params();
  p.cycles = 1;
  expect_invalid(p, "cycles");
  p = small_params();
  p.init = "packed";
  expect_invalid(p, "init");
  p = small_params();
  p.lambda_max = 0.04;  // below lambda_min
  expect_invalid(p, "lambda_max");
}

TEST(TapParams, NegativeBiasIsRejectedNotClipped) {
  auto p = small_params();
  p.b_min = 0.1;
  p.b0 = 0.6;
  p.lambda_max = 0.65;  // b = 0.1 + 0.6 (1 − 1.3) = −0.08
  expect_invalid(p, "makes W negative");
  p.lambda_max = 0.58;  // b = 0.1 + 0.6 (1 − 1.16) = 0.004 ≥ 0: allowed
  EXPECT_NO_THROW(mk::TapModel{p});
  p.b_min = 0;
  p.b0 = 1;
  p.lambda_max = 0.5;  // b = 0 exactly: compacting moves switched off, still valid
  EXPECT_NO_THROW(mk::TapModel{p});
}

TEST(TapParams, UnknownKeysAndWrongTypes) {
  mk::TapParams p;
  EXPECT_THROW(p.set("lambda", 0.3), mk::InvalidParameter);
  EXPECT_THROW(p.apply(nlohmann::json{{"m", 20}, {"colour", "red"}}), mk::InvalidParameter);
  EXPECT_THROW(p.set("m", 2.5), mk::InvalidParameter);
  EXPECT_THROW(p.set("m", "twenty"), mk::InvalidParameter);
  EXPECT_THROW(p.set("shared_w", 1), mk::InvalidParameter);
  EXPECT_THROW(p.set("C", -1), mk::InvalidParameter);
  EXPECT_THROW(p.set_text("C", "none"), mk::InvalidParameter);
  try {
    p.set("colour", 1);
  } catch (const mk::InvalidParameter& e) {
    EXPECT_NE(std::string(e.what()).find("unknown parameter 'colour'"), std::string::npos);
  }
}

TEST(TapParams, JsonRoundTripAndText) {
  mk::TapParams p;
  p.set_text("m", "12");
  p.set_text("init", "dense");
  p.set_text("shared_w", "true");
  p.set_text("C", "0.01");
  EXPECT_EQ(p.m, 12);
  EXPECT_EQ(p.init, "dense");
  EXPECT_TRUE(p.shared_w);
  EXPECT_DOUBLE_EQ(p.C, 0.01);
  mk::TapParams q;
  q.apply(p.to_json());
  EXPECT_EQ(q.to_json(), p.to_json());
  p.set_text("C", "auto");
  EXPECT_EQ(p.to_json().at("C"), "auto");
  // Every documented key is accepted by set() with its own default value.
  const auto defaults = mk::TapParams{}.to_json();
  for (const auto& k : mk::TapParams::keys()) {
    mk::TapParams r;
    EXPECT_NO_THROW(r.set(k.name, defaults.at(k.name))) << k.name;
  }
  EXPECT_EQ(defaults.size(), mk::TapParams::keys().size());
}

TEST(TapModel, AutoNormalisationBoundsEveryColumnSumAtEveryLambda) {
  mk::TapParams p;  // defaults
  p.subdomains = 40;
  const mk::TapModel model(p);
  double worst = 0;
  for (double lambda : {0.01, 0.05, 0.2, 0.5, 0.65}) {
    for (int j = 0; j < p.subdomains; ++j) {
      const auto W = model.transition_matrix(j, lambda);
      for (int kp = 0; kp < p.m; ++kp) {
        double s = 0;
        for (int k = 0; k < p.m; ++k) {
          EXPECT_GE(W[k + p.m * kp], 0.0);
          s += W[k + p.m * kp];
        }
        worst = std::max(worst, s);
      }
    }
  }
  EXPECT_LE(worst, 1.0);
  EXPECT_GT(worst, 0.05);  // C is not vanishingly small either
  // C is the same for any protocol: it does not depend on λ.
  auto q = p;
  q.lambda_min = 0.2;
  q.lambda_max = 0.3;
  EXPECT_EQ(mk::TapModel(q).C(), model.C());
}

TEST(TapModel, ExplicitCThatOverflowsAColumnIsAnError) {
  auto p = small_params();
  p.C = 5.0;
  expect_invalid(p, "column sum");
  p.C = 1e-3;
  EXPECT_NO_THROW(mk::TapModel{p});
}

TEST(TapModel, SignConventionCompactingMovesCarryTheBias) {
  auto p = small_params();
  p.rw_width = 0;  // r_w ≡ 1
  const mk::TapModel model(p);
  const int m = p.m;
  for (double lambda : {0.1, 0.4, 0.6}) {
    const auto W = model.transition_matrix(0, lambda);
    const double b = p.b_min + p.b0 * (1 - 2 * lambda);
    for (int k = 0; k + 1 < m; ++k) {
      // W[k+1, k]: k → k+1 (x > 0, compacting) over W[k, k+1]: k+1 → k (dilating).
      EXPECT_NEAR(W[(k + 1) + m * k] / W[k + m * (k + 1)], b, 1e-14);
    }
    // Gaussian in the jump size: two-state jumps are exp(−3 (h/σ0λ)²) weaker.
    const double h = 1.0 / (m - 1), w = p.sigma0 * lambda;
    EXPECT_NEAR(W[2 + m * 0] / W[1 + m * 0], std::exp(-3 * (h / w) * (h / w)), 1e-12);
  }
  // Higher k has the smaller subvolume when r ≡ 1.
  auto q = p;
  q.r_width = 0;
  const mk::TapModel flat(q);
  for (int k = 0; k + 1 < m; ++k) EXPECT_GT(flat.volume(0, k), flat.volume(0, k + 1));
}

TEST(TapModel, StepMatrixIsColumnStochasticAndNonNegative) {
  const mk::TapModel model(small_params());
  const int m = model.m();
  for (double lambda : {0.05, 0.35, 0.65})
    for (int j = 0; j < model.subdomains(); ++j) {
      const auto M = model.step_matrix(j, lambda);
      for (int kp = 0; kp < m; ++kp) {
        double s = 0;
        for (int k = 0; k < m; ++k) {
          EXPECT_GE(M[k + m * kp], 0.0);
          s += M[k + m * kp];
        }
        EXPECT_NEAR(s, 1.0, 1e-15);
      }
    }
}

TEST(TapModel, ProbabilityConservedAndNonNegativeEveryStep) {
  const mk::TapModel model(small_params());
  const auto r = model.run(1);
  EXPECT_LT(r.max_step_mass_change, 1e-12);
  EXPECT_LT(r.max_mass_error, 1e-12);
  EXPECT_GE(r.min_probability, 0.0);
  for (double v : r.final_p) EXPECT_GE(v, 0.0);
}

TEST(TapModel, MatchesStraightforwardReferenceImplementation) {
  const mk::TapModel model(small_params());
  const auto r = model.run(1);
  const auto ref = reference_run(model);
  ASSERT_EQ(r.volume.size(), ref.volume.size());
  ASSERT_EQ(static_cast<std::int64_t>(r.volume.size()), model.params().total_steps());
  double dv = 0, de = 0, dp = 0;
  for (std::size_t t = 0; t < ref.volume.size(); ++t) {
    dv = std::max(dv, std::abs(r.volume[t] - ref.volume[t]) / ref.volume[t]);
    de = std::max(de, std::abs(r.entropy[t] - ref.entropy[t]));
    EXPECT_DOUBLE_EQ(r.phi[t], model.params().v_solid * model.params().subdomains / r.volume[t]);
  }
  for (std::size_t i = 0; i < ref.final_p.size(); ++i) dp = std::max(dp, std::abs(r.final_p[i] - ref.final_p[i]));
  EXPECT_LT(dv, 1e-13);
  EXPECT_LT(de, 1e-11);
  EXPECT_LT(dp, 1e-13);
  // Plateau samples are the last step of each plateau.
  const int S = model.params().steps_per_lambda;
  for (std::size_t pl = 0; pl < r.plateau_phi.size(); ++pl) {
    EXPECT_EQ(r.plateau_end_step[pl], static_cast<std::int64_t>((pl + 1) * S));
    EXPECT_EQ(r.plateau_phi[pl], r.phi[(pl + 1) * S - 1]);
  }
}

TEST(TapModel, IdenticalForAnyThreadCount) {
  auto p = small_params();
  p.subdomains = 45;  // six blocks
  const mk::TapModel model(p);
  const auto a = model.run(1), b = model.run(2), c = model.run(3);
  EXPECT_EQ(a.volume, b.volume);
  EXPECT_EQ(a.entropy, b.entropy);
  EXPECT_EQ(a.final_p, b.final_p);
  EXPECT_EQ(a.volume, c.volume);
  EXPECT_EQ(a.metrics.gap, c.metrics.gap);
}

TEST(TapModel, SeedSelectsTheDisorderAndSubdomainsExtendTheSample) {
  auto p = small_params();
  const mk::TapModel a(p);
  p.seed = 43;
  const mk::TapModel b(p);
  EXPECT_NE(a.volume(3, 2), b.volume(3, 2));
  EXPECT_NE(a.rw(3, 2, 1), b.rw(3, 2, 1));
  auto q = small_params();
  q.subdomains = 20;
  const mk::TapModel c(q);
  EXPECT_EQ(a.volume(12, 4), c.volume(12, 4));  // subdomain 12's stream is its own
  EXPECT_EQ(a.rw(12, 4, 1), c.rw(12, 4, 1));
  auto s = small_params();
  s.shared_w = true;
  const mk::TapModel d(s);
  EXPECT_EQ(d.rw(0, 3, 1), d.rw(9, 3, 1));
  EXPECT_NE(d.volume(0, 3), d.volume(9, 3));  // subvolumes stay per subdomain
}

namespace {
std::vector<double> matmul(const std::vector<double>& A, const std::vector<double>& B, int m) {
  std::vector<double> Q(A.size(), 0.0);
  for (int i = 0; i < m; ++i)
    for (int k = 0; k < m; ++k)
      for (int j = 0; j < m; ++j) Q[i + m * j] += A[i + m * k] * B[k + m * j];
  return Q;
}
}  // namespace

TEST(TapModel, FixedLambdaRunIsAMatrixPowerAndReachesTheStationaryState) {
  // At one λ, P(T) = M^T P(0): compare with M^T by binary powering; then a much longer
  // power M^(2^40) (the stationary projector) has converged, and so has a long run.
  auto p = small_params();
  p.lambda_min = p.lambda_max = 0.6;
  p.lambda_values = 2;
  p.steps_per_lambda = 25000;  // T = 2 cycles · 2 ramps · 2 values · 25000 = 2·10^5 steps
  p.subdomains = 1;
  p.init = "uniform";
  const mk::TapModel model(p);
  const auto r = model.run(1);
  const int m = p.m;
  const auto M = model.step_matrix(0, 0.6);
  std::vector<double> MT(M.size(), 0.0), base = M;
  for (int i = 0; i < m; ++i) MT[i + m * i] = 1;
  for (std::int64_t e = p.total_steps(); e > 0; e >>= 1) {
    if (e & 1) MT = matmul(MT, base, m);
    base = matmul(base, base, m);
  }
  auto Minf = M;
  for (int it = 0; it < 40; ++it) {
    Minf = matmul(Minf, Minf, m);
    // Renormalise the columns: 40 squarings would amplify a 1e-16 column-sum error 2^40-fold.
    for (int j = 0; j < m; ++j) {
      double s = 0;
      for (int i = 0; i < m; ++i) s += Minf[i + m * j];
      for (int i = 0; i < m; ++i) Minf[i + m * j] /= s;
    }
  }
  for (int k = 0; k < m; ++k) {
    double expect = 0, stat = 0;
    for (int kp = 0; kp < m; ++kp) expect += MT[k + m * kp] / m, stat += Minf[k + m * kp] / m;
    EXPECT_NEAR(r.final_p[k], expect, 1e-11);  // 2·10^5 steps of rounding either way
    EXPECT_NEAR(r.final_p[k], stat, 1e-12);
  }
}

TEST(TapModel, EntropyIsTheSumOfSubdomainEntropies) {
  const mk::TapModel model(small_params());
  const auto r = model.run(2);
  double H = 0;
  for (double q : r.final_p)
    if (q > 0) H -= q * std::log(q);
  EXPECT_NEAR(r.entropy.back(), H, 1e-12);
  // A loose start is a point mass: zero entropy before the dynamics spreads it.
  EXPECT_LT(r.entropy.front(), r.entropy.back());
}

TEST(TapModel, ReducedDefaultsShowBothBranches) {
  // The default model with fewer subdomains: first ramp compacts irreversibly (gap > 0), the
  // last cycle is nearly reversible (loop area small against the gap area) and φ falls
  // with λ there.
  mk::TapParams p;
  p.subdomains = 48;
  const auto r = mk::TapModel(p).run(1);
  const double span = p.lambda_max - p.lambda_min;
  EXPECT_GT(r.metrics.gap, 0.005);
  EXPECT_LT(r.metrics.reversible_slope, -0.02);
  EXPECT_LT(r.metrics.hysteresis_area, 0.2 * r.metrics.gap * span);
  EXPECT_GT(r.metrics.hysteresis_area, 0.0);
  EXPECT_LT(r.plateau_phi.front(), r.plateau_phi.back());  // loose start, compact end
  // The first ramp reaches R before the second cycle starts.
  EXPECT_LT(r.metrics.steps_to_reversible, 2LL * p.lambda_values * p.steps_per_lambda);
}

TEST(TapMetrics, HandComputedValues) {
  mk::TapParams p;
  p.lambda_min = 0.1;
  p.lambda_max = 0.3;
  p.lambda_values = 3;  // λ = 0.1, 0.2, 0.3
  p.steps_per_lambda = 10;
  p.cycles = 2;
  p.reach_tol = 1e-3;
  // Ramps in time order; down ramps list λ = 0.3, 0.2, 0.1.
  const std::vector<double> phi = {
      0.50, 0.55, 0.58,  // up 0 (I)
      0.58, 0.595, 0.60, // down 0
      0.60, 0.59, 0.58,  // up 1 (R up)
      0.58, 0.60, 0.61,  // down 1 (R down): at λ = 0.2 → 0.60, at 0.1 → 0.61
  };
  std::vector<std::int64_t> end(phi.size());
  for (std::size_t i = 0; i < end.size(); ++i) end[i] = static_cast<std::int64_t>(10 * (i + 1));
  const auto mt = mk::tap_metrics(p, phi, end);
  EXPECT_NEAR(mt.gap, ((0.60 - 0.50) + (0.59 - 0.55) + (0.58 - 0.58)) / 3, 1e-15);
  // |up − down| at λ = 0.1, 0.2, 0.3: 0.01, 0.01, 0 → trapezoid 0.1·(0.01 + 0.005).
  EXPECT_NEAR(mt.hysteresis_area, 0.1 * 0.01 + 0.1 * 0.005, 1e-15);
  // Least squares over (0.1,.60) (0.2,.59) (0.3,.58) (0.1,.61) (0.2,.60) (0.3,.58).
  EXPECT_NEAR(mt.reversible_slope, -0.125, 1e-12);
  // Off R: up0 at λ=0.1 (plateau 0) and 0.2 (plateau 1); down0 at λ=0.2 (plateau 4,
  // 0.595 vs 0.60) and λ=0.1 (plateau 5, 0.60 vs 0.61). From plateau 6 on everything is on
  // R, so R is reached at the end of plateau 6: 70 steps.
  EXPECT_EQ(mt.steps_to_reversible, 70);
  EXPECT_EQ(mt.steps, 120);
}

TEST(Sweep, ParseAxis) {
  auto a = mk::parse_axis("sigma0=0.1:0.3:3");
  ASSERT_EQ(a.values.size(), 3u);
  EXPECT_DOUBLE_EQ(a.values[1].get<double>(), 0.2);
  a = mk::parse_axis("m=10:20:3");
  EXPECT_TRUE(a.values[1].is_number_integer());
  EXPECT_EQ(a.values[1].get<int>(), 15);
  a = mk::parse_axis("init=loose,dense");
  EXPECT_EQ(a.values[1], "dense");
  EXPECT_THROW((void)mk::parse_axis("colour=1,2"), mk::InvalidParameter);
  EXPECT_THROW((void)mk::parse_axis("sigma0"), mk::InvalidParameter);
  EXPECT_THROW((void)mk::parse_axis("sigma0=0.1:0.2"), mk::InvalidParameter);
  EXPECT_THROW((void)mk::parse_axis("sigma0=0.1:0.2:1"), mk::InvalidParameter);
}

TEST(Sweep, GridOrderAndValidation) {
  const auto base = small_params();
  const auto s = mk::sweep_grid(base, {mk::parse_axis("sigma0=0.2,0.3"), mk::parse_axis("b0=0.2,0.4,0.6")});
  ASSERT_EQ(s.runs(), 6u);
  EXPECT_EQ(s.grid_shape, (std::vector<std::int64_t>{2, 3}));
  EXPECT_DOUBLE_EQ(s.run_params(4).sigma0, 0.3);  // last key fastest
  EXPECT_DOUBLE_EQ(s.run_params(4).b0, 0.4);
  const auto bad = mk::sweep_grid(base, {mk::parse_axis("m=2,1")});
  try {
    (void)mk::run_sweep(bad, 1);
    ADD_FAILURE() << "expected InvalidParameter";
  } catch (const mk::InvalidParameter& e) {
    EXPECT_NE(std::string(e.what()).find("sweep run 1 (m=1)"), std::string::npos) << e.what();
  }
  const auto list = mk::sweep_list(base, nlohmann::json::parse(R"([{"sigma0":0.2},{"sigma0":0.4}])"));
  EXPECT_EQ(list.runs(), 2u);
  EXPECT_THROW((void)mk::sweep_list(base, nlohmann::json::parse(R"([{"sigma0":0.2},{"b0":0.4}])")),
               mk::InvalidParameter);
}

TEST(Sweep, IdenticalForOneAndTwoThreadsAndMatchesSingleRuns) {
  const auto base = small_params();
  auto spec = mk::sweep_grid(base, {mk::parse_axis("sigma0=0.2:0.4:3"), mk::parse_axis("steps_per_lambda=20,40")});
  const auto a = mk::run_sweep(spec, 1), b = mk::run_sweep(spec, 2);
  ASSERT_EQ(a.metrics.size(), 6u);
  for (std::size_t i = 0; i < a.metrics.size(); ++i) {
    EXPECT_EQ(a.metrics[i].gap, b.metrics[i].gap);
    EXPECT_EQ(a.metrics[i].hysteresis_area, b.metrics[i].hysteresis_area);
    EXPECT_EQ(a.metrics[i].reversible_slope, b.metrics[i].reversible_slope);
    EXPECT_EQ(a.metrics[i].steps_to_reversible, b.metrics[i].steps_to_reversible);
    EXPECT_EQ(a.plateau_phi[i], b.plateau_phi[i]);
  }
  const auto single = mk::TapModel(spec.run_params(3)).run(1);
  EXPECT_EQ(single.metrics.gap, a.metrics[3].gap);
  // Common random numbers by default; independent seeds on request.
  EXPECT_EQ(spec.run_params(0).seed, spec.run_params(5).seed);
  spec.independent_seeds = true;
  EXPECT_NE(spec.run_params(0).seed, spec.run_params(5).seed);
  const auto c = mk::run_sweep(spec, 2), d = mk::run_sweep(spec, 1);
  EXPECT_EQ(c.plateau_phi, d.plateau_phi);
}
