// The LDLᵀ kernels of sim/minimize.cpp, included there twice: once with MSFAM_UNROLL
// defined as a GCC unroll pragma (namespace unrolled, instantiated with compile-time
// sizes), once with it empty (namespace looped, runtime sizes). One text, so the two
// compute the same operations in the same order and give the same bits; only the
// compile-time instantiations are unrolled (a partial unroll of the runtime-size loops
// made the N = 10 LM minimizations slower). Not a header: no include guard.

/// Column j of a row-wise factorisation in place: for every row i > j,
/// A_ij ← (A_ij − Σ_{k<j} A_ik c_k) · inv, with c the pivot row's multipliers (Cholesky:
/// L_jk; LDLᵀ: L_jk D_kk) and inv = 1/pivot. Four rows at a time: their sums are
/// independent chains (the latency of one chain was the cost), each still summed in order
/// of k. Dim is Eigen::Index or a std::integral_constant (see ldlt_solve_in_place).
template <class Dim>
inline void eliminate_column(double* __restrict A, Dim dim, Eigen::Index j, const double* __restrict c, double inv) {
  const Eigen::Index n = dim;
  Eigen::Index i = j + 1;
  MSFAM_UNROLL
  for (; i + 3 < n; i += 4) {
    double* L0 = A + i * n;
    double* L1 = L0 + n;
    double* L2 = L1 + n;
    double* L3 = L2 + n;
    double v0 = L0[j], v1 = L1[j], v2 = L2[j], v3 = L3[j];
    MSFAM_UNROLL
    for (Eigen::Index k = 0; k < j; ++k) {
      const double ck = c[k];
      v0 -= L0[k] * ck;
      v1 -= L1[k] * ck;
      v2 -= L2[k] * ck;
      v3 -= L3[k] * ck;
    }
    L0[j] = v0 * inv;
    L1[j] = v1 * inv;
    L2[j] = v2 * inv;
    L3[j] = v3 * inv;
  }
  MSFAM_UNROLL
  for (; i < n; ++i) {
    double* Li = A + i * n;
    double v = Li[j];
    MSFAM_UNROLL
    for (Eigen::Index k = 0; k < j; ++k) v -= Li[k] * c[k];
    Li[j] = v * inv;
  }
}

/// Solve (A + μI) p = b by the LDLᵀ factorisation (unit lower L, D diagonal): the
/// same arithmetic as Cholesky without its n square roots, and with the n divisions by
/// D_jj done once (multiplications by 1/D_jj after that). At the sizes of a contact-space
/// Gauss–Newton step (n ≈ 4–12) the square roots and divisions were the critical path
/// of cholesky_solve_in_place. A holds the symmetric matrix (row- or column-major alike)
/// and is overwritten; dd (2n) receives D and 1/D. Returns false if A + μI is not positive
/// definite (some D_jj ≤ 0).
///
/// Dim is Eigen::Index, or std::integral_constant<Eigen::Index, n> for the sizes of small
/// systems: with n known at compile time the loops of trip count 0…n are unrolled and
/// lose their per-loop set-up, which was most of the instructions at n ≈ 11 (several
/// times the arithmetic). The
/// operations and their order are the same for both, so the result is bit for bit equal.
template <class Dim>
bool ldlt_kernel(double* __restrict A, Dim dim, double mu, const double* __restrict b, double* __restrict p,
                 double* __restrict dd) {
  const Eigen::Index n = dim;
  double* D = dd;
  double* inv_d = dd + n;
  double* tj = p;  // scratch t_k = L_jk D_kk for the current row j (p is written only at the end)
  MSFAM_UNROLL
  for (Eigen::Index j = 0; j < n; ++j) {
    double* Lj = A + j * n;  // row j: L_jk for k < j, then A_jj
    double d = Lj[j] + mu;
    MSFAM_UNROLL
    for (Eigen::Index k = 0; k < j; ++k) {
      tj[k] = Lj[k] * D[k];
      d -= Lj[k] * tj[k];
    }
    if (!(d > 0)) return false;
    const double inv = 1.0 / d;
    D[j] = d;
    inv_d[j] = inv;
    eliminate_column(A, dim, j, tj, inv);  // L_ij = (A_ij − Σ_k L_ik t_k) / D_jj
  }
  // L z = b by columns: once z_k is final it is subtracted from every later z_i — the
  // same terms in the same order as the row-wise sums, without their serial chain.
  MSFAM_UNROLL
  for (Eigen::Index i = 0; i < n; ++i) p[i] = b[i];
  MSFAM_UNROLL
  for (Eigen::Index k = 0; k < n; ++k) {
    const double zk = p[k];
    MSFAM_UNROLL
    for (Eigen::Index i = k + 1; i < n; ++i) p[i] -= A[i * n + k] * zk;
  }
  MSFAM_UNROLL
  for (Eigen::Index i = 0; i < n; ++i) p[i] *= inv_d[i];  // D w = z
  MSFAM_UNROLL
  for (Eigen::Index i = n - 1; i >= 0; --i) {  // Lᵀ p = w
    double v = p[i];
    MSFAM_UNROLL
    for (Eigen::Index k = i + 1; k < n; ++k) v -= A[k * n + i] * p[k];
    p[i] = v;
  }
  return true;
}

