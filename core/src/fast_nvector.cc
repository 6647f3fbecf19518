// Optimised N_Vector / sparse SUNMatrix kernels. See fast_nvector.h.
#include "fast_nvector.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace netcatch::detail {
namespace {

// The vector kernels are compiled twice from one source (fast_nvector_kernels.inc): for the
// baseline x86-64 (SSE2) and for AVX2, chosen when the ops are installed (the CPU's best unless
// the caller pins one). Same IEEE operations, no FMA contraction: the two give bitwise identical
// trajectories, which fast_kernels_test checks on both paths (an AVX-512 build was not identical
// and was no faster).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define NETCATCH_AVX2_KERNELS 1
#else
#define NETCATCH_AVX2_KERNELS 0
#endif

inline sunindextype Len(N_Vector v) { return NV_LENGTH_S(v); }
inline double* Data(N_Vector v) { return NV_DATA_S(v); }

namespace baseline {
#include "fast_nvector_kernels.inc"
}  // namespace baseline
#if NETCATCH_AVX2_KERNELS
namespace avx2 {
#pragma GCC push_options
#pragma GCC target("avx2")
#include "fast_nvector_kernels.inc"
#pragma GCC pop_options
}  // namespace avx2
#endif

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

template <class K>
void InstallSerialOps(N_Vector_Ops o) {
  o->nvlinearsum = K::LinearSum;
  o->nvconst = K::Const;
  o->nvprod = K::Prod;
  o->nvdiv = K::Div;
  o->nvscale = K::Scale;
  o->nvabs = K::Abs;
  o->nvinv = K::Inv;
  o->nvaddconst = K::AddConst;
  o->nvdotprod = K::DotProd;
  o->nvmaxnorm = K::MaxNorm;
  o->nvwrmsnorm = K::WrmsNorm;
  o->nvmin = K::Min;
  o->nvcompare = K::Compare;
  o->nvinvtest = K::InvTest;
  o->nvlinearcombination = K::LinearCombination;
  o->nvscaleaddmulti = K::ScaleAddMulti;
  o->nvdotprodmulti = K::DotProdMulti;
  o->nvlinearsumvectorarray = K::LinearSumVectorArray;
  o->nvscalevectorarray = K::ScaleVectorArray;
  o->nvconstvectorarray = K::ConstVectorArray;
  o->nvwrmsnormvectorarray = K::WrmsNormVectorArray;
  o->nvdotprodlocal = K::DotProd;
  o->nvmaxnormlocal = K::MaxNorm;
  o->nvminlocal = K::Min;
  o->nvinvtestlocal = K::InvTest;
  o->nvwsqrsumlocal = K::WSqrSum;
}

}  // namespace

bool CpuHasAvx2() {
#if NETCATCH_AVX2_KERNELS
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

namespace {
std::atomic<KernelIsa> g_pinned{KernelIsa::kBest};
}  // namespace

void PinKernelIsa(KernelIsa isa) {
  if (isa == KernelIsa::kAvx2 && !CpuHasAvx2())
    throw std::invalid_argument("PinKernelIsa: the AVX2 kernels asked for on a CPU (or build) without AVX2");
  g_pinned = isa;
}

void InstallFastSerialOps(N_Vector v) {
  const KernelIsa isa = g_pinned;
#if NETCATCH_AVX2_KERNELS
  if (isa == KernelIsa::kAvx2 || (isa == KernelIsa::kBest && CpuHasAvx2())) {
    InstallSerialOps<avx2::Kernels>(v->ops);
    return;
  }
#endif
  InstallSerialOps<baseline::Kernels>(v->ops);
}

void InstallFastSparseOps(SUNMatrix A) {
  if (!g_sparse_fallback.copy) g_sparse_fallback = *A->ops;
  A->ops->zero = SparseZero;
  A->ops->copy = SparseCopy;
  A->ops->scaleaddi = SparseScaleAddI;
  A->ops->matvec = SparseMatvec;
}

}  // namespace netcatch::detail
