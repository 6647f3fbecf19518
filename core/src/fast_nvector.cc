// Optimised N_Vector / sparse SUNMatrix kernels. See fast_nvector.h.
#include "fast_nvector.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace netcatch::detail {
namespace {

// Hot loops get an AVX2 clone chosen at load time (same IEEE operations, no FMA contraction: the
// trajectories were checked bitwise identical to the SSE2 baseline; an AVX-512 clone was not, and
// was no faster).
#define NETCATCH_CLONES __attribute__((target_clones("avx2", "default")))

inline sunindextype Len(N_Vector v) { return NV_LENGTH_S(v); }
inline double* Data(N_Vector v) { return NV_DATA_S(v); }

NETCATCH_CLONES void LinearSum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const sunindextype n = Len(x);
  const double* xd = Data(x);
  const double* yd = Data(y);
  double* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}
void Const(double c, N_Vector z) {
  double* zd = Data(z);
  std::fill(zd, zd + Len(z), c);
}
NETCATCH_CLONES void Prod(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = Len(x);
  const double *xd = Data(x), *yd = Data(y);
  double* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] * yd[i];
}
void Div(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = Len(x);
  const double *xd = Data(x), *yd = Data(y);
  double* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] / yd[i];
}
NETCATCH_CLONES void Scale(double c, N_Vector x, N_Vector z) {
  const sunindextype n = Len(x);
  const double* xd = Data(x);
  double* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
}
NETCATCH_CLONES void Abs(N_Vector x, N_Vector z) {
  const sunindextype n = Len(x);
  const double* xd = Data(x);
  double* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = std::fabs(xd[i]);
}
NETCATCH_CLONES void Inv(N_Vector x, N_Vector z) {
  const sunindextype n = Len(x);
  const double* xd = Data(x);
  double* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = 1.0 / xd[i];
}
NETCATCH_CLONES void AddConst(N_Vector x, double b, N_Vector z) {
  const sunindextype n = Len(x);
  const double* xd = Data(x);
  double* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + b;
}
// Reductions keep 4 partial sums (a fixed, deterministic order): a single running sum is bound by
// the latency of one addition per element.
double DotProd(N_Vector x, N_Vector y) {
  const sunindextype n = Len(x);
  const double *xd = Data(x), *yd = Data(y);
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  sunindextype i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += xd[i] * yd[i];
    s1 += xd[i + 1] * yd[i + 1];
    s2 += xd[i + 2] * yd[i + 2];
    s3 += xd[i + 3] * yd[i + 3];
  }
  for (; i < n; ++i) s0 += xd[i] * yd[i];
  return (s0 + s1) + (s2 + s3);
}
double MaxNorm(N_Vector x) {
  const sunindextype n = Len(x);
  const double* xd = Data(x);
  double m = 0;
  for (sunindextype i = 0; i < n; ++i) m = std::max(m, std::fabs(xd[i]));
  return m;
}
NETCATCH_CLONES double WSqrSum(N_Vector x, N_Vector w) {
  const sunindextype n = Len(x);
  const double *xd = Data(x), *wd = Data(w);
  double s[4] = {0, 0, 0, 0};
  sunindextype i = 0;
  for (; i + 4 <= n; i += 4)
    for (int k = 0; k < 4; ++k) {
      const double p = xd[i + k] * wd[i + k];
      s[k] += p * p;
    }
  for (; i < n; ++i) s[0] += (xd[i] * wd[i]) * (xd[i] * wd[i]);
  return (s[0] + s[1]) + (s[2] + s[3]);
}
double WrmsNorm(N_Vector x, N_Vector w) { return std::sqrt(WSqrSum(x, w) / Len(x)); }
double Min(N_Vector x) {
  const sunindextype n = Len(x);
  const double* xd = Data(x);
  double m = xd[0];
  for (sunindextype i = 1; i < n; ++i) m = std::min(m, xd[i]);
  return m;
}
void Compare(double c, N_Vector x, N_Vector z) {
  const sunindextype n = Len(x);
  const double* xd = Data(x);
  double* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = std::fabs(xd[i]) >= c ? 1.0 : 0.0;
}
booleantype InvTest(N_Vector x, N_Vector z) {
  const sunindextype n = Len(x);
  const double* xd = Data(x);
  double* zd = Data(z);
  booleantype ok = SUNTRUE;
  for (sunindextype i = 0; i < n; ++i) {
    if (xd[i] == 0.0) ok = SUNFALSE;
    else zd[i] = 1.0 / xd[i];
  }
  return ok;
}
// Fused: z = sum_i c_i X_i.
NETCATCH_CLONES int LinearCombination(int nv, double* c, N_Vector* X, N_Vector z) {
  const sunindextype n = Len(z);
  double* zd = Data(z);
  if (nv == 1) {
    Scale(c[0], X[0], z);
    return 0;
  }
  // z may alias X[0] (CVODE does z = X[0] + sum ...): handle the first term in place.
  const double* x0 = Data(X[0]);
  const double* x1 = Data(X[1]);
  for (sunindextype j = 0; j < n; ++j) zd[j] = c[0] * x0[j] + c[1] * x1[j];
  for (int i = 2; i < nv; ++i) {
    const double* xi = Data(X[i]);
    const double ci = c[i];
    for (sunindextype j = 0; j < n; ++j) zd[j] += ci * xi[j];
  }
  return 0;
}
// Fused: Z_i = c_i x + Y_i.
NETCATCH_CLONES int ScaleAddMulti(int nv, double* c, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const sunindextype n = Len(x);
  const double* xd = Data(x);
  for (int i = 0; i < nv; ++i) {
    const double* yd = Data(Y[i]);
    double* zd = Data(Z[i]);
    const double ci = c[i];
    for (sunindextype j = 0; j < n; ++j) zd[j] = ci * xd[j] + yd[j];
  }
  return 0;
}
int DotProdMulti(int nv, N_Vector x, N_Vector* Y, double* d) {
  for (int i = 0; i < nv; ++i) d[i] = DotProd(x, Y[i]);
  return 0;
}
int LinearSumVectorArray(int nv, double a, N_Vector* X, double b, N_Vector* Y, N_Vector* Z) {
  for (int i = 0; i < nv; ++i) LinearSum(a, X[i], b, Y[i], Z[i]);
  return 0;
}
int ScaleVectorArray(int nv, double* c, N_Vector* X, N_Vector* Z) {
  for (int i = 0; i < nv; ++i) Scale(c[i], X[i], Z[i]);
  return 0;
}
int ConstVectorArray(int nv, double c, N_Vector* Z) {
  for (int i = 0; i < nv; ++i) Const(c, Z[i]);
  return 0;
}
int WrmsNormVectorArray(int nv, N_Vector* X, N_Vector* W, double* nrm) {
  for (int i = 0; i < nv; ++i) nrm[i] = WrmsNorm(X[i], W[i]);
  return 0;
}

