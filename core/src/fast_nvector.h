// Optimised kernels for SUNDIALS' serial N_Vector and CSC sparse SUNMatrix.
//
// Debian 12's libsundials 6.4.1 is compiled without optimisation (-O0: every loop loads and stores
// its index through the stack; measured ~20 instructions per element in N_VLinearSum_Serial and
// N_VWSqrSumLocal_Serial). For a 2,190-element net state that made CVODE's own vector arithmetic
// cost far more than the net's right-hand side. SUNDIALS dispatches every vector and matrix
// operation through an ops table, so we install optimised loops (compiled with our flags) into
// the template vector and matrix; CVODE's clones inherit them. Numerically they are the same
// element-wise operations (summation order of the reductions is the natural one).
#pragma once

#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_sparse.h>

namespace netcatch::detail {

/// The vector kernels have two builds of one source (fast_nvector_kernels.inc), baseline x86-64
/// (SSE2) and AVX2, which give bitwise identical results (fast_kernels_test).
enum class KernelIsa { kBest, kBaseline, kAvx2 };
/// Whether this CPU runs the AVX2 build (x86-64 with AVX2, a GCC build).
bool CpuHasAvx2();
/// Which build InstallFastSerialOps installs from now on, process-wide: kBest (the default) is AVX2
/// when the CPU has it. Tests pin one to compare the builds on the same shot; kAvx2 on a CPU
/// without AVX2 throws std::invalid_argument.
void PinKernelIsa(KernelIsa isa);

/// Replaces the arithmetic ops of a serial N_Vector (and enables the fused ops CVODE uses) with the
/// chosen build of the kernels (PinKernelIsa).
void InstallFastSerialOps(N_Vector v);

/// Replaces copy / zero / scale-add-identity / matvec of a CSC SUNSparseMatrix whose pattern
/// stores every diagonal entry (falls back to SUNDIALS' own op otherwise).
void InstallFastSparseOps(SUNMatrix A);

}  // namespace netcatch::detail
