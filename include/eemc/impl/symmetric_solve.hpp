#pragma once
// Small symmetric positive definite solves for the IK's normal equations (J'J + lambda I) x = J'e.
// Matrices are a row-major lower triangle with a row stride; nothing here allocates.
#include <algorithm>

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

// Columns per limb in the arrowhead solve below: a free shoulder or hip and a hinge elbow or knee.
inline constexpr int kLimbColumns = 4;

// The same solve for the shape a tree of limbs on a trunk gives J'J: limbCount leading 4 x 4 blocks
// that do not couple with each other (the arms, or one leg), then a dense trunk (the spine) that
// couples with everything. Each limb is factorised on its own and folded into the trunk (a Schur
// complement), the trunk is factorised densely, and the limbs are solved back. The same arithmetic
// as ldltSolveInPlace in the same column order, but with the limb sizes fixed the compiler unrolls
// the limb work, and no time goes to the zeros between limbs: a third of the generic kernel's
// instructions on the upper body's 14 columns.
inline bool arrowheadSolveInPlace(double* a, int n, int limbCount, double* b) {
  constexpr int L = kLimbColumns;
  const int t0 = limbCount * L, m = n - t0;
  double scaled[kMaxBlockColumns][L];  // per trunk row r and limb column c: L_rc d_c
  double inversePivot[kMaxBlockColumns];
  for (int limb = 0; limb < limbCount; ++limb) {
    const int c0 = limb * L;
    double* A = a + c0 * n + c0;
    double d[L], inverse[L];
    for (int j = 0; j < L; ++j) {  // the limb block, left-looking: L_ij, d_j
      double dj = A[j * n + j];
      for (int p = 0; p < j; ++p) dj -= A[j * n + p] * A[j * n + p] * d[p];
      if (!(dj > 0.0)) return false;
      d[j] = dj;
      inverse[j] = 1.0 / dj;
      for (int i = j + 1; i < L; ++i) {
        double s = A[i * n + j];
        for (int p = 0; p < j; ++p) s -= A[i * n + p] * A[j * n + p] * d[p];
        A[i * n + j] = s * inverse[j];
      }
    }
    double* bl = b + c0;  // L y = b on the limb
    for (int i = 1; i < L; ++i)
      for (int p = 0; p < i; ++p) bl[i] -= A[i * n + p] * bl[p];
    for (int r = 0; r < m; ++r) {  // the trunk rows' coupling: L_rc d_c = (B_r L^-T)_c
      double* row = a + (t0 + r) * n + c0;
      double w[L];
      for (int c = 0; c < L; ++c) {
        double s = row[c];
        for (int p = 0; p < c; ++p) s -= A[c * n + p] * w[p];
        w[c] = s;
      }
      double dot = 0.0;
      for (int c = 0; c < L; ++c) {
        scaled[r][c] = w[c];
        row[c] = w[c] * inverse[c];
        dot += row[c] * bl[c];
      }
      b[t0 + r] -= dot;
    }
    for (int r = 0; r < m; ++r) {  // fold the limb into the trunk: S -= L_B D L_B'
      double* row = a + (t0 + r) * n;
      for (int s = 0; s <= r; ++s) {
        double sum = 0.0;
        for (int c = 0; c < L; ++c) sum += row[c0 + c] * scaled[s][c];
        row[t0 + s] -= sum;
      }
    }
    for (int c = 0; c < L; ++c) inversePivot[c0 + c] = inverse[c];
  }
  if (m > 0 && !ldltSolveInPlace(a + t0 * n + t0, m, nullptr, b + t0, n)) return false;
  for (int limb = 0; limb < limbCount; ++limb) {  // D z = y, then L' x = z
    const int c0 = limb * L;
    const double* A = a + c0 * n + c0;
    double* bl = b + c0;
    for (int c = 0; c < L; ++c) bl[c] *= inversePivot[c0 + c];
    for (int r = 0; r < m; ++r) {
      const double* row = a + (t0 + r) * n + c0;
      for (int c = 0; c < L; ++c) bl[c] -= row[c] * b[t0 + r];
    }
    for (int i = L - 1; i > 0; --i)
      for (int p = 0; p < i; ++p) bl[p] -= A[i * n + p] * bl[i];
  }
  return true;
}

}  // namespace eemc::detail