// Sparse CSC matrix ops.
int SparseZero(SUNMatrix A) {
  std::memset(SM_DATA_S(A), 0, sizeof(double) * SM_NNZ_S(A));
  std::memset(SM_INDEXVALS_S(A), 0, sizeof(sunindextype) * SM_NNZ_S(A));
  std::memset(SM_INDEXPTRS_S(A), 0, sizeof(sunindextype) * (SM_NP_S(A) + 1));
  return SUNMAT_SUCCESS;
}

_generic_SUNMatrix_Ops g_sparse_fallback{};  // SUNDIALS' own ops, for the cases we do not handle

int SparseCopy(SUNMatrix A, SUNMatrix B) {
  const sunindextype nnz = SM_INDEXPTRS_S(A)[SM_NP_S(A)];
  if (SM_SPARSETYPE_S(A) != SM_SPARSETYPE_S(B) || SM_NNZ_S(B) < nnz || SM_NP_S(A) != SM_NP_S(B))
    return g_sparse_fallback.copy(A, B);
  std::memcpy(SM_INDEXPTRS_S(B), SM_INDEXPTRS_S(A), sizeof(sunindextype) * (SM_NP_S(A) + 1));
  std::memcpy(SM_INDEXVALS_S(B), SM_INDEXVALS_S(A), sizeof(sunindextype) * nnz);
  std::memcpy(SM_DATA_S(B), SM_DATA_S(A), sizeof(double) * nnz);
  return SUNMAT_SUCCESS;
}

