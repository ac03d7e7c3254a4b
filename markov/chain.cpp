#include "markov/chain.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <Eigen/UmfPackSupport>
#include <umfpack.h>
#include <fmt/core.h>

#include "markov/rng.hpp"

namespace msfam::markov {

namespace {
using Triplet = Eigen::Triplet<double, int>;
using SparseCM = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Eigen::VectorXd start_distribution(const Chain& c, const Eigen::VectorXd& p0) {
  const auto K = static_cast<Eigen::Index>(c.states);
  if (p0.size() == 0) return Eigen::VectorXd::Constant(K, 1.0 / static_cast<double>(K));
  if (p0.size() != K) throw std::invalid_argument("start distribution has the wrong length");
  if ((p0.array() < 0).any() || std::abs(p0.sum() - 1) > 1e-12)
    throw std::invalid_argument("start distribution must be non-negative and sum to 1");
  return p0;
}

double residual_l1(const Chain& c, const Eigen::VectorXd& pi) {
  return (chain_step(c, pi) - pi).lpNorm<1>();
}
}  // namespace

Chain chain_from_matrix(SparseRM P) {
  if (P.rows() != P.cols()) throw std::invalid_argument("transition matrix must be square");
  P.makeCompressed();
  Chain c;
  c.states = P.rows();
  c.observed.assign(static_cast<std::size_t>(c.states), 1);
  for (Eigen::Index i = 0; i < P.outerSize(); ++i) {
    double s = 0;
    for (SparseRM::InnerIterator it(P, i); it; ++it) {
      if (it.value() < 0) throw std::invalid_argument("transition matrix has a negative entry");
      s += it.value();
    }
    if (std::abs(s - 1) > 1e-12)
      throw std::invalid_argument(fmt::format("row {} of the transition matrix sums to {}, not 1", i, s));
  }
  c.Pt = SparseRM(P.transpose());
  c.Pt.makeCompressed();
  c.P = std::move(P);
  return c;
}

Chain chain_from_counts(std::int64_t states, const std::vector<std::int64_t>& from,
                        const std::vector<std::int64_t>& to, const std::vector<std::int64_t>& count) {
  if (from.size() != to.size() || from.size() != count.size())
    throw std::invalid_argument("transitions: from, to and count must have the same length");
  std::int64_t K = states;
  if (K <= 0) {
    K = 0;
    for (std::size_t e = 0; e < from.size(); ++e) K = std::max({K, from[e] + 1, to[e] + 1});
  }
  if (K <= 0) throw std::invalid_argument("transitions: no states");
  if (K > std::numeric_limits<int>::max()) throw std::invalid_argument("transitions: too many states");
  std::vector<double> out(static_cast<std::size_t>(K), 0.0);
  std::int64_t total = 0;
  for (std::size_t e = 0; e < from.size(); ++e) {
    if (from[e] < 0 || from[e] >= K || to[e] < 0 || to[e] >= K)
      throw std::invalid_argument(fmt::format("transition {}: state index ({} -> {}) outside [0, {})", e,
                                              from[e], to[e], K));
    if (count[e] < 0) throw std::invalid_argument(fmt::format("transition {}: negative count {}", e, count[e]));
    out[static_cast<std::size_t>(from[e])] += static_cast<double>(count[e]);
    total += count[e];
  }
  std::vector<Triplet> trip;
  trip.reserve(from.size() + static_cast<std::size_t>(K));
  for (std::size_t e = 0; e < from.size(); ++e)
    if (count[e] > 0)
      trip.emplace_back(static_cast<int>(from[e]), static_cast<int>(to[e]),
                        static_cast<double>(count[e]) / out[static_cast<std::size_t>(from[e])]);
  std::vector<std::uint8_t> observed(static_cast<std::size_t>(K), 1);
  for (std::int64_t i = 0; i < K; ++i)
    if (out[static_cast<std::size_t>(i)] == 0) {
      observed[static_cast<std::size_t>(i)] = 0;
      trip.emplace_back(static_cast<int>(i), static_cast<int>(i), 1.0);
    }
  SparseRM P(K, K);
  P.setFromTriplets(trip.begin(), trip.end());  // duplicates (repeated pairs) are summed
  Chain c = chain_from_matrix(std::move(P));
  c.observed = std::move(observed);
  c.observations = total;
  return c;
}

void chain_step(const Chain& c, const Eigen::VectorXd& p, Eigen::VectorXd& q, int threads) {
  // q_i = Σ_j Pᵀ_ij p_j, one row per i: written out rather than Eigen's product so that the
  // thread count is explicit (Eigen's internal OpenMP product spins badly when the cores
  // are shared) and small chains stay serial (a fork/join costs more than 10^5 products).
  const int K = static_cast<int>(c.states);
  q.resize(K);
  const auto* outer = c.Pt.outerIndexPtr();
  const auto* inner = c.Pt.innerIndexPtr();
  const auto* val = c.Pt.valuePtr();
  const double* pp = p.data();
  double* qq = q.data();
  const bool parallel = threads > 1 && c.Pt.nonZeros() >= 200000;
#pragma omp parallel for schedule(static) num_threads(threads) if (parallel)
  for (int i = 0; i < K; ++i) {
    double s = 0;
    for (int e = outer[i]; e < outer[i + 1]; ++e) s += val[e] * pp[inner[e]];
    qq[i] = s;
  }
}

Eigen::VectorXd chain_step(const Chain& c, const Eigen::VectorXd& p) {
  Eigen::VectorXd q;
  chain_step(c, p, q, 1);
  return q;
}

ChainClasses chain_classes(const Chain& c) {
  // Iterative Tarjan over the graph i → j for P_ij > 0.
  const int K = static_cast<int>(c.states);
  const auto* outer = c.P.outerIndexPtr();
  const auto* inner = c.P.innerIndexPtr();
  const auto* val = c.P.valuePtr();
  ChainClasses cl;
  cl.component.assign(K, -1);
  std::vector<int> index(K, -1), low(K, 0), stack, edge_pos(K, 0);
  std::vector<char> on_stack(K, 0);
  std::vector<int> call;  // DFS call stack of vertices
  int next_index = 0, ncomp = 0;
  for (int root = 0; root < K; ++root) {
    if (index[root] >= 0) continue;
    call.push_back(root);
    index[root] = low[root] = next_index++;
    edge_pos[root] = outer[root];
    stack.push_back(root);
    on_stack[root] = 1;
    while (!call.empty()) {
      const int v = call.back();
      bool descended = false;
      while (edge_pos[v] < outer[v + 1]) {
        const int e = edge_pos[v]++;
        if (val[e] <= 0) continue;
        const int w = inner[e];
        if (index[w] < 0) {
          index[w] = low[w] = next_index++;
          edge_pos[w] = outer[w];
          stack.push_back(w);
          on_stack[w] = 1;
          call.push_back(w);
          descended = true;
          break;
        }
        if (on_stack[w]) low[v] = std::min(low[v], index[w]);
      }
      if (descended) continue;
      if (low[v] == index[v]) {
        int w;
        do {
          w = stack.back();
          stack.pop_back();
          on_stack[w] = 0;
          cl.component[w] = ncomp;
        } while (w != v);
        ++ncomp;
      }
      call.pop_back();
      if (!call.empty()) low[call.back()] = std::min(low[call.back()], low[v]);
    }
  }
  // Closed = no edge leaves the component.
  std::vector<char> leaks(ncomp, 0);
  for (int i = 0; i < K; ++i)
    for (int e = outer[i]; e < outer[i + 1]; ++e)
      if (val[e] > 0 && cl.component[inner[e]] != cl.component[i]) leaks[cl.component[i]] = 1;
  std::vector<int> closed_of_comp(ncomp, -1);
  for (int comp = 0; comp < ncomp; ++comp)
    if (!leaks[comp]) closed_of_comp[comp] = cl.closed_classes++;
  cl.closed_id.resize(K);
  for (int i = 0; i < K; ++i) {
    cl.closed_id[i] = closed_of_comp[cl.component[i]];
    if (cl.closed_id[i] < 0) ++cl.transient;
  }
  return cl;
}

namespace {
// UMFPACK's own estimate of the numeric factorisation size (bytes) after its symbolic
// analysis (column ordering by COLAMD/AMD), called directly because Eigen's wrapper keeps
// the Info array private.
double lu_bytes_estimate(const SparseCM& A) {
  void* symbolic = nullptr;
  double info[UMFPACK_INFO];
  const int status = umfpack_di_symbolic(static_cast<int>(A.rows()), static_cast<int>(A.cols()),
                                         A.outerIndexPtr(), A.innerIndexPtr(), A.valuePtr(),
                                         &symbolic, nullptr, info);
  if (symbolic) umfpack_di_free_symbolic(&symbolic);
  if (status != UMFPACK_OK) return 0;  // let the real factorisation report the problem
  return info[UMFPACK_NUMERIC_SIZE_ESTIMATE] * info[UMFPACK_SIZE_OF_UNIT];
}

Eigen::VectorXd umfpack_solve(const SparseCM& A, const Eigen::VectorXd& rhs, double max_lu_bytes,
                              const std::string& what) {
  const double est = lu_bytes_estimate(A);
  if (est > max_lu_bytes)
    throw DirectSolveTooLarge(fmt::format("direct solve of {} ({} states) skipped: UMFPACK estimates "
                                          "{:.3g} GB of LU factors (limit {:.3g} GB)",
                                          what, A.rows(), est / 1e9, max_lu_bytes / 1e9));
  Eigen::UmfPackLU<SparseCM> lu;
  lu.compute(A);
  if (lu.info() != Eigen::Success) throw std::runtime_error("UMFPACK failed to factorise " + what);
  Eigen::VectorXd x = lu.solve(rhs);
  return x;
}
}  // namespace

StationaryResult stationary_direct(const Chain& c, const Eigen::VectorXd& p0_in, double max_lu_bytes) {
  const auto t0 = std::chrono::steady_clock::now();
  const int K = static_cast<int>(c.states);
  const Eigen::VectorXd p0 = start_distribution(c, p0_in);
  const ChainClasses cl = chain_classes(c);
  // Local numbering inside each closed class and of the transient states.
  std::vector<std::vector<int>> members(cl.closed_classes);
  std::vector<int> local(K, -1), transient_list;
  for (int i = 0; i < K; ++i) {
    if (cl.closed_id[i] >= 0) {
      local[i] = static_cast<int>(members[cl.closed_id[i]].size());
      members[cl.closed_id[i]].push_back(i);
    } else {
      local[i] = static_cast<int>(transient_list.size());
      transient_list.push_back(i);
    }
  }
  const auto* outer = c.P.outerIndexPtr();
  const auto* inner = c.P.innerIndexPtr();
  const auto* val = c.P.valuePtr();

  // Absorption weights a_c.
  std::vector<double> a(cl.closed_classes, 0.0);
  for (int i = 0; i < K; ++i)
    if (cl.closed_id[i] >= 0) a[cl.closed_id[i]] += p0[i];
  const int nT = static_cast<int>(transient_list.size());
  double p0_transient = 0;
  for (int t : transient_list) p0_transient += p0[t];
  if (nT > 0 && p0_transient > 0) {
    // (I − Q)^T z = p0|_T: matrix entries (t2, t1) = δ − Q(t1, t2).
    std::vector<Triplet> trip;
    for (int t1 = 0; t1 < nT; ++t1) {
      const int i = transient_list[t1];
      trip.emplace_back(t1, t1, 1.0);
      for (int e = outer[i]; e < outer[i + 1]; ++e)
        if (cl.closed_id[inner[e]] < 0) trip.emplace_back(local[inner[e]], t1, -val[e]);
    }
    SparseCM A(nT, nT);
    A.setFromTriplets(trip.begin(), trip.end());
    A.makeCompressed();
    Eigen::VectorXd rhs(nT);
    for (int t = 0; t < nT; ++t) rhs[t] = p0[transient_list[t]];
    const Eigen::VectorXd z = umfpack_solve(A, rhs, max_lu_bytes, "the transient block I - Q");
    for (int t = 0; t < nT; ++t) {
      const int i = transient_list[t];
      for (int e = outer[i]; e < outer[i + 1]; ++e)
        if (cl.closed_id[inner[e]] >= 0) a[cl.closed_id[inner[e]]] += z[t] * val[e];
    }
  }

  StationaryResult r;
  r.method = "umfpack";
  r.closed_classes = cl.closed_classes;
  r.transient = cl.transient;
  r.pi = Eigen::VectorXd::Zero(K);
  for (int cc = 0; cc < cl.closed_classes; ++cc) {
    const auto& mem = members[cc];
    const int n = static_cast<int>(mem.size());
    if (a[cc] == 0) continue;
    if (n == 1) {
      r.pi[mem[0]] = a[cc];
      continue;
    }
    // (P_c^T − I) x = 0 with the equation of one state r replaced by the normalisation
    // x_r = 1; x is rescaled to Σ x = 1 afterwards. (Replacing it by Σ x = 1 instead puts a
    // dense row of ones into the matrix, which UMFPACK's orderings cannot keep sparse: 25×
    // slower at 4000 states of a banded chain.) r is the state with the largest inflow
    // Σ_i P_ir, a cheap guess at a state with a large stationary weight, so that the pinned
    // value is far from underflow. Entry (row j, col i) = P_ij − δ_ij.
    int rloc = 0;
    {
      std::vector<double> inflow(n, 0.0);
      for (int li = 0; li < n; ++li)
        for (int e = outer[mem[li]]; e < outer[mem[li] + 1]; ++e) inflow[local[inner[e]]] += val[e];
      rloc = static_cast<int>(std::max_element(inflow.begin(), inflow.end()) - inflow.begin());
    }
    std::vector<Triplet> trip;
    trip.emplace_back(rloc, rloc, 1.0);
    for (int li = 0; li < n; ++li) {
      const int i = mem[li];
      if (li != rloc) trip.emplace_back(li, li, -1.0);
      for (int e = outer[i]; e < outer[i + 1]; ++e) {
        const int lj = local[inner[e]];  // same class: closed
        if (lj != rloc) trip.emplace_back(lj, li, val[e]);
      }
    }
    SparseCM A(n, n);
    A.setFromTriplets(trip.begin(), trip.end());
    A.makeCompressed();
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
    rhs[rloc] = 1;
    Eigen::VectorXd x = umfpack_solve(A, rhs, max_lu_bytes, fmt::format("closed class {}", cc));
    x = x.cwiseMax(0.0);  // rounding can leave −1e-17 on tiny weights
    x /= x.sum();
    for (int li = 0; li < n; ++li) r.pi[mem[li]] = a[cc] * std::max(0.0, x[li]);
  }
  // Clamping of ~1e-17 negatives and rounding: renormalise.
  r.pi /= r.pi.sum();
  r.residual = residual_l1(c, r.pi);
  r.seconds = seconds_since(t0);
  return r;
}

StationaryResult stationary_power(const Chain& c, double tol, std::int64_t max_iter,
                                  const Eigen::VectorXd& p0, int threads) {
  const auto t0 = std::chrono::steady_clock::now();
  StationaryResult r;
  r.method = "power";
  const auto cl = chain_classes(c);
  r.closed_classes = cl.closed_classes;
  r.transient = cl.transient;
  // A closed class with a self-loop is aperiodic (gcd of cycle lengths includes 1). Only if
  // some closed class has none (e.g. a deterministic orbit) iterate the lazy chain
  // ½(I + P), whose stationary distributions are the same and which is aperiodic; the lazy
  // chain mixes about half as fast, so it is not used when it is not needed.
  std::vector<char> has_loop(cl.closed_classes, 0);
  for (int i = 0; i < c.P.outerSize(); ++i)
    if (cl.closed_id[i] >= 0 && c.P.coeff(i, i) > 0) has_loop[cl.closed_id[i]] = 1;
  r.lazy = std::find(has_loop.begin(), has_loop.end(), 0) != has_loop.end();
  Eigen::VectorXd p = start_distribution(c, p0), q(p.size());
  r.converged = false;
  for (r.iterations = 0; r.iterations < max_iter;) {
    chain_step(c, p, q, threads);
    if (r.lazy) q = 0.5 * (q + p);
    ++r.iterations;
    const double d = (q - p).lpNorm<1>();
    p.swap(q);
    if (d < tol) {
      r.converged = true;
      break;
    }
  }
  r.pi = p / p.sum();
  r.residual = residual_l1(c, r.pi);
  r.seconds = seconds_since(t0);
  return r;
}

std::int64_t significant_states(const Eigen::VectorXd& pi, double threshold) {
  return (pi.array() > threshold).count();
}

Chain random_chain(std::int64_t states, int extra, std::uint64_t seed, std::int64_t window) {
  if (states < 2 || extra < 0) throw std::invalid_argument("random_chain: need states >= 2, extra >= 0");
  std::vector<Triplet> trip;
  trip.reserve(static_cast<std::size_t>(states) * (extra + 2));
  std::vector<double> w(extra + 2);
  for (std::int64_t i = 0; i < states; ++i) {
    auto g = make_rng(seed, {static_cast<std::uint64_t>(i)});
    for (auto& x : w) x = 0.1 + 0.9 * uniform01(g);
    const double s = std::accumulate(w.begin(), w.end(), 0.0);
    const int ii = static_cast<int>(i);
    trip.emplace_back(ii, static_cast<int>((i + 1) % states), w[0] / s);
    trip.emplace_back(ii, ii, w[1] / s);
    for (int e = 0; e < extra; ++e) {
      std::int64_t j;
      if (window <= 0 || 2 * window + 1 >= states) {
        j = static_cast<std::int64_t>(g() % static_cast<std::uint64_t>(states));
      } else {
        const auto off = static_cast<std::int64_t>(g() % static_cast<std::uint64_t>(2 * window + 1)) - window;
        j = ((i + off) % states + states) % states;
      }
      trip.emplace_back(ii, static_cast<int>(j), w[e + 2] / s);
    }
  }
  SparseRM P(states, states);
  P.setFromTriplets(trip.begin(), trip.end());
  return chain_from_matrix(std::move(P));
}

}  // namespace msfam::markov
