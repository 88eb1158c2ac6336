#pragma once
// Small symmetric positive definite solves for the IK's normal equations (J'J + lambda I) x = J'e.
// Matrices are a row-major lower triangle with a row stride; nothing here allocates.

namespace eemc::detail {

inline constexpr int kMaxBlockColumns = 64;

// Solves A x = b in place for a symmetric positive definite n x n matrix A whose lower triangle is
// stored row-major in a (row i at a + i * stride; stride 0 means n); n <= kMaxBlockColumns.
// Factorises A = L D L' (L unit lower triangular, over a's strict lower triangle). rowStart[i] <= i
// is the first column of row i that may be non-zero: the factorisation creates no fill-in to the
// left of it, so those cells are never read; nullptr means dense. Returns false if a pivot is not
// positive. Right-looking, column by column: the row updates are independent multiply-subtracts,
// where the dot-product form is one long chain of dependent subtractions; and L D L' takes no square
// root, which sat on every column's critical path (-26 % against L L').
inline bool ldltSolveInPlace(double* a, int n, const int* rowStart, double* b, int stride = 0) {
  if (stride == 0) stride = n;
  auto start = [&](int i) { return rowStart ? rowStart[i] : 0; };
  double column[kMaxBlockColumns], inversePivot[kMaxBlockColumns];
  for (int k = 0; k < n; ++k) {
    const double pivot = a[k * stride + k];
    if (!(pivot > 0.0)) return false;
    inversePivot[k] = 1.0 / pivot;
    for (int i = k + 1; i < n; ++i) column[i] = start(i) <= k ? a[i * stride + k] : 0.0;  // L_ik d_k
    for (int i = k + 1; i < n; ++i) {
      if (start(i) > k) continue;
      double* ri = a + i * stride;
      const double lik = column[i] * inversePivot[k];
      ri[k] = lik;
      for (int j = k + 1; j <= i; ++j) ri[j] -= lik * column[j];
    }
  }
  for (int k = 0; k < n; ++k)  // L y = b
    for (int i = k + 1; i < n; ++i)
      if (start(i) <= k) b[i] -= a[i * stride + k] * b[k];
  for (int k = 0; k < n; ++k) b[k] *= inversePivot[k];  // D z = y
  for (int i = n - 1; i >= 0; --i) {                   // L' x = z
    const double* ri = a + i * stride;
    for (int k = start(i); k < i; ++k) b[k] -= ri[k] * b[i];
  }
  return true;
}

// Inverse of a symmetric 3 x 3 matrix given by its lower triangle (row stride s) into inv (row-major,
// all nine entries), by cofactors. Returns false unless it is positive definite (leading minors > 0).
inline bool inverseSpd3(const double* a, int s, double* inv) {
  const double a00 = a[0], a10 = a[s], a11 = a[s + 1], a20 = a[2 * s], a21 = a[2 * s + 1], a22 = a[2 * s + 2];
  const double c00 = a11 * a22 - a21 * a21, c10 = a20 * a21 - a10 * a22, c20 = a10 * a21 - a11 * a20;
  const double c11 = a00 * a22 - a20 * a20, c21 = a10 * a20 - a00 * a21, c22 = a00 * a11 - a10 * a10;
  const double det = a00 * c00 + a10 * c10 + a20 * c20;
  if (!(a00 > 0.0) || !(c22 > 0.0) || !(det > 0.0)) return false;
  const double r = 1.0 / det;
  inv[0] = c00 * r, inv[1] = c10 * r, inv[2] = c20 * r;
  inv[3] = c10 * r, inv[4] = c11 * r, inv[5] = c21 * r;
  inv[6] = c20 * r, inv[7] = c21 * r, inv[8] = c22 * r;
  return true;
}

inline void multiply3(const double* m, const double* v, double* out) {  // out = m v, m row-major 3 x 3
  for (int i = 0; i < 3; ++i) out[i] = m[3 * i] * v[0] + m[3 * i + 1] * v[1] + m[3 * i + 2] * v[2];
}

// Columns per limb in the arrowhead solve below: a hinge elbow or knee and a free shoulder or hip.
inline constexpr int kLimbColumns = 4;

// Solves A x = b in place, as ldltSolveInPlace does, for the shape a tree of limbs on a trunk gives
// J'J: limbCount leading 4 x 4 blocks that do not couple with each other (the arms, or one leg),
// then a trunk (the spine) that couples with everything; a's upper triangle is never read. Block
// L D L' with pivots that follow the joints: each limb's first column alone, then its other three
// together, then the trunk three columns (one free joint) at a time, each 3 x 3 pivot inverted by
// cofactors (a trunk whose size is not a multiple of 3 falls back to scalar pivots). The point is the
// critical path: two divisions for the upper body's 6-column spine where scalar pivots chain six,
// and no time on the zeros between limbs. Upper body (14 columns): 567 -> 336 TSC cycles per solve.
inline bool arrowheadSolveInPlace(double* a, int n, int limbCount, double* b) {
  constexpr int L = kLimbColumns;
  const int t0 = limbCount * L, m = n - t0;
  double limbInverse0[kMaxBlockColumns / L], limbInverseS[kMaxBlockColumns / L][9], limbL[kMaxBlockColumns / L][3];
  double U[kMaxBlockColumns][L];  // trunk row r, before scaling: B_r L^-T over the limb's columns
  for (int limb = 0; limb < limbCount; ++limb) {
    // The limb's block as [[1, 0], [l, I]] diag(d0, S) [[1, l'], [0, I]].
    const int c0 = limb * L;
    double* A = a + c0 * n + c0;
    const double d0 = A[0];
    if (!(d0 > 0.0)) return false;
    const double inverse0 = 1.0 / d0;
    double* l = limbL[limb];
    double S[9];
    for (int i = 0; i < 3; ++i) l[i] = A[(i + 1) * n] * inverse0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j <= i; ++j) S[i * 3 + j] = A[(i + 1) * n + j + 1] - l[i] * A[(j + 1) * n];
    double* inverseS = limbInverseS[limb];
    if (!inverseSpd3(S, 3, inverseS)) return false;
    limbInverse0[limb] = inverse0;
    double* bl = b + c0;  // y = L^-1 b on the limb
    for (int i = 0; i < 3; ++i) bl[i + 1] -= l[i] * bl[0];
    for (int r = 0; r < m; ++r) {  // the trunk rows' coupling: U_r = B_r L^-T, then L_r = U_r D^-1 in place
      double* row = a + (t0 + r) * n + c0;
      double* u = U[r];
      u[0] = row[0];
      for (int i = 0; i < 3; ++i) u[i + 1] = row[i + 1] - row[0] * l[i];
      row[0] = u[0] * inverse0;
      multiply3(inverseS, u + 1, row + 1);
      b[t0 + r] -= row[0] * bl[0] + row[1] * bl[1] + row[2] * bl[2] + row[3] * bl[3];
    }
    for (int r = 0; r < m; ++r) {  // fold the limb into the trunk: S -= L_B D L_B' = L_r U_s'
      const double* lr = a + (t0 + r) * n + c0;
      double* row = a + (t0 + r) * n + t0;
      for (int s = 0; s <= r; ++s) row[s] -= lr[0] * U[s][0] + lr[1] * U[s][1] + lr[2] * U[s][2] + lr[3] * U[s][3];
    }
  }
  double* T = a + t0 * n + t0;
  double* bt = b + t0;
  if (m % 3 != 0) {
    if (!ldltSolveInPlace(T, m, nullptr, bt, n)) return false;
  } else {
    const int blocks = m / 3;
    double pivotInverse[kMaxBlockColumns / 3][9];
    double before[kMaxBlockColumns / 3][9];  // column K's blocks before scaling by the pivot's inverse
    for (int K = 0; K < blocks; ++K) {
      const double* P = pivotInverse[K];
      if (!inverseSpd3(T + 3 * K * n + 3 * K, n, pivotInverse[K])) return false;
      for (int I = K + 1; I < blocks; ++I) {  // L_IK = U_IK P^-1
        double* blk = T + 3 * I * n + 3 * K;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) before[I][3 * i + j] = blk[i * n + j];
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) blk[i * n + j] = before[I][3 * i] * P[j] + before[I][3 * i + 1] * P[3 + j] + before[I][3 * i + 2] * P[6 + j];
      }
      for (int I = K + 1; I < blocks; ++I) {  // A_IJ -= L_IK U_JK', and the forward substitution
        const double* lik = T + 3 * I * n + 3 * K;
        for (int J = K + 1; J <= I; ++J) {
          double* blk = T + 3 * I * n + 3 * J;
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < (I == J ? i + 1 : 3); ++j)
              blk[i * n + j] -= lik[i * n] * before[J][3 * j] + lik[i * n + 1] * before[J][3 * j + 1] + lik[i * n + 2] * before[J][3 * j + 2];
        }
        for (int i = 0; i < 3; ++i) bt[3 * I + i] -= lik[i * n] * bt[3 * K] + lik[i * n + 1] * bt[3 * K + 1] + lik[i * n + 2] * bt[3 * K + 2];
      }
    }
    for (int K = blocks - 1; K >= 0; --K) {  // x_K = P_K^-1 y_K - sum over I > K of L_IK' x_I
      double z[3];
      multiply3(pivotInverse[K], bt + 3 * K, z);
      for (int I = K + 1; I < blocks; ++I) {
        const double* lik = T + 3 * I * n + 3 * K;
        for (int j = 0; j < 3; ++j) z[j] -= lik[j] * bt[3 * I] + lik[n + j] * bt[3 * I + 1] + lik[2 * n + j] * bt[3 * I + 2];
      }
      for (int j = 0; j < 3; ++j) bt[3 * K + j] = z[j];
    }
  }
  for (int limb = 0; limb < limbCount; ++limb) {  // z = D^-1 y - L_B' x_trunk, then x = L^-T z
    double* bl = b + limb * L;
    double z[L];
    z[0] = bl[0] * limbInverse0[limb];
    multiply3(limbInverseS[limb], bl + 1, z + 1);
    for (int r = 0; r < m; ++r) {
      const double* lr = a + (t0 + r) * n + limb * L;
      for (int c = 0; c < L; ++c) z[c] -= lr[c] * bt[r];
    }
    const double* l = limbL[limb];
    bl[0] = z[0] - (l[0] * z[1] + l[1] * z[2] + l[2] * z[3]);
    bl[1] = z[1], bl[2] = z[2], bl[3] = z[3];
  }
  return true;
}

// Whether arrowheadSolveInPlace reads the lower-triangle cell (row, col <= row): a limb's rows read
// their own block only, the trunk's rows every cell up to the diagonal.
inline bool arrowheadReads(int row, int col, int limbCount) {
  return row >= limbCount * kLimbColumns || col >= row / kLimbColumns * kLimbColumns;
}

}  // namespace eemc::detail