// A = c A + I, in place, when every diagonal entry is stored (else SUNDIALS' version, which
// reallocates).
int SparseScaleAddI(double c, SUNMatrix A) {
  if (SM_SPARSETYPE_S(A) != CSC_MAT || SM_ROWS_S(A) != SM_COLUMNS_S(A)) return g_sparse_fallback.scaleaddi(c, A);
  const sunindextype n = SM_NP_S(A);
  const sunindextype* cp = SM_INDEXPTRS_S(A);
  const sunindextype* ri = SM_INDEXVALS_S(A);
  double* d = SM_DATA_S(A);
  for (sunindextype j = 0; j < n; ++j) {
    bool diag = false;
    for (sunindextype k = cp[j]; k < cp[j + 1]; ++k) diag = diag || ri[k] == j;
    if (!diag) return g_sparse_fallback.scaleaddi(c, A);
  }
  for (sunindextype j = 0; j < n; ++j)
    for (sunindextype k = cp[j]; k < cp[j + 1]; ++k) d[k] = c * d[k] + (ri[k] == j ? 1.0 : 0.0);
  return SUNMAT_SUCCESS;
}

int SparseMatvec(SUNMatrix A, N_Vector x, N_Vector y) {
  if (SM_SPARSETYPE_S(A) != CSC_MAT) return g_sparse_fallback.matvec(A, x, y);
  const sunindextype n = SM_NP_S(A);
  const sunindextype* cp = SM_INDEXPTRS_S(A);
  const sunindextype* ri = SM_INDEXVALS_S(A);
  const double* d = SM_DATA_S(A);
  const double* xd = Data(x);
  double* yd = Data(y);
  std::fill(yd, yd + SM_ROWS_S(A), 0.0);
  for (sunindextype j = 0; j < n; ++j)
    for (sunindextype k = cp[j]; k < cp[j + 1]; ++k) yd[ri[k]] += d[k] * xd[j];
  return SUNMAT_SUCCESS;
}

}  // namespace

void InstallFastSerialOps(N_Vector v) {
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = LinearSum;
  o->nvconst = Const;
  o->nvprod = Prod;
  o->nvdiv = Div;
  o->nvscale = Scale;
  o->nvabs = Abs;
  o->nvinv = Inv;
  o->nvaddconst = AddConst;
  o->nvdotprod = DotProd;
  o->nvmaxnorm = MaxNorm;
  o->nvwrmsnorm = WrmsNorm;
  o->nvmin = Min;
  o->nvcompare = Compare;
  o->nvinvtest = InvTest;
  o->nvlinearcombination = LinearCombination;
  o->nvscaleaddmulti = ScaleAddMulti;
  o->nvdotprodmulti = DotProdMulti;
  o->nvlinearsumvectorarray = LinearSumVectorArray;
  o->nvscalevectorarray = ScaleVectorArray;
  o->nvconstvectorarray = ConstVectorArray;
  o->nvwrmsnormvectorarray = WrmsNormVectorArray;
  o->nvdotprodlocal = DotProd;
  o->nvmaxnormlocal = MaxNorm;
  o->nvminlocal = Min;
  o->nvinvtestlocal = InvTest;
  o->nvwsqrsumlocal = WSqrSum;
}

void InstallFastSparseOps(SUNMatrix A) {
  if (!g_sparse_fallback.copy) g_sparse_fallback = *A->ops;
  A->ops->zero = SparseZero;
  A->ops->copy = SparseCopy;
  A->ops->scaleaddi = SparseScaleAddI;
  A->ops->matvec = SparseMatvec;
}

}  // namespace netcatch::detail
