// The small kernels shared by the dynamic-size algorithms (solve_spd, RigidBodyModel's
// forward_dynamics) and PlanarArm's fused fixed-size dynamics, on plain column-major storage, so
// that both paths give one result to the bit: the up-to-3×3 SPD solve and forward dynamics'
// right-hand side.
#pragma once

#include <cmath>

// The kernels' loops run 1–3 times at the fixed sizes; -O2 leaves such loops rolled, and their
// counters cost as much as the arithmetic. (Unrolling changes no operation's order.)
#define ROBOSYNC_UNROLL _Pragma("GCC unroll 4")

namespace robosync::plants::detail {

/// In place: A's lower triangle becomes its Cholesky factor L, b becomes x. Eigen's LLT
/// (unblocked, lower) and its two triangular solves operation for operation, without the
/// dynamic-size machinery around them, which costs more than the arithmetic at this size. Up to
/// 3×3 every sum in those algorithms has at most two terms, so the order Eigen's vectorized
/// reductions add in cannot change a bit: the results are Eigen's exactly
/// (tests/unit/plants/rigid_body_model_test.cpp checks it). N > 0 fixes the size at compile time
/// (the loops unroll), N = 0 takes n.
template <int N>
inline void solve_small_spd(double* A, double* b, int n_runtime) noexcept {
  const int n = N > 0 ? N : n_runtime;
  auto a = [A, n](int i, int j) -> double& { return A[i + j * n]; };
  // Each sum starts from its first term, as Eigen's reductions do (0.0 + −0.0 would be +0.0).
  ROBOSYNC_UNROLL
  for (int k = 0; k < n; ++k) {
    double x = a(k, k);
    if (k > 0) {
      double sq = a(k, 0) * a(k, 0);
      ROBOSYNC_UNROLL
      for (int j = 1; j < k; ++j) sq += a(k, j) * a(k, j);
      x -= sq;
    }
    if (x <= 0.0) break;  // not positive definite: Eigen stops here too and solves with what it has
    a(k, k) = x = std::sqrt(x);
    ROBOSYNC_UNROLL
    for (int i = k + 1; i < n; ++i) {
      if (k > 0) {
        double dot = a(i, 0) * a(k, 0);
        ROBOSYNC_UNROLL
        for (int j = 1; j < k; ++j) dot += a(i, j) * a(k, j);
        a(i, k) -= dot;
      }
      a(i, k) /= x;
    }
  }
  ROBOSYNC_UNROLL
  for (int i = 0; i < n; ++i) {  // L y = b, column by column
    if (b[i] == 0.0) continue;  // as Eigen: a zero stays (and keeps its sign)
    b[i] /= a(i, i);
    ROBOSYNC_UNROLL
    for (int s = i + 1; s < n; ++s) b[s] -= b[i] * a(s, i);
  }
  ROBOSYNC_UNROLL
  for (int i = n - 1; i >= 0; --i) {  // Lᵀ x = y, row by row from the last
    if (i + 1 < n) {
      double dot = a(i + 1, i) * b[i + 1];
      ROBOSYNC_UNROLL
      for (int j = i + 2; j < n; ++j) dot += a(j, i) * b[j];
      b[i] -= dot;
    }
    if (b[i] != 0.0) b[i] /= a(i, i);
  }
}

/// rhs = K u − C q̇ − g − B q̇ as forward_dynamics has always summed it: −(C q̇) as Eigen's
/// coefficient-based product (rows in SSE2 pairs start their sum from +0.0, an odd last row from
/// its first term; this decides only the sign of a zero), then K u − g − B q̇ added.
template <int N>
inline void forward_rhs(const double* C, const double* qd, const double* K, const double* u, const double* g,
                        const double* B, double* rhs, int n_runtime) noexcept {
  const int n = N > 0 ? N : n_runtime;
  const int paired = (n / 2) * 2;
  ROBOSYNC_UNROLL
  for (int i = 0; i < n; ++i) {
    double acc = i < paired ? 0.0 + C[i] * qd[0] : C[i] * qd[0];
    ROBOSYNC_UNROLL
    for (int j = 1; j < n; ++j) acc += C[i + j * n] * qd[j];
    rhs[i] = -acc + (K[i] * u[i] - g[i] - B[i] * qd[i]);
  }
}

}  // namespace robosync::plants::detail
